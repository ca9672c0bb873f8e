"""One GE optimisation of a motion grammar on the physics horse (`muybridge optimise`).

`optimise(config, out)` writes, in `out/`:

    config.json        the config's table form (what --resume reads back)
    grammar.bnf        the grammar the run searched (Grammar Writer output)
    run.json           config, seed, git commit, package versions
    checkpoint.json    every generation (muybridge.ge.checkpoint); resume is exact
    stats.csv/.json    per generation: best, average, invalid, valid motion, best's measures
    fitness.png        best and average fitness per generation (Fig. 8.3 style)
    best.phenotype     the best phenotype as the grammar wrote it
    best.gait          the best motion as a gait file (App. C.1.1; warps written out)
    verify.json        the best and the unoptimised seed re-simulated for `verify.cycles`
                       cycles: validity, duty factors and strides against the predictions
    plots/             footfall, joint curves and trunk of the best's verification run
    summary.json       the run in one object (what the experiment suite collects)

Scores are deterministic for a seed whatever the executor (`executors`), so a killed run
resumed with `--resume` ends exactly where the uninterrupted one would.
"""

from __future__ import annotations

import csv
import io
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..fileio import write_json_atomic, write_text_atomic
from ..fitness.physics import FitnessWeights, Predictions
from ..ge import Engine, EngineConfig, Epoch, FitnessResult, Schedule, load_checkpoint
from ..ge.engine import GenerationStats
from ..progress import ProgressBar
from ..runinfo import write_run_json
from ..sim.mjcf import PhysicsSettings
from ..sim.simulator import SimConfig
from .config import OptimiseConfig, parse_config
from .executors import Executor, make_executor
from .fitness import FitnessSpec, MotionFitness, graded_score, survival_fraction
from .grammars import build_grammar, grammar_text
from .phenotype import phenotype_gait_text, phenotype_motion

STATS_COLUMNS = ("generation", "epoch", "best", "average", "average_valid", "invalid",
                 "valid_motion", "evaluated", "cache_hits", "seconds", "fitness_seconds")
BEST_COLUMNS = ("thesis_score", "duty_fore", "duty_hind", "stride_fore", "stride_hind",
                "velocity", "min_height", "max_pitch_deg")


# ---- building a run from a config --------------------------------------------------------

def sim_config(config: OptimiseConfig, *, cycles: int | None = None,
               warmup: int | None = None) -> SimConfig:
    s = dict(config.sim)
    timestep = float(s.pop("timestep", 0.002))
    if cycles is not None:
        s["cycles"] = cycles
    if warmup is not None:
        s["warmup_cycles"] = warmup
    try:
        return SimConfig(gait=config.gait, froude=config.froude,
                         physics=PhysicsSettings(timestep=timestep), **s)
    except TypeError as exc:
        raise ConfigError(f"[sim]: {exc}", file=config.source) from None


def fitness_spec(config: OptimiseConfig, *, cycles: int | None = None,
                 warmup: int | None = None) -> FitnessSpec:
    return FitnessSpec(sim=sim_config(config, cycles=cycles, warmup=warmup),
                       weights=FitnessWeights(**config.weights), invalid=config.invalid,
                       symmetry=config.symmetry)


def engine_config(config: OptimiseConfig, seed: int | None = None) -> EngineConfig:
    data = config.ge.to_dict()
    if seed is not None:
        data["seed"] = int(seed)
    data["worst_score"] = fitness_spec(config).worst
    return EngineConfig.from_dict(data)


def build_schedule(config: OptimiseConfig) -> Schedule | None:
    """Tables 8.3 / 8.4 as GE epochs (the last one open-ended)."""
    if not config.schedule:
        return None
    epochs = []
    for k, e in enumerate(config.schedule):
        last = None if k == len(config.schedule) - 1 else e.last
        grammar = build_grammar(config, e.free) if e.free is not None else None
        epochs.append(Epoch(e.first, last, dict(e.weights), grammar))
    try:
        return Schedule(epochs)
    except ConfigError as exc:
        raise ConfigError(f"[[schedule]]: {exc.message}", file=config.source,
                          hint=exc.hint) from None


