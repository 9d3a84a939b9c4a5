"""Shared output helpers of the commands: tables through :mod:`wrprofile.tables`, ``--quiet``.

A table goes to ``-o OUT.csv`` as plain CSV with the metadata in ``OUT.csv.json``, or to
``OUT.parquet`` with the metadata inside (``docs/jobs.md``); the metadata records the
command and its options next to what the table is.
"""

from __future__ import annotations

import sys

__all__ = ["command_metadata", "write_output", "write_stdout_table", "add_quiet", "say", "add_renamed"]


def command_metadata(args, **extra) -> dict:
    """``{"command": "wrprofile NAME", "options": {...}}`` from parsed arguments, plus ``extra``."""
    options = {k: v for k, v in sorted(vars(args).items())
               if k not in ("func", "command", "quiet_stdout") and (v is None or isinstance(v, (bool, int, float, str, list, tuple)))}
    return {"command": f"wrprofile {getattr(args, 'command', '') or ''}".strip(), "options": options, **extra}


def write_output(data, path, args, **metadata) -> list:
    """Write a table (DataFrame or column mapping) to ``path`` with the command's metadata."""
    from wrprofile.tables import write_table

    return write_table(data, path, metadata=command_metadata(args, **metadata))


def write_stdout_table(data) -> None:
    """The table as plain CSV on stdout (the metadata is not printed: use ``-o FILE``)."""
    from wrprofile.tables import csv_text

    sys.stdout.write(csv_text(data))


def rows_every_mm(y) -> range:
    """Row indices of the shifts ``y`` [mm] about 1 mm apart: the on-screen summary of a
    table too wide to print whole (``hertz``, ``creep`` without ``-o``)."""
    import numpy as np

    step = max(1, int(round(1.0 / np.median(np.diff(y))))) if len(y) > 1 else 1
    return range(0, len(y), step)


def add_quiet(parser) -> None:
    """``-q/--quiet``: print nothing on success except what was asked for (``--json``, ``-o -``)."""
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print nothing on success (files are still written; errors still go to stderr)")


def say(args, *values, **kwargs) -> None:
    """``print`` unless ``--quiet``."""
    if not getattr(args, "quiet", False):
        print(*values, **kwargs)


class _RenamedOption(__import__("argparse").Action):
    """An option renamed to carry its unit: refused, naming the new spelling."""

    def __init__(self, option_strings, dest, *, new: str, unit: str = "", **kwargs):
        import argparse

        kwargs["nargs"] = "*"
        kwargs["help"] = argparse.SUPPRESS
        super().__init__(option_strings, dest=argparse.SUPPRESS, **kwargs)
        self.new, self.unit = new, unit

    def __call__(self, parser, namespace, values, option_string=None):
        import argparse

        unit = f" {self.unit}" if self.unit else ""
        raise argparse.ArgumentError(
            None, f"{option_string} was renamed {self.new}{unit}: the unit is in the name (check the value's unit)")


def add_renamed(parser, old: str, new: str, unit: str = "") -> None:
    """Register ``old`` as a hidden option that is refused with a message naming ``new``.

    Keeping the old spelling registered also stops argparse from taking it as an
    abbreviation of the new one (``--curve-radius`` would otherwise match
    ``--curve-radius-m`` and read millimetres as metres).
    """
    parser.add_argument(old, action=_RenamedOption, new=new, unit=unit)
