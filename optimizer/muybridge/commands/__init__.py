"""CLI command modules; `muybridge.cli` registers each one named here, in this order."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Any

COMMAND_MODULES: list[str] = [
    "info",
    "model",
    "predict",
    "plot",
    "seed",
    "map",
    "ge",
    "simulate",
    "export",
    "kgts",
    "terrain",
    "realism",
    "midi",
    "adjusters",
    "optimise",
    "experiment",
    "demo",
    "morph",
    "sd",
    "herd",
    "retarget",
    "lab",
]


@dataclass
class CommandResult:
    """What a command hands back: `data` for --json, `text` for people."""

    data: dict[str, Any] = field(default_factory=dict)
    text: str = ""
    exit_code: int = 0


def add_profile_flag(parser: argparse.ArgumentParser, default: str | None = "") -> None:
    """--profile NAME; `default` "" means the default profile, None "the config's"."""
    from ..biomech.profiles import DEFAULT_PROFILE, PROFILES

    parser.add_argument("--profile", choices=PROFILES,
                        default=DEFAULT_PROFILE if default == "" else default,
                        help="gait profile of the predictions: thesis (Tables 4.1, 4.2) or "
                             "horse (equine measurements, data/gaits/profiles/horse.toml); "
                             + (f"default {DEFAULT_PROFILE}" if default == "" else
                                "default: the config's [sim] profile"))


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
