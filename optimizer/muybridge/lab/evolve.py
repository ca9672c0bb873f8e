""""Evolve from here": a small GE optimisation (`experiments.runner.optimise`) seeded with the
motion on the Lab's screen, under the Lab's own physics settings (issue 16, beyond the thesis).

The hand-made motion is points read through B-splines; the motion grammars build on sums of
sinusoids, so the seed is the nearest sum of sinusoids of each curve (FIT_HARMONICS, every
term of at least FIT_THRESHOLD degrees), and it is one of generation 0 (`seed_in_population`),
so the run can only improve on it. The project's seed fit (harmonics 1-12, terms >= 0.25
degrees) is too coarse here: on the evolved Fr 0.75 trot in points it is 0.6 degrees off and
scores 21.3 against the points' 3.6; harmonics 1-20 are 0.04 degrees off and score 3.63.
Everything else is the `trot-concatenating` config (Listing 8.1 + stance warp and seed gain,
graded scores) at the Lab's gait, Froude number, phase offsets, friction, balance mode, time
step and spring-dampers.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..experiments.config import load_config
from ..experiments.runner import motion_of, optimise
from ..motion.fourier import fit_sinusoids
from ..motion.gaitfile import ExprCurve, GaitMotion, write_gait
from ..sim.kd import format_kd
from .live import LabError, LivePhysics

BASE_CONFIG = "trot-concatenating"
POPULATION = 20
GENERATIONS = 10
FIT_HARMONICS = (1, 20)
FIT_THRESHOLD = 0.01  # degrees


class EvolutionStopped(LabError):
    """The user stopped the run (raised inside the GE loop, caught by `Evolution.run`)."""


@dataclass
class Generation:
    generation: int
    generations: int
    best: float
    average: float
    motion: GaitMotion | None  # the best so far


class Evolution:
    """One evolve-from-here run in `workdir` (a fresh directory)."""

    def __init__(self, lab: LivePhysics, workdir: str | Path, *, population: int = POPULATION,
                 generations: int = GENERATIONS, seed: int = 1) -> None:
        if lab.symmetry != "SYM":
            raise LabError("evolve needs a SYM motion (the motion grammars write 12 curves)")
        self.workdir = Path(workdir)
        self.workdir.mkdir(parents=True, exist_ok=True)
        seed_file = self.workdir / "hand.gait"
        kd_file = self.workdir / "hand.kd"
        motion = lab.gait_motion()
        fitted = {name: ExprCurve.from_sinusoids(
            fit_sinusoids(curve, harmonics=FIT_HARMONICS, threshold=FIT_THRESHOLD))
                  for name, curve in motion.curves.items()}
        write_gait(seed_file, GaitMotion("GAIT", "SIN", "SYM", fitted), comments=[
            "The Motion Lab's hand-made motion as sums of sinusoids (the seed of an "
            "evolve-from-here run)."])
        kd_file.write_text(format_kd([(d, k, b) for d, (k, b) in lab.kd.items()],
                                     "the Motion Lab's spring-dampers"), encoding="utf-8")
        base = load_config(BASE_CONFIG)
        sim = lab.score_config()
        config = replace(base, name="lab-evolve", gait=lab.settings.gait,
                         froude=lab.settings.froude, seed_gait=str(seed_file.resolve()),
                         seed_in_population=True, kd=str(kd_file.resolve()),
                         sim=replace(sim, threads=None, cycles=base.sim.cycles,
                                     warmup_cycles=base.sim.warmup_cycles),
                         description="evolved from the Motion Lab's hand-made motion")
        # the base's elite and tournament sizes are for 75: scaled down for small populations
        ge = base.ge
        self.config = config.with_ge(
            population_size=population, generations=generations, seed=seed,
            elite_size=max(1, min(ge.elite_size, population // 5)),
            tournament_size=max(2, min(ge.tournament_size, population // 3)))
        self.seed_motion = GaitMotion("GAIT", "SIN", "SYM", fitted)
        self._stop = threading.Event()

    def stop(self) -> None:
        self._stop.set()

    def run(self, on_generation: Callable[[Generation], None]) -> dict[str, Any]:
        """Run to the end (or `stop()`); `on_generation` gets each generation's best. Returns
        {"stopped", "best_motion", "best_score", "summary"}."""
        total = self.config.ge.generations

        def each(stats: Any, engine: Any) -> None:
            if self._stop.is_set():
                raise EvolutionStopped("stopped")
            best = engine.best
            motion = _single(motion_of(best.phenotype, self.config)) if best.phenotype \
                else None
            on_generation(Generation(stats.generation, total, float(stats.best),
                                     float(stats.average), motion))

        try:
            summary = optimise(self.config, self.workdir / "run", progress=False,
                               verify_best=False, on_generation=each)
        except EvolutionStopped:
            return {"stopped": True, "best_motion": None, "best_score": None, "summary": None}
        phenotype = summary["best"]["phenotype"]
        motion = _single(motion_of(phenotype, self.config)) if phenotype else None
        return {"stopped": False, "best_motion": motion, "best_score": summary["best"]["score"],
                "summary": summary}


def _single(motion: object) -> GaitMotion | None:
    return motion if isinstance(motion, GaitMotion) else None
