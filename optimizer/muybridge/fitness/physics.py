"""The physics-based fitness of a gait (thesis §8.1.2 eq 8.2-8.7, §8.3.1 / §8.4 eq 8.8-8.9,
§9.1.1 motion-curve deviation). Lower is better; 0 is unreachable (energy is always spent).

Scoring is a pure function of a `Measurements` record (`score`), so every formula is testable on
synthetic numbers; `PhysicsFitness` wires simulator + scoring for batches of candidate gaits
(the GE optimiser's entry point).

Readings of the thesis, made explicit:
- Eq 8.2: normalised value = |measured - predicted| / predicted x 10, per limb pair (the mean of
  FL and FR, of HL and HR). Eq 8.3: component = norm_fore^2 + norm_hind^2; eq 8.4/8.5 weight it.
- "Any score that is at least double the predicted score is automatically given the worst
  possible score": the normalised value lives in 0-10 (eq 8.2), and a measured value off by at
  least 100 % of its prediction (at least double it, or zero / negative) leaves that range; such
  a phenotype scores WORST_SCORE (valid motion, but `out_of_range` names the culprits). The rule
  applies to the components that carry weight.
- Energy, eq 8.6: energy score = weight x E / E_min, E the model's energy per gait cycle
  (sum |tau| |dtheta|, §8.1.2) and E_min = ENERGY_CONSTANT x model mass, the "minimal" energy,
  the constant set just below what the best motion available uses (see ENERGY_CONSTANT).
- Distance, eq 8.8: read literally ("distance travelled x weight", added to a score that is
  minimised) it would reward standing still. §8.3.1 calls it a "distance error", so: the same
  normalised error as eq 8.2 against the distance the predicted velocity (eq 4.2) covers in the
  measured time, squared: distance score = weight x (|d - d_pred| / d_pred x 10)^2 (eq 8.9 adds
  it). With the §8.4 weight of 3 it rewards travelling as far as the Froude number says.
- Motion-curve deviation (§9.1.1): the per-limb mean |actual - target| summed over the four
  limbs, normalised by DEVIATION_REFERENCE_DEG: deviation score = weight x sum / reference.
- Band (an extension, not in the thesis; weight 0 by default): eq 8.3 trades accuracy against
  energy smoothly, so the optimum may sit just outside a tolerance a user needs (the issue's
  15 %). The band component adds, per measure (fore/hind stride and duty factor), the squared
  normalised error beyond `band_width` (relative): band score = weight x sum max(0, norm -
  10 x band_width)^2; inside the band it adds nothing.
- Flight (an extension, weight 0 by default): chapter 8's components never see how high a
  hoof swings, and GE found trots and walks that lift the hooves 0.6-0.8 m
  (data/gaits/motion/README.md). Per limb pair, the hoof flight (`sim.measure`) beyond
  `flight_fore` / `flight_hind` costs its normalised excess squared: flight score = weight x
  sum max(0, 10 (h - limit) / limit)^2. The default limits are 1.5 x what the published trot
  (data/seed/trot.gait, Back et al. 1995 joint angles) lifts this model's hooves with the
  trunk standing: 0.18 m fore, 0.11 m hind.
- Invalid motion (§8.2.1: "unstable ... flip, fall or move vertically over some threshold"):
  see `sim.measure.ValidityLimits`; an invalid run scores WORST_SCORE and never raises. Its
  simulation stops once the score is settled (`sim.measure` "Early stopping"; same scores).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..biomech import predict_gait
from ..model.skeleton import Skeleton
from ..sim.control import Gait
from ..sim.measure import Measurements, ValidityLimits, _finite, invalid_reason
from ..sim.simulator import SimConfig, Simulator

WORST_SCORE = 10_000.0
"""The worst score the system allows: every invalid or out-of-range phenotype gets it, and a
valid score is capped at it (weights of a few units keep valid scores far below)."""

NORMALISED_RANGE = 10.0  # eq 8.2: the normalised error lives in 0-10

ENERGY_CONSTANT = 24.0
"""J per kg per gait cycle: E_min = ENERGY_CONSTANT x model mass (§8.1.2). "Slightly less than
the energy the best available motion uses": the seed trot (data/seed/trot.gait) measures 25.6,
26.8, 27.8, 28.1 J/kg/cycle at Fr 0.5, 1, 1.5, 2 (default KD and settings, 6 cycles), so 24 is
about 0.9 x its Fr 1 value. Recalibrate when the optimiser has found a better trot."""

DEVIATION_REFERENCE_DEG = 5.0
"""Mean |actual - target| per limb that scores 1 per limb in the deviation component."""


@dataclass(frozen=True)
class FitnessWeights:
    """User weights of the components (eq 8.4-8.6, 8.8; §9.1.1). Thesis defaults: stride, duty
    and energy 1; distance only in §8.3.1 (1-2) and §8.4 (3); deviation only in §9.1.1; band
    (an extension) 0, its width a relative error."""

    stride: float = 1.0
    duty: float = 1.0
    energy: float = 1.0
    distance: float = 0.0
    deviation: float = 0.0
    band: float = 0.0
    band_width: float = 0.15
    flight: float = 0.0
    flight_fore: float = 0.27  # m, the limits of the flight component (module doc)
    flight_hind: float = 0.17

    def __post_init__(self) -> None:
        for k, v in asdict(self).items():
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"fitness weight {k} must be finite and >= 0, got {v}")
        if not 0 < self.band_width < 1:
            raise ValueError(f"band_width must lie in (0, 1), got {self.band_width}")
        if not (self.flight_fore > 0 and self.flight_hind > 0):
            raise ValueError("flight_fore and flight_hind must be > 0 (m)")


@dataclass(frozen=True)
class Predictions:
    """Dynamic-similarity predictions for a gait at a Froude number (eq 4.2-4.4, Table 4.2)."""

    gait: str
    froude: float
    hip_height: float
    velocity: float
    stride_frequency: float
    stride_length: float
    duty_fore: float
    duty_hind: float

    @classmethod
    def for_gait(cls, gait: str, froude: float, hip_height: float,
                 profile: str = "thesis") -> Predictions:
        p = predict_gait(gait, froude, hip_height, profile=profile)
        return cls(gait=gait, froude=froude, hip_height=hip_height, velocity=p.velocity,
                   stride_frequency=p.stride_frequency, stride_length=p.stride_length,
                   duty_fore=p.duty_factor_fore, duty_hind=p.duty_factor_hind)


@dataclass
class Score:
    fitness: float
    valid: bool
    invalid_reason: str | None = None
    out_of_range: list[str] = field(default_factory=list)
    components: dict[str, float] = field(default_factory=dict)  # weighted, they sum to fitness
    errors: dict[str, float] = field(default_factory=dict)  # normalised (eq 8.2), ratios

    def to_dict(self) -> dict:
        return _finite(asdict(self))  # type: ignore[return-value]


BAND_MEASURES = ("stride_fore", "stride_hind", "duty_fore", "duty_hind")


def normalised_error(measured: float, predicted: float) -> float:
    """Eq 8.2: |measured - predicted| / predicted x 10 (inf for a non-finite measurement)."""
    if not math.isfinite(measured):
        return math.inf
    return abs(measured - predicted) / predicted * NORMALISED_RANGE


def component_score(norm_fore: float, norm_hind: float) -> float:
    """Eq 8.3."""
    return norm_fore ** 2 + norm_hind ** 2


def score(m: Measurements, pred: Predictions, mass: float,
          weights: FitnessWeights | None = None, limits: ValidityLimits | None = None,
          energy_constant: float = ENERGY_CONSTANT) -> Score:
    """The fitness of one measured run (pure)."""
    w = weights or FitnessWeights()
    reason = invalid_reason(m, limits or ValidityLimits())
    if reason is not None:
        return Score(fitness=WORST_SCORE, valid=False, invalid_reason=reason)

    def pair(values: dict[str, float], a: str, b: str) -> float:
        return (values[a] + values[b]) / 2

    err = {
        "stride_fore": normalised_error(pair(m.stride_length, "FL", "FR"), pred.stride_length),
        "stride_hind": normalised_error(pair(m.stride_length, "HL", "HR"), pred.stride_length),
        "duty_fore": normalised_error(pair(m.duty_factor, "FL", "FR"), pred.duty_fore),
        "duty_hind": normalised_error(pair(m.duty_factor, "HL", "HR"), pred.duty_hind),
        "distance": normalised_error(m.distance, pred.velocity * m.measured_seconds),
    }
    e_min = energy_constant * mass
    err["energy_ratio"] = m.energy_per_cycle / e_min
    limbs = ("FL", "FR", "HL", "HR")
    err["deviation_sum_deg"] = sum(m.deviation_deg.get(k, 0.0) for k in limbs)
    if m.hoof_flight:
        err["flight_fore"] = pair(m.hoof_flight, "FL", "FR")
        err["flight_hind"] = pair(m.hoof_flight, "HL", "HR")
    comps = {
        "stride": w.stride * component_score(err["stride_fore"], err["stride_hind"]),
        "duty": w.duty * component_score(err["duty_fore"], err["duty_hind"]),
        "energy": w.energy * err["energy_ratio"],
        "distance": w.distance * err["distance"] ** 2,
        "deviation": w.deviation * err["deviation_sum_deg"] / DEVIATION_REFERENCE_DEG,
        "band": w.band * sum(max(0.0, err[k] - NORMALISED_RANGE * w.band_width) ** 2
                             for k in BAND_MEASURES) if w.band else 0.0,
        "flight": w.flight * sum(
            max(0.0, NORMALISED_RANGE * (err[k] - lim) / lim) ** 2
            for k, lim in (("flight_fore", w.flight_fore), ("flight_hind", w.flight_hind))
            if k in err) if w.flight else 0.0,
    }
    checked = {"stride_fore": w.stride, "stride_hind": w.stride, "duty_fore": w.duty,
               "duty_hind": w.duty, "distance": w.distance}
    out = [k for k, weight in checked.items() if weight > 0 and
           not err[k] < NORMALISED_RANGE]
    total = sum(comps.values())
    if out or not math.isfinite(total):
        return Score(fitness=WORST_SCORE, valid=True, out_of_range=out or ["nonfinite"],
                     components=comps, errors=err)
    return Score(fitness=min(total, WORST_SCORE), valid=True, components=comps, errors=err)


@dataclass
class Evaluation:
    """A candidate gait, simulated and scored."""

    fitness: float
    valid: bool
    invalid_reason: str | None
    out_of_range: list[str]
    components: dict[str, float]
    errors: dict[str, float]
    measurements: Measurements

    def to_dict(self) -> dict:
        d = {k: v for k, v in asdict(self).items() if k != "measurements"}
        d["measurements"] = self.measurements.to_dict()
        return _finite(d)  # type: ignore[return-value]


class PhysicsFitness:
    """Evaluate batches of candidate gaits on the physics horse (one Simulator, reused).

    Deterministic: the same gaits give the same evaluations, whatever `config.threads`.
    `early_stop`: stop simulating a run once its (invalid) score is settled: the same scores,
    less time; the measurements of such a run end where it fell (verification turns it off).
    """

    def __init__(self, config: SimConfig | None = None, weights: FitnessWeights | None = None,
                 limits: ValidityLimits | None = None,
                 skeleton: Skeleton | str | Path | None = None, kd: object = None,
                 energy_constant: float = ENERGY_CONSTANT, early_stop: bool = True) -> None:
        self.config = config or SimConfig()
        self.early_stop = early_stop
        self.weights = weights or FitnessWeights()
        self.limits = limits or ValidityLimits()
        self.energy_constant = energy_constant
        self.simulator = Simulator(skeleton, kd, self.config)  # type: ignore[arg-type]
        sk = self.simulator.skeleton
        self.predictions = Predictions.for_gait(self.config.gait, self.config.froude,
                                                sk.hip_height, self.config.profile)

    def evaluate(self, gaits: Sequence[Gait], weights: FitnessWeights | None = None,
                 kd: Sequence[dict[str, tuple[float, float]]] | None = None,
                 early_stop: bool | None = None) -> list[Evaluation]:
        """`kd`: optional spring-damper coefficients per gait (see `Simulator.run`);
        `early_stop`: this call's choice (default: the instance's)."""
        stop = self.early_stop if early_stop is None else early_stop
        measured = self.simulator.run(gaits, kd, stop=self.limits if stop else None)
        return [self.rescore(m, weights) for m in measured]

    def rescore(self, m: Measurements, weights: FitnessWeights | None = None) -> Evaluation:
        """Score a measured run again (e.g. with the weights of a later generation, §8.3.1)."""
        s = score(m, self.predictions, self.simulator.skeleton.total_mass,
                  weights or self.weights, self.limits, self.energy_constant)
        return Evaluation(fitness=s.fitness, valid=s.valid, invalid_reason=s.invalid_reason,
                          out_of_range=s.out_of_range, components=s.components, errors=s.errors,
                          measurements=m)

    def close(self) -> None:
        self.simulator.close()

    def __enter__(self) -> PhysicsFitness:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