class BatchFitness:
    """The engine's batch fitness: phenotypes -> the executor -> FitnessResults."""

    def __init__(self, executor: Executor) -> None:
        self.executor = executor

    def __call__(self, phenotypes: list[str], context: Any) -> list[FitnessResult]:
        weights = dict(context.weights) if context.weights else None
        return [FitnessResult(s, d) for s, d in self.executor.evaluate(phenotypes, weights)]


# ---- statistics files -------------------------------------------------------------------

def stats_rows(history: list[GenerationStats]) -> list[dict[str, Any]]:
    rows = []
    for s in history:
        row: dict[str, Any] = {
            "generation": s.generation, "epoch": s.epoch, "best": s.best,
            "average": s.average, "average_valid": s.average_valid, "invalid": s.invalid,
            "valid_motion": s.details_valid.get("valid"), "evaluated": s.evaluated,
            "cache_hits": s.cache_hits, "seconds": s.seconds,
            "fitness_seconds": s.fitness_seconds,
        }
        for k in BEST_COLUMNS:
            row[f"best_{k}"] = s.best_details.get(k)
        rows.append(row)
    return rows


def write_stats(out: Path, history: list[GenerationStats]) -> None:
    rows = stats_rows(history)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]) if rows else list(STATS_COLUMNS),
                       lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    write_text_atomic(out / "stats.csv", buf.getvalue())
    write_json_atomic(out / "stats.json", {"generations": rows})


# ---- verification -----------------------------------------------------------------------

@dataclass
class Check:
    """A gait re-simulated for `cycles` measured cycles, against the predictions."""

    name: str
    cycles: int
    valid: bool
    invalid_reason: str | None
    out_of_range: list[str]
    thesis_score: float
    graded_score: float
    survival: float
    duty_fore: float
    duty_hind: float
    stride_fore: float
    stride_hind: float
    velocity: float
    distance: float
    min_height: float
    max_pitch_deg: float
    balance_share: float
    errors: dict[str, float]  # relative, (measured - predicted) / predicted
    within: dict[str, bool]
    passes: bool  # valid, and all four measures within the tolerance

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        return json.loads(json.dumps(d, default=str).replace("NaN", "null"))


def check_evaluation(name: str, ev: Any, pred: Predictions, cycles: int,
                     tolerance: float) -> Check:
    m = ev.measurements
    fore_d = (m.duty_factor["FL"] + m.duty_factor["FR"]) / 2
    hind_d = (m.duty_factor["HL"] + m.duty_factor["HR"]) / 2
    fore_s = (m.stride_length["FL"] + m.stride_length["FR"]) / 2
    hind_s = (m.stride_length["HL"] + m.stride_length["HR"]) / 2
    errors = {"duty_fore": fore_d / pred.duty_fore - 1, "duty_hind": hind_d / pred.duty_hind - 1,
              "stride_fore": fore_s / pred.stride_length - 1,
              "stride_hind": hind_s / pred.stride_length - 1}
    within = {k: bool(math.isfinite(v) and abs(v) <= tolerance) for k, v in errors.items()}
    return Check(
        name=name, cycles=cycles, valid=bool(ev.valid), invalid_reason=ev.invalid_reason,
        out_of_range=list(ev.out_of_range), thesis_score=float(ev.fitness),
        graded_score=float(graded_score(ev)), survival=survival_fraction(ev),
        duty_fore=fore_d, duty_hind=hind_d, stride_fore=fore_s, stride_hind=hind_s,
        velocity=m.velocity, distance=m.distance, min_height=m.min_height,
        max_pitch_deg=m.max_pitch_deg, balance_share=m.balance_torque_share, errors=errors,
        within=within, passes=bool(ev.valid and not ev.out_of_range and all(within.values())))


