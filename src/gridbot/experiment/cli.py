"""``gridbot run``: until the closed-loop experiment lands this runs the engine demo."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="runs/latest", help="output folder (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=1, help="run seed (default: %(default)s)")


def main(args: argparse.Namespace) -> int:
    from gridbot.engine import demo

    return demo.main(args)
