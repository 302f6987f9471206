"""``gridbot export RUN --nwb FILE --nir FILE --mcap FILE --rosbag2 DIR [--force]``: a
finished run in other formats.

One flag per entry of :data:`gridbot.export.FORMATS` (docs/formats.md). A FILE that
exists is refused, and nothing is written, unless ``--force``.
"""

from __future__ import annotations

import argparse

from gridbot.export import FORMATS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", metavar="RUN", help="a finished run folder (e.g. runs/latest)")
    for name, fmt in FORMATS.items():
        meta = "DIR" if fmt.kind == "dir" else "FILE"
        parser.add_argument(f"--{name}", metavar=meta, help=f"write {fmt.help}")
    parser.add_argument("--force", action="store_true", help="replace FILEs that exist")


def main(args: argparse.Namespace) -> int:
    from gridbot.errors import ValidationError
    from gridbot.export import export

    targets = {name: getattr(args, name) for name in FORMATS if getattr(args, name, None)}
    if not targets:
        flags = ", ".join(
            f"--{n} {'DIR' if f.kind == 'dir' else 'FILE'}" for n, f in FORMATS.items()
        )
        raise ValidationError(f"export: give at least one format ({flags})")
    done = export(args.run, targets, force=args.force)
    for name, s in done.items():
        skip = ("path", "bytes", "seconds", "per_topic")
        what = ", ".join(f"{k} {v}" for k, v in s.items() if k not in skip)
        print(f"{name}: {s['path']} ({s['bytes'] / 1e6:.2f} MB in {s['seconds']:.1f} s; {what})")
    return 0
