"""``python -m dhp.synth [DIRECTORY]``: write the shipped catalogue (default: the package's
``data`` folder), keeping the calibration section of its ``PROVENANCE.md``."""

from __future__ import annotations

import pathlib
import sys

from dhp.synth.writer import write_catalog


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) > 1 or (args and args[0].startswith("-")):
        print("usage: python -m dhp.synth [DIRECTORY]", file=sys.stderr)
        return 2
    target = pathlib.Path(args[0]) if args else pathlib.Path(__file__).resolve().parents[1] / "data"
    for written in write_catalog(target):
        print(written)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
