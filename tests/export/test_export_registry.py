"""`muybridge export`: kinds come from EXPORTS and from sibling export_<kind>.py modules."""

from __future__ import annotations

import argparse

from muybridge.commands import export


def test_registered_kinds_become_subcommands(monkeypatch):
    def add(kinds: argparse._SubParsersAction) -> None:
        p = kinds.add_parser("probe")
        p.set_defaults(handler=lambda args: "ran")

    monkeypatch.setitem(export.EXPORTS, "probe", add)
    parser = argparse.ArgumentParser()
    export.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["export", "probe"])
    assert args.export_kind == "probe" and args.handler(args) == "ran"


def test_discovery_finds_only_export_modules():
    assert all(name.startswith("export_") for name in export._discovered())
