"""`muybridge export ...`: exports for the game (JSON gait library) and DCC tools (USD)."""

from __future__ import annotations

import argparse

from .export_usd import register_usd


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="export the horse and its gaits (usd)")
    ex = p.add_subparsers(dest="export_command", metavar="FORMAT", required=True)
    register_usd(ex)
