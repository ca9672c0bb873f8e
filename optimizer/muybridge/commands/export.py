"""`muybridge export KIND`: write the project's results for other programs.

Kinds register themselves: `EXPORTS` maps a kind to a function adding its sub-parser, and every
sibling module named `export_<kind>.py` (e.g. `export_usd.py`) that defines
`register_export(kinds)` is added automatically, so a new exporter is one new file. Handlers
keep their heavy imports (pxr, jsonschema, matplotlib) inside, so `muybridge --help` stays
instant.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
from collections.abc import Callable
from pathlib import Path

#: kind -> function adding its sub-parser to the `export` kinds
EXPORTS: dict[str, Callable[[argparse._SubParsersAction], None]] = {}


def _discovered() -> list[str]:
    here = Path(__file__).parent
    return sorted(m.name for m in pkgutil.iter_modules([str(here)])
                  if m.name.startswith("export_"))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="export gait libraries and animations (JSON for Godot, "
                                      "USD for DCC tools)")
    kinds = p.add_subparsers(dest="export_kind", metavar="KIND", required=True)
    for add in EXPORTS.values():
        add(kinds)
    for name in _discovered():
        module = importlib.import_module(f"{__package__}.{name}")
        module.register_export(kinds)
