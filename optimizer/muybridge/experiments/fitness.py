"""The GE fitness of motion phenotypes: phenotype -> gait -> physics horse -> score (thesis §8.1.2).

`MotionFitness` evaluates a batch of phenotypes in this process (one `PhysicsFitness`, reused);
the executors (`executors`) run one per worker. Results are `(score, details)` pairs: the score
the GE minimises and a small JSON-able record (the engine averages its numbers per generation).

Invalid motion is scored in one of two ways (`FitnessSpec.invalid`):

- ``"thesis"`` (§8.2.1, faithful): every invalid motion (unstable, flip, fall, vertical
  excursion), every motion with a component off by 100 % or more, and every phenotype that is
  not a motion scores WORST_SCORE (10000).
- ``"graded"`` (extension): the same ranks among valid motion, but the worst class is split so
  that a population with no valid motion still has something to climb, always worse than any
  valid in-range score (those are capped at 10000):

  ======================================  ==========================================
  valid, every component in range         the thesis score (< 10000)
  valid, a component off by >= 100 %       10000 + 1000 * total / (total + 1000)
  invalid motion (fell, flipped, ...)      11000 + 9000 * (1 - survived / simulated)
  not a motion (bad phenotype, NaN)        20000 (= GRADED_WORST, also the GE's worst)
  ======================================  ==========================================

  where `total` is the sum of the weighted components (eq 8.9) and `survived` the time until
  the first validity limit was crossed (`Measurements.first_tilt_time`, the explosion time).

The thesis score is always in the details (`thesis_score`), so both readings can be reported.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

from ..fitness.physics import (
    WORST_SCORE,
    Evaluation,
    FitnessWeights,
    PhysicsFitness,
    ValidityLimits,
)
from ..sim.simulator import SimConfig
from .phenotype import PhenotypeError, phenotype_motion

INVALID_MODES = ("thesis", "graded")
OUT_OF_RANGE_BASE = WORST_SCORE  # 10000
INVALID_BASE = 11_000.0
GRADED_WORST = 20_000.0


@dataclass(frozen=True)
class FitnessSpec:
    """Everything a worker needs to build the fitness (picklable: it travels to processes and
    Ray actors)."""

    sim: SimConfig = field(default_factory=SimConfig)
    weights: FitnessWeights = field(default_factory=FitnessWeights)
    limits: ValidityLimits = field(default_factory=ValidityLimits)
    invalid: str = "thesis"
    symmetry: str = "SYM"
    model: str | None = None  # horse model file (default: the Dutch Warmblood)
    kd: str | None = None  # spring-damper file (default: the model's)

    def __post_init__(self) -> None:
        if self.invalid not in INVALID_MODES:
            raise ValueError(f"invalid must be one of {INVALID_MODES}, got {self.invalid!r}")

    @property
    def worst(self) -> float:
        """The score of a phenotype that is not a motion (also the GE's `worst_score`)."""
        return GRADED_WORST if self.invalid == "graded" else WORST_SCORE

    def with_threads(self, threads: int | None) -> FitnessSpec:
        return replace(self, sim=replace(self.sim, threads=threads))


def survival_fraction(ev: Evaluation) -> float:
    """Fraction of the simulated time before the run first crossed a validity limit."""
    return ev.measurements.survival


def graded_score(ev: Evaluation) -> float:
    """The graded score of one evaluation (see the module doc)."""
    if ev.measurements.nonfinite_targets:
        return GRADED_WORST
    if not ev.valid:
        return INVALID_BASE + (GRADED_WORST - INVALID_BASE) * (1.0 - survival_fraction(ev))
    if ev.out_of_range:
        total = sum(v for v in ev.components.values() if math.isfinite(v))
        return OUT_OF_RANGE_BASE + 1000.0 * total / (total + 1000.0)
    return ev.fitness


def _pair(values: Mapping[str, float], a: str, b: str) -> float:
    return (values[a] + values[b]) / 2


def details(ev: Evaluation, score: float) -> dict[str, Any]:
    """The per-individual record kept by the engine (numbers average per generation)."""
    m = ev.measurements
    d: dict[str, Any] = {
        "thesis_score": ev.fitness,
        "valid": 1.0 if ev.valid else 0.0,
        "in_range": 1.0 if ev.valid and not ev.out_of_range else 0.0,
        "survival": survival_fraction(ev),
        "duty_fore": _pair(m.duty_factor, "FL", "FR"),
        "duty_hind": _pair(m.duty_factor, "HL", "HR"),
        "stride_fore": _pair(m.stride_length, "FL", "FR"),
        "stride_hind": _pair(m.stride_length, "HL", "HR"),
        "distance": m.distance,
        "velocity": m.velocity,
        "energy_per_cycle": m.energy_per_cycle,
        "min_height": m.min_height,
        "max_pitch_deg": m.max_pitch_deg,
        "balance_share": m.balance_torque_share,
    }
    for k, v in ev.components.items():
        d[f"c_{k}"] = v
    if ev.invalid_reason:
        d["invalid_reason"] = ev.invalid_reason
    if ev.out_of_range:
        d["out_of_range"] = ",".join(ev.out_of_range)
    return {k: (v if not isinstance(v, float) or math.isfinite(v) else None)
            for k, v in d.items()}


class MotionFitness:
    """Scores motion phenotypes in this process."""

    def __init__(self, spec: FitnessSpec) -> None:
        self.spec = spec
        self.physics = PhysicsFitness(spec.sim, spec.weights, spec.limits, skeleton=spec.model,
                                      kd=spec.kd)

    @property
    def predictions(self):  # type: ignore[no-untyped-def]
        return self.physics.predictions

    def weights_for(self, weights: Mapping[str, float] | None) -> FitnessWeights:
        """The spec's weights with a schedule epoch's weights (Table 8.3) laid over them."""
        if not weights:
            return self.spec.weights
        return FitnessWeights(**{**asdict(self.spec.weights), **dict(weights)})

    def score(self, ev: Evaluation) -> float:
        return graded_score(ev) if self.spec.invalid == "graded" else ev.fitness

    def evaluate_gaits(self, gaits: Sequence[object],
                       weights: Mapping[str, float] | None = None) -> list[Evaluation]:
        return self.physics.evaluate(gaits, self.weights_for(weights))

    def evaluate(self, phenotypes: Sequence[str],
                 weights: Mapping[str, float] | None = None) -> list[tuple[float, dict]]:
        """(score, details) per phenotype, in order; never raises for a bad phenotype."""
        gaits: list[object] = []
        where: list[int] = []
        out: list[tuple[float, dict] | None] = [None] * len(phenotypes)
        for i, text in enumerate(phenotypes):
            try:
                blocks = phenotype_motion(text, self.spec.symmetry)
            except PhenotypeError as exc:
                out[i] = (self.spec.worst, {"error": str(exc)[:200], "valid": 0.0})
                continue
            gaits.append(blocks[0] if len(blocks) == 1 else blocks)
            where.append(i)
        for i, ev in zip(where, self.evaluate_gaits(gaits, weights), strict=True):
            s = self.score(ev)
            out[i] = (s, details(ev, s))
        return out  # type: ignore[return-value]

    def close(self) -> None:
        self.physics.close()

    def __enter__(self) -> MotionFitness:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
