"""`muybridge adjusters ...`: the per-gait motion data and its Froude-dependent gait adjusters
(thesis §10.2, §10.3).

  adjusters motion    write data/gaits/motion/<gait>.gait from data/gaits/motion/sources.toml
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("adjusters", help="per-gait motion data and evolved gait adjusters "
                                         "(thesis 10.2)")
    ad = p.add_subparsers(dest="adjusters_command", metavar="SUBCOMMAND", required=True)

    m = ad.add_parser(
        "motion", help="write the four gaits' motion data from sources.toml",
        description="Build data/gaits/motion/<gait>.gait (and the JSON twin) for walk, trot, "
                    "canter and gallop as data/gaits/motion/sources.toml says: derived from "
                    "the trot seed with each gait's App. A.5 neck motion, or copied from a "
                    "(physics-optimised) gait file.")
    m.add_argument("--sources", type=Path, metavar="TOML",
                   help="sources file (default: data/gaits/motion/sources.toml)")
    m.add_argument("--out", type=Path, metavar="DIR", help="default: data/gaits/motion")
    add_json_flag(m)
    m.set_defaults(handler=run_motion)


def run_motion(args: argparse.Namespace) -> CommandResult:
    from ..motion.gaitdata import MOTION_DIR
    from ..seed.per_gait import SOURCES_FILE, load_sources, write_motion_data

    sources = load_sources(args.sources or SOURCES_FILE)
    written = write_motion_data(args.out or MOTION_DIR, sources)
    lines = [f"{w['gait']:<7} {w['source']:<8} from {w['from']:<22} -> {w['file']}"
             for w in written]
    return CommandResult(data={"written": written}, text="\n".join(lines))
