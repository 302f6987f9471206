"""The ``gridbot`` command line.

Each subcommand lives in the module that owns it; this file only wires them together.
A command module exposes ``add_arguments(parser)`` and ``main(args) -> int`` and is
imported lazily, so ``gridbot --help`` stays fast. Every ``--help`` is plain text (no
markup) and shows each option's default (:class:`HelpFormatter`).
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from collections.abc import Sequence

DESCRIPTION = (
    "Gridbot: a spiking neural network of the brain's navigational system that maps a "
    "maze and walks it blind (Tang & Michmizos, ICONS 2018)."
)

# (command, subcommand or None) -> (module, help)
COMMANDS: dict[tuple[str, str | None], tuple[str, str]] = {
    ("run", None): ("gridbot.experiment.cli", "run the paper's experiment (or a demo)"),
    ("sweep", None): (
        "gridbot.experiment.sweeps.cli",
        "a grid of runs (worlds, seeds, axes) on Dask",
    ),
    ("bench", "engine"): ("gridbot.engine.bench", "time the spiking engine per tick"),
    ("bench", "world"): ("gridbot.world.bench", "time the MuJoCo world per tick and soak it"),
    ("bench", "connectome"): ("gridbot.connectome.bench", "time the full connectome per tick"),
    ("bench", "run"): ("gridbot.experiment.bench", "time the closed loop of one robot, per part"),
    ("bench", "batch"): ("gridbot.experiment.bench", "time many robots stepped as one batch"),
    ("census", None): ("gridbot.connectome.census", "neurons and synapses per layer"),
    ("world", "show"): ("gridbot.world.cli", "draw a world from above (and a camera view)"),
    ("demo", None): ("gridbot.plots.demo", "a short engine demo that writes a spike raster"),
    ("export", None): ("gridbot.export.cli", "a finished run as NWB, NIR, MCAP or a rosbag2"),
    ("map", None): ("gridbot.export.bagmap", "the connectome open loop on a ROS bag's scans"),
    ("analyse", "map-ceiling"): (
        "gridbot.analysis.map_ceiling",
        "how good a run's border map can be, given its place fields",
    ),
    ("analyse", "fields"): (
        "gridbot.analysis.fields",
        "place-field size and uniqueness of GC -> PC readouts",
    ),
    ("analyse", "table"): ("gridbot.analysis.table", "one markdown table of finished runs"),
    ("analyse", "range"): (
        "gridbot.analysis.place_range",
        "how far from its learning point a place cell fires (the code's range), offline",
    ),
    ("analyse", "aliasing"): (
        "gridbot.analysis.aliasing",
        "whether the network's place fields alias in a 30 m room, mapped open loop",
    ),
    ("analyse", "band"): (
        "gridbot.analysis.band",
        "where a run's near-wall band has no place field, and the follower's standoff",
    ),
    ("analyse", "compass"): (
        "gridbot.analysis.compass",
        "an offline heading compass on a run's recorded scans (not the network)",
    ),
    ("analyse", "fine-map"): (
        "gridbot.analysis.fine_map",
        "an ideal fine border-map memory replayed from a run's recorded scans (not the network)",
    ),
}

GROUP_HELP = {
    "bench": "benchmarks (print JSON)",
    "world": "inspect worlds",
    "analyse": "research tools on runs and the model",
}

#: options whose value is a list of numbers that may start with a minus sign
#: (``--start -1,1,90``), which argparse alone would take for an option
NUMBER_LIST_OPTIONS = ("--start", "--pose")
_NUMBER_LIST = re.compile(r"-\d*\.?\d+(e[-+]?\d+)?(,\s*-?\d*\.?\d+(e[-+]?\d+)?)*", re.I)

_MARKUP = (
    (re.compile(r":[a-z]+:`~?([^`]+)`"), r"\1"),  # :mod:`x`, :func:`~a.b`
    (re.compile(r"``([^`]+)``"), r"\1"),  # ``x``
    (re.compile(r"`([^`]+)`"), r"\1"),  # `x`
)


def plain(text: str) -> str:
    """``text`` without reStructuredText or Markdown code markup."""
    for pattern, repl in _MARKUP:
        text = pattern.sub(repl, text)
    return text


class HelpFormatter(argparse.HelpFormatter):
    """argparse's formatter, plain (markup taken out) and with every option's default:
    ``(default: X)`` is added to a help text that does not already name its default."""

    def _format_text(self, text: str) -> str:
        return super()._format_text(plain(text))

    def _get_help_string(self, action: argparse.Action) -> str:
        text = plain(action.help or "")
        default = action.default
        quiet = default is None or default is False or default == argparse.SUPPRESS
        if action.option_strings and not quiet and action.nargs != 0 and "default" not in text:
            text += " (default: %(default)s)"
        return text


def _load(module: str):
    return importlib.import_module(module)


def build_parser() -> argparse.ArgumentParser:
    from gridbot import __version__

    parser = argparse.ArgumentParser(
        prog="gridbot", description=DESCRIPTION, formatter_class=HelpFormatter
    )
    parser.add_argument(
        "--version", action="version", version=f"gridbot {__version__}", help="print the version"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    groups: dict[str, argparse._SubParsersAction] = {}
    for (command, subcommand), (module, help_text) in COMMANDS.items():
        if subcommand is None:
            p = sub.add_parser(
                command, help=help_text, description=help_text, formatter_class=HelpFormatter
            )
        else:
            if command not in groups:
                text = GROUP_HELP.get(command, command)
                g = sub.add_parser(
                    command, help=text, description=text, formatter_class=HelpFormatter
                )
                groups[command] = g.add_subparsers(dest="subcommand", required=True)
            p = groups[command].add_parser(
                subcommand, help=help_text, description=help_text, formatter_class=HelpFormatter
            )
        p.set_defaults(_module=module)
        try:
            _load(module).add_arguments(p)
        except ModuleNotFoundError as exc:  # a command whose module is not written yet
            if exc.name is None or not module.startswith(exc.name):
                raise
            p.set_defaults(_missing=str(exc))
    return parser


def attach_number_lists(argv: Sequence[str]) -> list[str]:
    """``--start -1,1,90`` as ``--start=-1,1,90``, so argparse takes a value that starts
    with a minus sign as the option's value (for :data:`NUMBER_LIST_OPTIONS`)."""
    argv = list(argv)
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token == "--":
            out.extend(argv[i:])
            break
        following = argv[i + 1] if i + 1 < len(argv) else None
        if token in NUMBER_LIST_OPTIONS and following and _NUMBER_LIST.fullmatch(following):
            out.append(f"{token}={following}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(attach_number_lists(sys.argv[1:] if argv is None else argv))
    if getattr(args, "_missing", None):
        print(f"gridbot: this command is not available yet ({args._missing})", file=sys.stderr)
        return 2
    from gridbot.errors import GridbotError

    try:
        return int(_load(args._module).main(args) or 0)
    except GridbotError as exc:
        print(f"gridbot: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("gridbot: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
