"""Chapter 9's optimisations as stages on disk: the s-d scan, GE runs of the spring-damper,
motion and combined grammars, for one model (thesis §9.2.3, Fig. 9.5).

Every stage writes into its own directory and is skipped when its `summary.json` exists; a GE
stage checkpoints every generation (`muybridge.ge` checkpoints) and resumes exactly, so a killed
study continues where it stopped and ends where the uninterrupted one would.

    scan/            scan.json: the uniform scale scan (morph.sd.uniform_scan)
    sd/              the spring-damper GE (grammars/spring_damper.bnf, fixed motion)
    motion/          the motion GE with the optimised coefficients (numerical & concatenating
                     grammar seeded by the base-optimised gait): the sequential approach's
                     second half
    parallel/        the combined GE (spring_damper_motion.bnf + the motion grammar)

A GE stage's directory is a `ge.search` directory (grammar.bnf, run.json, checkpoint.json,
stats.json/.csv: per generation best, average, invalid count, best's details) plus
best.phenotype, best.kd and/or best.gait, summary.json.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .. import GRAMMAR_DIR
from ..errors import ConfigError
from ..fileio import write_json_atomic, write_text_atomic
from ..fitness.graded import worst_score
from ..fitness.physics import FitnessWeights
from ..ge import EngineConfig
from ..ge.search import SearchSpec, run_search
from ..ge.writer import SeedCurve, write_grammar
from ..model import ModelFile, build_skeleton, format_model_file, parse_model_file
from ..motion.fourier import fit_sinusoids
from ..motion.gaitfile import ExprCurve, format_gait, load_gait, read_gait_blocks
from ..motion.phenotype import parse_phenotype
from ..sim.kd import KdFile, load_kd
from ..sim.simulator import SimConfig
from .fitness import MorphFitness, MorphSpec, morph_fractions
from .kd import from_rules, kd_text, parse_kd_lines, scale_kd
from .sd import DEFAULT_SCALES, best_point, kd_grammar_values, scales_for, uniform_scan

MOTION_TEMPLATE = GRAMMAR_DIR / "numerical_concatenating.bnf"
SD_TEMPLATE = GRAMMAR_DIR / "spring_damper.bnf"
SD_MOTION_TEMPLATE = GRAMMAR_DIR / "spring_damper_motion.bnf"
CONTINUOUS_TEMPLATE = GRAMMAR_DIR / "retarget_continuous.bnf"


@dataclass(frozen=True)
class StudySettings:
    """What a chapter 9 optimisation runs with (the thesis's numbers where it gives them)."""

    gait: str = "trot"
    froude: float = 1.31
    population: int = 75  # Table 8.1
    sd_generations: int = 50  # §9.2.3: 50 (s-d) + 50 (motion) sequential, 50 parallel
    motion_generations: int = 50
    parallel_generations: int = 50
    cycles: int = 4
    warmup_cycles: int = 2
    invalid: str = "graded"
    scales: tuple[float, ...] = DEFAULT_SCALES
    seed: int = 1
    weights: dict[str, float] = field(default_factory=lambda: {
        "stride": 1.0, "duty": 1.0, "energy": 1.0, "distance": 0.0, "deviation": 1.0})
    vary_percent: float = 25.0  # the motion grammar's numerical range (§8.2.1)
    threads: int = 1

    def sim(self) -> SimConfig:
        return SimConfig(gait=self.gait, froude=self.froude, cycles=self.cycles,
                         warmup_cycles=self.warmup_cycles, threads=self.threads)

    def fitness_weights(self) -> FitnessWeights:
        return FitnessWeights(**self.weights)

    def engine(self, generations: int, seed: int) -> EngineConfig:
        elite = max(1, round(self.population * 7 / 75))  # Table 8.1's 7 of 75
        # an individual that maps to no phenotype scores what the fitness's worst is
        worst = worst_score(self.invalid)
        return EngineConfig(population_size=self.population, generations=generations,
                            elite_size=elite, seed=seed, worst_score=worst)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["scales"] = list(self.scales)
        return d


# ---- grammars ----------------------------------------------------------------------------


def seed_curves(path: str | Path) -> list[SeedCurve]:
    """A gait file's curves as the Grammar Writer takes them: sums of sinusoids as terms, so
    that the numerical grammar can vary each one. An optimised curve with appended functions
    (`+ 0.4 * cos( 3 * 2 * PI * t )`) is rewritten as the sum of sinusoids it equals (the
    simplifier's canonical form, `SumOfSinusoids.from_expr`), which is how one model's best
    motion seeds the next model's grammar in the retargeting sequence (§9.1.1). A curve that
    is no sum of sinusoids at all (a stance-warped one, `t` replaced by a function of `t`) is
    sampled and Fourier-fitted (`FIT_SAMPLES` samples, harmonics `FIT_HARMONICS`, terms of at
    least `FIT_THRESHOLD` degrees; thesis §6.2.1), `fit_error` says how closely."""
    blocks = read_gait_blocks(path) if Path(path).suffix != ".json" else [load_gait(path)]
    out: list[SeedCurve] = []
    for curve in blocks[0].curves.values():
        if not isinstance(curve, ExprCurve):
            raise ConfigError("seed curves must be SIN expressions", file=path)
        s = curve.sinusoids if curve.sinusoids is not None else fit_sinusoids(
            curve, samples=FIT_SAMPLES, harmonics=FIT_HARMONICS, threshold=FIT_THRESHOLD)
        out.append((s.offset, [(t.harmonic, t.amplitude, t.phase) for t in s.terms]))
    return out


FIT_SAMPLES = 256
FIT_HARMONICS = (1, 12)
FIT_THRESHOLD = 0.25  # degrees, the project's seed setting (data/seed/trot.toml)


def fit_error(curve: ExprCurve) -> float:
    """Largest |curve - its seed_curves fit| over a cycle (degrees)."""
    t = np.linspace(0, 1, 1001)
    fit = fit_sinusoids(curve, samples=FIT_SAMPLES, harmonics=FIT_HARMONICS,
                        threshold=FIT_THRESHOLD)
    return float(np.max(np.abs(curve.evaluate(t) - fit.evaluate(t))))


def _template(*paths: Path) -> tuple[str, str]:
    text = "\n".join(p.read_text(encoding="utf-8") for p in paths)
    return text, " + ".join(p.name for p in paths)


def sd_grammar(kd: KdFile) -> str:
    text, source = _template(SD_TEMPLATE)
    return write_grammar(text, source=source, values=kd_grammar_values(kd))


def motion_grammar(seed_gait: str | Path, vary_percent: float = 25.0) -> str:
    text, source = _template(MOTION_TEMPLATE)
    return write_grammar(text, source=source, curves=seed_curves(seed_gait),
                         values={"vary_percent": vary_percent})


def parallel_grammar(kd: KdFile, seed_gait: str | Path, vary_percent: float = 25.0) -> str:
    text, source = _template(SD_MOTION_TEMPLATE, MOTION_TEMPLATE)
    return write_grammar(text, source=source, curves=seed_curves(seed_gait),
                         values={**kd_grammar_values(kd), "vary_percent": vary_percent})


def continuous_grammar(kd: KdFile, seed_gait: str | Path, vary_percent: float = 25.0,
                       morph_step: float = 0.05) -> str:
    text, source = _template(CONTINUOUS_TEMPLATE, SD_MOTION_TEMPLATE, MOTION_TEMPLATE)
    return write_grammar(text, source=source, curves=seed_curves(seed_gait),
                         values={**kd_grammar_values(kd), "vary_percent": vary_percent,
                                 "morph_step": morph_step})


# ---- one GE stage --------------------------------------------------------------------------


#: details of each generation's best kept in its stats (best_<name>; `ge.search`)
BEST_COLUMNS = ("thesis_score", "valid", "in_range", "duty_fore", "duty_hind", "stride_fore",
                "stride_hind", "deviation_deg", "morph_distance", "velocity")


def ge_stage(out: Path, name: str, grammar_text: str, spec: MorphSpec, config: EngineConfig,
             *, progress: bool = True) -> dict[str, Any]:
    """Run (or resume, or skip when finished) one GE optimisation; returns its summary."""
    summary_path = out / "summary.json"
    if summary_path.is_file():
        return json.loads(summary_path.read_text(encoding="utf-8"))
    search = SearchSpec(label=name, grammar=grammar_text, engine=config,
                        config={"stage": name, "fitness": {**asdict(spec), "sim": {
                            **asdict(spec.sim), "threads": None}}},
                        best_columns=BEST_COLUMNS, mean_columns=("valid",))
    with MorphFitness(spec) as fitness:
        found = run_search(out, search, fitness, progress=progress)
    best = found.run.best
    write_text_atomic(out / "best.phenotype", (best.phenotype or "") + "\n")
    files: dict[str, str] = {}
    if best.phenotype:
        parsed = parse_phenotype(best.phenotype)
        if parsed.kd_lines:
            write_text_atomic(out / "best.kd", kd_text(parse_kd_lines(list(parsed.kd_lines)),
                                                       f"best of {name} (score {best.score:.6g})"))
            files["kd"] = str(out / "best.kd")
        if parsed.has_motion:
            write_text_atomic(out / "best.gait", format_gait(
                parsed.motion(spec.symmetry), comments=[f"best of {name}, score "
                                                        f"{best.score:.6g}"]))
            files["gait"] = str(out / "best.gait")
        fractions = morph_fractions(parsed)
        if fractions is not None:
            files["fractions"] = json.dumps(fractions)
    history = found.stats
    summary = {"name": name, "seed": config.seed, "population": config.population_size,
               "generations": config.generations, "best_score": best.score,
               "best_details": best.details, "best_phenotype": best.phenotype,
               "history": history, "files": files,
               "evaluations": sum(s.evaluated for s in found.run.history),
               "wall_seconds": sum(s.seconds for s in found.run.history)}
    write_json_atomic(summary_path, summary)
    return summary


# ---- the model's pipeline ----------------------------------------------------------------


def write_model(out: Path, model: ModelFile, name: str) -> Path:
    path = out / f"{name}.horse"
    write_text_atomic(path, format_model_file(replace(model, kd_file=None)))
    return path


def scan_stage(out: Path, model_path: Path, base_kd: KdFile, gait_path: str | Path,
               settings: StudySettings) -> dict[str, Any]:
    """The uniform s-d scan (step 1 of §9.2.3) into out/scan.json and out/scan.kd."""
    path = out / "scan.json"
    if path.is_file():
        return json.loads(path.read_text(encoding="utf-8"))
    out.mkdir(parents=True, exist_ok=True)
    sk = build_skeleton(parse_model_file(model_path))
    scales = scales_for(sk, settings.scales)
    points = uniform_scan(sk, base_kd, load_gait(gait_path), settings.sim(), scales)
    best = best_point(points)
    kd = scale_kd(base_kd, best.scale)
    write_text_atomic(out / "scan.kd", kd_text(kd, f"base coefficients x {best.scale:g} (the "
                                                   "best uniform scale of the s-d scan)"))
    record = {"best_scale": best.scale, "best": best.to_dict(),
              "points": [p.to_dict() for p in points], "kd": str(out / "scan.kd")}
    write_json_atomic(path, record)
    return record


def spec_for(settings: StudySettings, model_path: Path, kd_path: str | Path | None,
             motion: str | Path | None, **kw: Any) -> MorphSpec:
    return MorphSpec(sim=settings.sim(), weights=settings.fitness_weights(),
                     model=str(model_path), kd=None if kd_path is None else str(kd_path),
                     motion=None if motion is None else str(motion), invalid=settings.invalid,
                     **kw)


def sequential(out: Path, model_path: Path, scan: dict[str, Any], base_gait: str | Path,
               settings: StudySettings, run: int = 0, *, progress: bool = True
               ) -> dict[str, Any]:
    """Fig. 9.5's upper path after the scan: the s-d GE with the base-optimised motion, then
    the motion GE with the optimised coefficients. Returns {sd, motion, kd, gait}."""

    scanned = load_kd(scan["kd"])
    seed = settings.seed + 1000 * run
    sd = ge_stage(out / "sd", f"s-d {out.parent.name}/{out.name}", sd_grammar(scanned),
                  spec_for(settings, model_path, scan["kd"], base_gait),
                  settings.engine(settings.sd_generations, seed), progress=progress)
    kd_path = sd["files"].get("kd", scan["kd"])
    motion = ge_stage(out / "motion", f"motion {out.parent.name}/{out.name}",
                      motion_grammar(base_gait, settings.vary_percent),
                      spec_for(settings, model_path, kd_path, None),
                      settings.engine(settings.motion_generations, seed + 1), progress=progress)
    # the motion GE's population holds variations of the seed, not the seed itself: keep the
    # base motion when no variation beat it (both stages score with the same fitness)
    improved = "gait" in motion["files"] and motion["best_score"] <= sd["best_score"]
    return {"sd": sd, "motion": motion, "kd": kd_path,
            "gait": motion["files"]["gait"] if improved else str(base_gait),
            "best_score": min(motion["best_score"], sd["best_score"]),
            "motion_improved": improved}


def parallel(out: Path, model_path: Path, scan: dict[str, Any], base_gait: str | Path,
             settings: StudySettings, run: int = 0, *, progress: bool = True) -> dict[str, Any]:
    """Fig. 9.5's lower path after the scan: one GE of coefficients and motion together."""

    scanned = load_kd(scan["kd"])
    seed = settings.seed + 1000 * run + 500
    par = ge_stage(out / "parallel", f"parallel {out.parent.name}/{out.name}",
                   parallel_grammar(scanned, base_gait, settings.vary_percent),
                   spec_for(settings, model_path, scan["kd"], None),
                   settings.engine(settings.parallel_generations, seed), progress=progress)
    return {"parallel": par, "kd": par["files"].get("kd", scan["kd"]),
            "gait": par["files"].get("gait", str(base_gait))}


def mean_kd(paths: Sequence[str | Path]) -> KdFile:
    """Rule-by-rule mean of several KD files with the same selectors (§9.2.3's averaged
    coefficients)."""

    files = [load_kd(p) for p in paths]
    selectors = [r.selector for r in files[0].rules]
    for f in files[1:]:
        if [r.selector for r in f.rules] != selectors:
            raise ConfigError("averaged KD files must have the same rules", file=f.path)
    rules = {}
    for i, s in enumerate(selectors):
        rules[s] = (float(sum(f.rules[i].k for f in files) / len(files)),
                    float(sum(f.rules[i].b for f in files) / len(files)))
    return from_rules(rules)


def finite(x: Any) -> float | None:
    return float(x) if isinstance(x, int | float) and math.isfinite(x) else None
