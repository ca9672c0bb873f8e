#!/usr/bin/env python3
"""The "After, in full" tables of results/realism/README.md, from the reports beside it.

`tools/realism-report.sh` runs this last, so the README's numbers are always those of the
committed `*.json` reports (written by `muybridge realism --out`):

    tools/realism_tables.py [--dir results/realism]      # rewrite the README's table block
    tools/realism_tables.py --print                      # print the block instead

The block sits between the README's `<!-- tables -->` and `<!-- /tables -->` lines.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- tables -->", "<!-- /tables -->"

#: (report, title) in the README's order; the turning sessions add the turn columns
REPORTS = (
    ("plan-ref", "Table 10.2 plan, reference trace"),
    ("plan-godot", "Table 10.2 plan, Godot telemetry"),
    ("plan-usd", "Table 10.2 plan, exported USD (skinned mesh)"),
    ("session-ref", "60 s sweep, reference trace"),
    ("session-godot", "60 s sweep, Godot telemetry"),
    ("session-usd", "60 s sweep, exported USD (skinned mesh)"),
    ("turns-ref", "58 s turning session, reference trace"),
    ("turns-godot", "58 s turning session, Godot telemetry"),
    ("hills-ref", "58 s turning session on the hills, reference trace"),
    ("hills-godot", "58 s turning session on the hills, Godot telemetry"),
)
GAITS = ("walk", "trot", "canter", "gallop")
HEAD = ("segment", "slide p95 / max (cm)", "stance height p5 / p95 (cm)",
        "deepest stance / swing (cm)", "contact / swing agreement", "max jump × body",
        "heave (cm) / pitch (°)", "suspensions", "speed (m/s)")
TURN_HEAD = ("roll (°)", "tightest turn (m)", "turn error")


def _cm(x: float) -> str:
    return f"{x * 100:.1f}"


def _row(label: str, s: dict, turns: bool, gait: bool) -> str:
    cells = [label, f"{_cm(s['slide_p95'])} / {_cm(s['slide_max'])}",
             f"{_cm(s['stance_height_p5'])} / {_cm(s['stance_height_p95'])}",
             f"{_cm(s['penetration_stance'])} / {_cm(s['penetration_swing'])}",
             f"{s['contact_agreement']:.0%} / {s['swing_agreement']:.0%}".replace("%", " %"),
             f"{s['jump_ratio_max']:.1f}"]
    if gait:
        cells += [f"{_cm(s['heave'])} / {s['pitch']:.1f}",
                  f"{s['suspensions']} ({s['suspension_seconds']:.2f} s)", f"{s['speed']:.2f}"]
        if turns:
            radius = s.get("turn_radius_min")
            cells += [f"{s['roll']:.1f}", "-" if radius is None else f"{radius:.1f}",
                      f"{(s.get('turn_error_max') or 0.0):.1%}".replace("%", " %")]
    else:
        cells += ["-"] * (len(HEAD) - 6 + (len(TURN_HEAD) if turns else 0))
    return "| " + " | ".join(cells) + " |"


def _worst(segs: list[dict]) -> dict:
    """The worst of each measure over the transitions (the direction that misses the bar)."""
    low = ("stance_height_p5", "penetration_stance", "penetration_swing", "contact_agreement",
           "swing_agreement")  # worse when lower; the rest worse when higher
    high = ("slide_p95", "slide_max", "stance_height_p95", "jump_ratio_max")
    return {k: (min if k in low else max)(s[k] for s in segs) for k in low + high}


def table(name: str, title: str, report: dict) -> str:
    segs = report["segments"]
    turns = name.startswith(("turns", "hills"))
    head = HEAD + (TURN_HEAD if turns else ())
    lines = [f"**{title}** (`{name}.json`, {report['frames']} frames)", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += [_row(g, segs[g], turns, True) for g in GAITS if g in segs]
    moves = [s for k, s in segs.items() if "->" in k]
    if moves:
        lines.append(_row(f"{len(moves)} transitions (worst)", _worst(moves), turns, False))
    return "\n".join(lines)


def block(directory: Path) -> str:
    parts = []
    for name, title in REPORTS:
        path = directory / f"{name}.json"
        if not path.is_file():
            raise SystemExit(f"realism_tables: {path}: missing (run tools/realism-report.sh)")
        parts.append(table(name, title, json.loads(path.read_text())))
    return "\n\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dir", type=Path, default=REPO / "results" / "realism")
    p.add_argument("--print", action="store_true", help="print the block, change nothing")
    a = p.parse_args(argv)
    text = block(a.dir)
    if a.print:
        print(text)
        return 0
    readme = a.dir / "README.md"
    old = readme.read_text()
    if old.count(BEGIN) != 1 or old.count(END) != 1:
        print(f"realism_tables: {readme}: needs one {BEGIN} and one {END} line", file=sys.stderr)
        return 2
    head, rest = old.split(BEGIN)
    readme.write_text(f"{head}{BEGIN}\n\n{text}\n\n{END}{rest.split(END)[1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
