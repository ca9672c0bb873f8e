"""Shared by the experiment tests (not a test module): tiny configs and a Ray head process."""

from __future__ import annotations

import json
from pathlib import Path

from muybridge import DATA_DIR

SEED_GAIT = DATA_DIR / "seed" / "trot.gait"


def tiny_config(path: Path, *, population=6, generations=2, seed=3, cycles=1,
                extra: str = "") -> Path:
    """A run small enough for a test: a handful of individuals, one measured cycle."""
    path.write_text(f"""
[optimise]
name = "tiny"
froude = 1.31
seed_gait = "{SEED_GAIT}"
grammar = "concatenating"
extensions = ["stance_warp", "seed_gain"]
[ge]
population_size = {population}
generations = {generations}
elite_size = 1
max_init_depth = 6
seed = {seed}
[sim]
cycles = {cycles}
warmup_cycles = 1
[fitness]
invalid = "graded"
[verify]
cycles = 3
warmup_cycles = 1
{extra}
""")
    return path


def comparable(run_dir: Path) -> dict:
    """What must not depend on the executor: per-generation scores and the best."""
    stats = json.loads((run_dir / "stats.json").read_text())["generations"]
    keep = [{k: v for k, v in row.items() if "seconds" not in k} for row in stats]
    summary = json.loads((run_dir / "summary.json").read_text())
    return {"stats": keep, "best": summary["best"]["phenotype"],
            "score": summary["best"]["score"]}