def verify(config: OptimiseConfig, gaits: dict[str, object], *, plots: Path | None = None,
           cycles: int | None = None) -> tuple[dict[str, Check], dict[str, Any]]:
    """Re-simulate gaits for the verification length; plots of the first one if asked."""
    n = cycles or config.verify_cycles
    spec = fitness_spec(config, cycles=n, warmup=config.verify_warmup)
    out: dict[str, Check] = {}
    extra: dict[str, Any] = {}
    with MotionFitness(spec) as fit:
        pred = fit.predictions
        extra["predicted"] = asdict(pred)
        names = list(gaits)
        evs = fit.evaluate_gaits([gaits[k] for k in names])
        for k, ev in zip(names, evs, strict=True):
            out[k] = check_evaluation(k, ev, pred, n, config.tolerance)
        if plots is not None and names:
            extra["plots"] = [str(p) for p in run_plots(fit, gaits[names[0]], plots,
                                                         f"{config.name}: {names[0]}")]
    return out, extra


def run_plots(fit: MotionFitness, gait: object, directory: Path, title: str) -> list[Path]:
    from ..plots.simulation import footfall_png, joint_curves_png, trunk_png

    sim = fit.physics.simulator
    _, trace = sim.run_traced(gait)
    directory.mkdir(parents=True, exist_ok=True)
    return [
        footfall_png(directory / "footfall.png", trace, sim.plan, f"{title}: hoof contact"),
        joint_curves_png(directory / "joint_curves_fore.png", trace, sim.plan, sim.skeleton,
                         limbs=("FL", "FR"), title=f"{title}: fore limbs"),
        joint_curves_png(directory / "joint_curves_hind.png", trace, sim.plan, sim.skeleton,
                         limbs=("HL", "HR", "neck"), title=f"{title}: hind limbs and neck"),
        trunk_png(directory / "trunk.png", trace, sim.plan,
                  sim.skeleton.rest_root_position[2], f"{title}: trunk"),
    ]


def seed_gait(config: OptimiseConfig) -> object | None:
    """The unoptimised seed motion (None for grammars without seed data)."""
    from ..motion.gaitfile import read_gait_blocks

    path = config.seed_path()
    if path is None:
        return None
    blocks = read_gait_blocks(path)
    return blocks[0] if len(blocks) == 1 else blocks


# ---- the run ------------------------------------------------------------------------------

def load_run_config(out: Path) -> OptimiseConfig:
    path = out / "config.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError:
        raise ConfigError("no config.json: not a run directory", file=path,
                          hint="resume the directory an optimise run wrote") from None
    return parse_config(data["config"], source=data.get("source"))


