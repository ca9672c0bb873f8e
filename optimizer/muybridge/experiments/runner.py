"""One GE optimisation of a motion grammar on the physics horse (`muybridge optimise`).

`optimise(config, out)` writes, in `out/`:

    config.json        the config's table form (what --resume reads back)
    grammar.bnf        the grammar the run searched (Grammar Writer output)
    run.json           config, seed, git commit, package versions
    checkpoint.json    every generation (muybridge.ge.checkpoint); resume is exact
    stats.csv/.json    per generation: best, average, invalid, valid motion, best's measures
    fitness.png        best and average fitness per generation (Fig. 8.3 style)
    best.phenotype     the run's best phenotype as the grammar wrote it
    best.gait          the run's best motion as a gait file (App. C.1.1; warps written out)
    verify.json        the best and the unoptimised seed re-simulated for `verify.cycles`
                       cycles: validity, duty factors and strides against the predictions
                       (and every candidate of the selection, below)
    plots/             footfall, joint curves and trunk of the best's verification run
    summary.json       the run in one object (what the experiment suite collects)

The run's best is the evolution's best unless `[verify] candidates = K` (K > 1): then the K
best distinct phenotypes of the final population are re-simulated for the verification length
and the run keeps the best-scoring one of those that pass the verification bar (valid, duty
factors and strides within `tolerance`), or the best-scoring one if none passes
(`summary.json` keeps both). Why: evolution scores a few cycles per evaluation to stay
affordable, and its fitness trades accuracy against energy, so its best may gain by a
transient (a stride that shortens as the horse slows) or by saving energy just past the bar,
where a near neighbour holds its gait inside it. Scoring the candidates is deterministic, so
a resumed run selects the same one.

Scores are deterministic for a seed whatever the executor (`executors`), so a killed run
resumed with `--resume` ends exactly where the uninterrupted one would.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..fileio import write_json_atomic, write_text_atomic
from ..fitness.graded import graded_score
from ..fitness.physics import Predictions
from ..ge import Epoch, FitnessResult, Grammar, Schedule
from ..ge.derive import derive_genome
from ..ge.engine import Engine, GenerationStats, Individual
from ..ge.search import SearchSpec, checkpoint_seed, has_checkpoint, run_search
from ..motion.gaitfile import read_gait_blocks
from ..motion.phenotype import phenotype_gait_text, phenotype_motion
from ..plots.simulation import footfall_png, joint_curves_png, trunk_png
from .config import OptimiseConfig, parse_config
from .executors import Executor, make_executor
from .fitness import MotionFitness
from .grammars import build_grammar, grammar_text, seed_phenotype
from .plots import fitness_png

#: details of each generation's best kept in stats.csv/json (best_<name>), and details
#: averaged over the generation (mean_<name>; "valid": the share of valid motion)
BEST_COLUMNS = ("thesis_score", "duty_fore", "duty_hind", "stride_fore", "stride_hind",
                "velocity", "min_height", "max_pitch_deg")
MEAN_COLUMNS = ("valid",)


# ---- building a run from a config --------------------------------------------------------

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
        graded_score=float(graded_score(ev)), survival=ev.measurements.survival,
        duty_fore=fore_d, duty_hind=hind_d, stride_fore=fore_s, stride_hind=hind_s,
        velocity=m.velocity, distance=m.distance, min_height=m.min_height,
        max_pitch_deg=m.max_pitch_deg, balance_share=m.balance_torque_share, errors=errors,
        within=within, passes=bool(ev.valid and not ev.out_of_range and all(within.values())))


def verify(config: OptimiseConfig, gaits: dict[str, object], *,
           cycles: int | None = None) -> tuple[dict[str, Check], dict[str, Any]]:
    """Re-simulate gaits (one batch) for the verification length."""
    n = cycles or config.verify.cycles
    spec = config.fitness_spec(cycles=n, warmup=config.verify.warmup_cycles)
    out: dict[str, Check] = {}
    extra: dict[str, Any] = {}
    with MotionFitness(spec) as fit:
        pred = fit.predictions
        extra["predicted"] = asdict(pred)
        names = list(gaits)
        evs = fit.evaluate_gaits([gaits[k] for k in names], early_stop=False)
        for k, ev in zip(names, evs, strict=True):
            out[k] = check_evaluation(k, ev, pred, n, config.verify.tolerance)
    return out, extra


def verification_plots(config: OptimiseConfig, gait: object, directory: Path,
                       title: str) -> list[Path]:
    with MotionFitness(config.verify_spec()) as fit:
        return run_plots(fit, gait, directory, title)


def selection_candidates(best: Individual, population: list[Individual],
                         k: int) -> list[Individual]:
    """The evolution's best, then the next best distinct phenotypes of the population (ties
    in population order), k in all or fewer."""
    order = sorted(range(len(population)), key=lambda i: (population[i].score, i))
    seen: set[str] = {best.phenotype} if best.phenotype else set()
    out: list[Individual] = [best]
    for i in order:
        if len(out) >= k:
            break
        ind = population[i]
        if ind.valid and ind.phenotype and ind.phenotype not in seen:
            seen.add(ind.phenotype)
            out.append(ind)
    return out


def seed_genomes(config: OptimiseConfig, grammar: Grammar) -> list[list[int]]:
    """Generation 0's known solutions: the unmodified seed, with `seed_in_population`
    (`grammar`: the one generation 0 is mapped with)."""
    if not config.seed_in_population:
        return []
    genome = derive_genome(grammar, seed_phenotype(config) or "")
    if genome is None:
        raise ConfigError(f"grammar {config.grammar!r} cannot write the unmodified seed motion",
                          file=config.source, hint="seed_in_population works with grammars "
                          "that hold the seed curves (numerical, concatenating, hybrid)")
    return [genome]


def motion_of(phenotype: str, config: OptimiseConfig) -> object:
    blocks = phenotype_motion(phenotype, config.symmetry)
    return blocks[0] if len(blocks) == 1 else blocks


def run_plots(fit: MotionFitness, gait: object, directory: Path, title: str) -> list[Path]:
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
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        raise ConfigError("config.json is not a run's config (not JSON)", file=path) from None
    if not isinstance(data, dict) or not isinstance(data.get("config"), dict):
        raise ConfigError("config.json is not a run's config", file=path)
    return parse_config(data["config"], source=data.get("source"))


def search_spec(config: OptimiseConfig, grammar: Grammar | None = None) -> SearchSpec:
    """The GE search of an optimisation (`ge.search`)."""
    grammar = grammar or build_grammar(config)
    schedule = build_schedule(config)
    first = (schedule.epochs[0].grammar if schedule else None) or grammar

    def describe(stats: GenerationStats) -> str:
        valid = stats.details_valid.get("valid")
        pct = 100.0 * (1 - (valid or 0.0) * (1 - stats.invalid / config.ge.population_size))
        return (f"gen {stats.generation} best {stats.best:.1f} avg {stats.average:.0f} "
                f"invalid {pct:.0f}%")

    return SearchSpec(label=config.name, grammar=grammar_text(config), engine=config.ge,
                      config=config.identity(), schedule=schedule,
                      initial_genomes=seed_genomes(config, first), best_columns=BEST_COLUMNS,
                      mean_columns=MEAN_COLUMNS, describe=describe,
                      run_info={"source": config.source})


def optimise(config: OptimiseConfig | None, out: str | Path, *, seed: int | None = None,
             resume: bool = False, workers: int | None = None, ray: str | None = None,
             progress: bool = True, verify_best: bool = True,
             stop_after: int | None = None,
             on_generation: Callable[[GenerationStats, Engine], None] | None = None
             ) -> dict[str, Any]:
    """Run (or resume) one optimisation; returns the summary (also in out/summary.json).
    `workers`/`ray` override the config's [executor]; `on_generation` is called after every
    generation (the Motion Lab streams them)."""
    out = Path(out)
    if resume:
        config = load_run_config(out)
        # killed before its first checkpoint: config.json (seed included) is all there is,
        # and the run starts again from generation 0, as it would have run
        if has_checkpoint(out):
            config = config.with_ge(seed=checkpoint_seed(out))
    elif config is None:
        raise ConfigError("optimise needs a config")
    else:
        if seed is not None:
            config = config.with_ge(seed=int(seed))
        if has_checkpoint(out):  # the same run continues; another one must not clobber it
            there = load_run_config(out).with_ge(seed=checkpoint_seed(out))
            if there.key() != config.key() or there.ge.seed != config.ge.seed:
                raise ConfigError("the directory holds another run", file=out,
                                  hint="choose another --out, or --resume it")
        out.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / "config.json", {"config": config.to_dict(),
                                                "source": config.source})
    assert config is not None
    workers = workers or config.executor.workers
    ray = ray or config.executor.ray
    spec = search_spec(config)
    executor = make_executor(config.fitness_spec(), workers, ray)
    t0 = time.perf_counter()
    try:
        search = run_search(out, spec, BatchFitness(executor), progress=progress,
                            stop_after=stop_after, on_generation=on_generation)
    finally:
        executor.close()
    wall_this = time.perf_counter() - t0
    result = search.run
    ge_config = config.ge
    history = result.history
    best = result.best
    finished = search.finished
    candidates = selection_candidates(best, result.population, config.verify.candidates) \
        if verify_best and finished else [best]
    checks: dict[str, Check] = {}
    extra: dict[str, Any] = {}
    chosen, pick = best, 0
    seed_motion = seed_gait(config)
    if verify_best and finished and best.phenotype:
        gaits = {f"candidate{k}": motion_of(c.phenotype, config)
                 for k, c in enumerate(candidates)}
        if seed_motion is not None:
            gaits["seed"] = seed_motion
        checks, extra = verify(config, gaits)
        ranked = [checks[f"candidate{k}"] for k in range(len(candidates))]
        pick = min(range(len(ranked)),
                   key=lambda k: (not ranked[k].passes, ranked[k].graded_score, k))
        chosen = candidates[pick]
        extra["selection"] = [{"rank": k, "evolution_score": c.score,
                               "selected": k == pick, "check": ranked[k].to_dict()}
                              for k, c in enumerate(candidates)]
        checks = {"best": ranked[pick], **({"seed": checks["seed"]} if "seed" in checks
                                            else {})}
        checks["best"].name = "best"
    write_text_atomic(out / "best.phenotype", (chosen.phenotype or "") + "\n")
    how = "" if chosen is best else (
        f", chosen among {len(candidates)} candidates by a {config.verify.cycles}-cycle "
        f"verification (the evolution's best scored {best.score:.6g})")
    comments = [f"best of optimisation {config.name!r}, seed {ge_config.seed}, generation "
                f"{result.generation}: score {chosen.score:.6g}{how} ({config.gait} at Fr "
                f"{config.froude:g}, grammar {config.grammar}"
                + (f" + {', '.join(config.extensions)}" if config.extensions else "") + ")"]
    if chosen.phenotype:
        write_text_atomic(out / "best.gait", phenotype_gait_text(chosen.phenotype,
                                                                 config.symmetry, comments))
    fitness_png(out / "fitness.png", [(config.name, history)],
                title=f"{config.name} (seed {ge_config.seed})")
    summary: dict[str, Any] = {
        "name": config.name, "seed": ge_config.seed, "generation": result.generation,
        "finished": finished,
        "population_size": ge_config.population_size,
        "generations": ge_config.generations,
        "best": {"score": best.score, "phenotype": best.phenotype, "details": best.details,
                 "depth": best.depth, "genome_length": len(best.genome)},
        "selected": {"score": chosen.score, "phenotype": chosen.phenotype,
                     "details": chosen.details, "candidates": len(candidates),
                     "rank": pick},
        "final_average": history[-1].average, "evaluations": sum(s.evaluated for s in history),
        "wall_seconds": sum(s.seconds for s in history), "wall_seconds_this_call": wall_this,
        "workers": workers, "ray": ray, "out": str(out),
        "files": {k: str(out / v) for k, v in (
            ("best_gait", "best.gait"), ("best_phenotype", "best.phenotype"),
            ("stats", "stats.csv"), ("fitness_plot", "fitness.png"),
            ("checkpoint", "checkpoint.json"), ("run", "run.json"))},
    }
    if checks:
        assert chosen.phenotype is not None
        extra["plots"] = [str(p) for p in verification_plots(
            config, motion_of(chosen.phenotype, config), out / "plots",
            f"{config.name}: best")]
        # the seed scored as the evolution scored (same cycles and weights)
        if seed_motion is not None:
            with MotionFitness(config.fitness_spec()) as fit:
                ev = fit.evaluate_gaits([seed_motion])[0]
            extra["seed_score"] = {"score": fit.score(ev), "thesis_score": ev.fitness,
                                   "valid": ev.valid, "invalid_reason": ev.invalid_reason}
        record = {"cycles": config.verify.cycles, "tolerance": config.verify.tolerance,
                  "checks": {k: c.to_dict() for k, c in checks.items()}, **extra}
        write_json_atomic(out / "verify.json", record)
        summary["verify"] = record
        summary["files"]["verify"] = str(out / "verify.json")
        summary["files"]["plots"] = str(out / "plots")
    write_json_atomic(out / "summary.json", summary)
    return summary
