"""CLI command modules; `muybridge.cli` registers each one named here, in this order."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path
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


def add_session_flags(parser: argparse.ArgumentParser, what: str) -> None:
    """--session SESSION.mid and how it is replayed (`midi.session.session_kgts`, as the game
    replays it): --midi-map, --froude, --mode, --auto-check, --tail; `what` says what the
    session becomes."""
    from ..kgts.data import AUTO_CHECKS, MODES

    parser.add_argument("--session", type=Path, default=None, metavar="SESSION.mid",
                        help=f"{what}: a controller session (`muybridge midi record` / "
                             "`midi script`) replayed as the game does, from --froude, in one "
                             "--mode, until --tail s after its end")
    parser.add_argument("--midi-map", type=Path, default=None,
                        help="controller map for --session (default: godot_project/config/"
                             "midi_map.json)")
    parser.add_argument("--froude", type=float, default=1.0,
                        help="--session: starting Froude number (1.0, as the game)")
    parser.add_argument("--mode", choices=MODES, default=None,
                        help="--session: the KGTS mode (default: the library's)")
    parser.add_argument("--auto-check", choices=AUTO_CHECKS, default=None,
                        help="--session: when automatic mode reads its slider")
    parser.add_argument("--tail", type=float, default=1.0,
                        help="--session: seconds played after its end (1.0, as the game)")


def session_from_flags(library: Any, args: argparse.Namespace) -> tuple[Any, float]:
    """The reference KGTS replaying `add_session_flags`' session, and the time it runs to."""
    from ..midi.session import session_kgts

    return session_kgts(library, args.session, midi_map=args.midi_map, froude=args.froude,
                        mode=args.mode, auto_check=args.auto_check, tail=args.tail)


def add_profile_flag(parser: argparse.ArgumentParser, default: str | None = "",
                     uses: str = "the predictions", unset: str = "the config's [sim] profile"
                     ) -> None:
    """--profile NAME; `default` "" means the default profile, None `unset` (the help's
    wording: by default the config's); `uses` says what the profile sets."""
    from ..biomech.profiles import DEFAULT_PROFILE, PROFILES

    parser.add_argument("--profile", choices=PROFILES,
                        default=DEFAULT_PROFILE if default == "" else default,
                        help=f"gait profile of {uses}: thesis (Tables 4.1, 4.2) or "
                             "horse (equine measurements, data/gaits/profiles/horse.toml); "
                             + (f"default {DEFAULT_PROFILE}" if default == "" else
                                f"default: {unset}"))


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