def optimise(config: OptimiseConfig | None, out: str | Path, *, seed: int | None = None,
             resume: bool = False, workers: int = 1, ray: str | None = None,
             progress: bool = True, verify_best: bool = True,
             stop_after: int | None = None) -> dict[str, Any]:
    """Run (or resume) one optimisation; returns the summary (also in out/summary.json)."""
    out = Path(out)
    checkpoint = out / "checkpoint.json"
    if resume:
        config = load_run_config(out)
        if not checkpoint.is_file():
            raise ConfigError("nothing to resume: no checkpoint.json", file=out)
        seed = int(load_checkpoint(checkpoint)["config"]["seed"])
    elif config is None:
        raise ConfigError("optimise needs a config")
    assert config is not None
    ge_config = engine_config(config, seed)
    grammar = build_grammar(config)
    schedule = build_schedule(config)
    spec = fitness_spec(config)
    if not resume:
        out.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / "config.json", {"config": config.to_dict(),
                                                "source": config.source})
        write_text_atomic(out / "grammar.bnf", grammar_text(config))
        write_run_json(out, config.to_dict(), ge_config.seed, source=config.source,
                       engine=ge_config.to_dict(), workers=workers, ray=ray)
    bar = ProgressBar(ge_config.generations + 1, config.name, enabled=progress)

    def on_generation(stats: GenerationStats, engine: Engine) -> None:
        write_stats(out, engine.history)
        valid = stats.details_valid.get("valid")
        pct = 100.0 * (1 - (valid or 0.0) * (1 - stats.invalid / ge_config.population_size))
        bar.update(stats.generation + 1, f"gen {stats.generation} best {stats.best:.1f} "
                   f"avg {stats.average:.0f} invalid {pct:.0f}%")

    executor = make_executor(spec, workers, ray)
    t0 = time.perf_counter()
    try:
        fitness = BatchFitness(executor)
        if resume:
            engine = Engine.resume(checkpoint, grammar, fitness, schedule=schedule,
                                   on_generation=on_generation)
        else:
            engine = Engine(grammar, fitness, ge_config, schedule=schedule,
                            checkpoint=checkpoint, on_generation=on_generation)
        result = engine.run(stop_after=stop_after)
    finally:
        executor.close()
    wall_this = time.perf_counter() - t0
    history = result.history
    write_stats(out, history)
    best = result.best
    write_text_atomic(out / "best.phenotype", (best.phenotype or "") + "\n")
    comments = [f"best of optimisation {config.name!r}, seed {ge_config.seed}, generation "
                f"{result.generation}: score {best.score:.6g} ({config.gait} at Fr "
                f"{config.froude:g}, grammar {config.grammar}"
                + (f" + {', '.join(config.extensions)}" if config.extensions else "") + ")"]
    if best.phenotype:
        write_text_atomic(out / "best.gait", phenotype_gait_text(best.phenotype,
                                                                 config.symmetry, comments))
    from .plots import fitness_png

    fitness_png(out / "fitness.png", [(config.name, history)],
                title=f"{config.name} (seed {ge_config.seed})")
    summary: dict[str, Any] = {
        "name": config.name, "seed": ge_config.seed, "generation": result.generation,
        "finished": result.generation >= ge_config.generations,
        "population_size": ge_config.population_size,
        "generations": ge_config.generations,
        "best": {"score": best.score, "phenotype": best.phenotype, "details": best.details,
                 "depth": best.depth, "genome_length": len(best.genome)},
        "final_average": history[-1].average, "evaluations": sum(s.evaluated for s in history),
        "wall_seconds": sum(s.seconds for s in history), "wall_seconds_this_call": wall_this,
        "workers": workers, "ray": ray, "out": str(out),
        "files": {k: str(out / v) for k, v in (
            ("best_gait", "best.gait"), ("best_phenotype", "best.phenotype"),
            ("stats", "stats.csv"), ("fitness_plot", "fitness.png"),
            ("checkpoint", "checkpoint.json"), ("run", "run.json"))},
    }
    if verify_best and best.phenotype and summary["finished"]:
        blocks = phenotype_motion(best.phenotype, config.symmetry)
        gaits: dict[str, object] = {"best": blocks[0] if len(blocks) == 1 else blocks}
        seed_motion = seed_gait(config)
        if seed_motion is not None:
            gaits["seed"] = seed_motion
        checks, extra = verify(config, gaits, plots=out / "plots")
        # the seed scored as the evolution scored (same cycles and weights)
        if seed_motion is not None:
            with MotionFitness(spec) as fit:
                ev = fit.evaluate_gaits([seed_motion])[0]
            extra["seed_score"] = {"score": fit.score(ev), "thesis_score": ev.fitness,
                                   "valid": ev.valid, "invalid_reason": ev.invalid_reason}
        record = {"cycles": config.verify_cycles, "tolerance": config.tolerance,
                  "checks": {k: c.to_dict() for k, c in checks.items()}, **extra}
        write_json_atomic(out / "verify.json", record)
        summary["verify"] = record
        summary["files"]["verify"] = str(out / "verify.json")
        summary["files"]["plots"] = str(out / "plots")
    write_json_atomic(out / "summary.json", summary)
    return summary
