"""The chapter 8 experiment suite (`muybridge experiment NAME --runs R`).

An experiment file (`data/experiments/ch8-*.toml`)::

    [experiment]
    name = "ch8-grammars"
    title = "..."
    thesis = "§8.2, Figs. 8.3 and 8.7, Table 8.2"
    base = "trot-concatenating"         # the optimisation config every variant starts from
    runs = 3                            # default R (the thesis: 30)
    first_seed = 1                      # run k of every variant uses seed first_seed + k

    [[figure]]                          # Fig. 8.3-style plots (best and average over runs)
    name = "fig8_3"
    title = "..."
    variants = ["numerical", "concatenating", "hybrid"]

    [[variant]]
    name = "numerical"
    label = "Numerical"
    [variant.set.optimise]              # laid over the base config (`config.merge`)
    grammar = "numerical"

    [traversal]                         # optional (§8.4): motions timed over a terrain
    terrain = "step"
    finish_x = 7.0                      # m, where the thoracic centre has crossed it
    cycles = 10
    reference = "data/optimised/trot.gait"   # the flat-optimised motion to compare with

Every (variant, seed) run is an `optimise` run in `RUNS/GRAMMAR-KEY-sSEED/` (KEY: a digest of
what it computes, `OptimiseConfig.key`); a finished run is reused and an interrupted one
resumed, so an experiment can be stopped and started again. A finished run is also kept in
compact form, `FINISHED/GRAMMAR-KEY-sSEED.json.gz` (its config, summary, verification and
per-generation statistics; results/finished/ is committed, the heavy run directories are not),
so a study continues on any machine and its report rebuilds from the repository alone.
Runs go to a local process pool (`workers`) or to Ray (`ray`); each run is deterministic for its
seed, so the results do not depend on how they were distributed.

Outputs in OUT (default `results/NAME`): `summary.json`, `report.md` (the Table 8.2-style
summary, the unoptimised seed's score, the verification of every best, wall times),
`FIGURE.png` per figure, and for a traversal `traversal.png`.
"""

from __future__ import annotations

import gzip
import json
import math
import multiprocessing
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .. import REPO_ROOT
from ..errors import ConfigError
from ..fileio import write_bytes_atomic, write_json_atomic, write_text_atomic
from ..ge.search import has_checkpoint
from ..motion.gaitfile import read_gait_blocks
from ..motion.phenotype import phenotype_motion
from ..progress import ProgressBar
from ..sim.terrain import load_terrain
from .compare import comparison, report_lines
from .config import (
    EXPERIMENT_DIR,
    OptimiseConfig,
    _line_of,
    load_toml,
    merge,
    parse_config,
    resolve_config,
    resolve_path,
)
from .executors import cores
from .fitness import MotionFitness
from .plots import fitness_png, traversal_png
from .ray_runs import run_on_ray
from .runner import optimise

_EXPERIMENT_KEYS = {"name", "title", "thesis", "base", "runs", "first_seed", "description",
                    "thesis_finding", "control"}
_VARIANT_KEYS = {"name", "label", "set", "description", "runs", "thesis"}
# a variant's numbers from the thesis (Table 8.2), for the side-by-side section (`compare`)
_THESIS_KEYS = {"avg_best", "best_std_dev", "best_std_err", "avg_avg", "avg_std_dev",
                "avg_std_err", "runs"}
_FIGURE_KEYS = {"name", "title", "variants"}
_TRAVERSAL_KEYS = {"terrain", "finish_x", "cycles", "reference", "reference_label"}


@dataclass
class Variant:
    name: str
    label: str
    config: OptimiseConfig
    description: str = ""
    runs: int | None = None  # overrides the experiment's R for this variant
    thesis: dict[str, float] = field(default_factory=dict)  # its thesis numbers (Table 8.2)


@dataclass
class Figure:
    name: str
    title: str
    variants: list[str]


@dataclass
class Traversal:
    terrain: str
    finish_x: float
    cycles: int
    reference: str
    reference_label: str = "flat-optimised"


@dataclass
class Experiment:
    name: str
    title: str
    thesis: str
    description: str
    runs: int
    first_seed: int
    variants: list[Variant]
    figures: list[Figure]
    traversal: Traversal | None
    source: str
    base: str
    data: dict[str, Any] = field(default_factory=dict)
    thesis_finding: str = ""  # what the thesis concludes, quoted beside the tests
    control: str | None = None  # test every variant against this one (else every pair)


def load_experiment(name_or_path: str | Path) -> Experiment:
    path = resolve_config(name_or_path)
    data, text = load_toml(path)

    def fail(msg: str, key: str | None = None, section: str | None = None,
             hint: str | None = None) -> ConfigError:
        return ConfigError(msg, file=path, line=_line_of(text, key, section) if key else None,
                           hint=hint)

    if "experiment" not in data:
        if "optimise" in data:
            raise fail("this is an optimisation config, not an experiment",
                       hint=f"run it with: muybridge optimise {path}")
        raise fail("missing [experiment] table")
    for k in data:
        if k not in ("experiment", "variant", "figure", "traversal"):
            raise fail(f"unknown section [{k}]", k)
    exp = data["experiment"]
    for k in exp:
        if k not in _EXPERIMENT_KEYS:
            raise fail(f"unknown key {k!r} in [experiment]", k, "experiment",
                       hint=f"known: {', '.join(sorted(_EXPERIMENT_KEYS))}")
    for key in ("name", "base"):
        if not isinstance(exp.get(key), str):
            raise fail(f"[experiment] needs `{key}`", key, "experiment")
    base_path = resolve_config(exp["base"])
    base_data, base_text = load_toml(base_path)
    parse_config(base_data, source=str(base_path), text=base_text)  # report base errors there
    variants = []
    seen = set()
    for v in data.get("variant", []):
        for k in v:
            if k not in _VARIANT_KEYS:
                raise fail(f"unknown key {k!r} in [[variant]]", k, "variant")
        name = v.get("name")
        if not isinstance(name, str) or not name or name in seen:
            raise fail("each [[variant]] needs a unique `name`", "name", "variant")
        seen.add(name)
        merged = merge(base_data, v.get("set", {}))
        merged.setdefault("optimise", {})["name"] = f"{exp['name']}-{name}"
        try:
            cfg = parse_config(merged, source=str(base_path))
        except ConfigError as exc:
            raise fail(f"variant {name!r}: {exc.message}", "name", "variant",
                       hint=exc.hint) from None
        vr = v.get("runs")
        if vr is not None and (not isinstance(vr, int) or vr < 1):
            raise fail(f"variant {name!r}: `runs` must be a whole number >= 1", "runs",
                       "variant")
        thesis = v.get("thesis", {})
        if not isinstance(thesis, dict) or any(
                k not in _THESIS_KEYS or isinstance(x, bool) or not isinstance(x, int | float)
                or not math.isfinite(x) for k, x in thesis.items()):
            raise fail(f"variant {name!r}: `thesis` is a table of numbers with keys "
                       f"{', '.join(sorted(_THESIS_KEYS))}", "thesis", "variant")
        variants.append(Variant(name, str(v.get("label", name)), cfg,
                                str(v.get("description", "")), vr,
                                {k: float(x) for k, x in thesis.items()}))
    if not variants:
        raise fail("an experiment needs at least one [[variant]]")
    figures = []
    for f in data.get("figure", []):
        for k in f:
            if k not in _FIGURE_KEYS:
                raise fail(f"unknown key {k!r} in [[figure]]", k, "figure")
        names = f.get("variants", [v.name for v in variants])
        bad = [n for n in names if n not in seen]
        if bad:
            raise fail(f"[[figure]] names unknown variants: {', '.join(bad)}", "variants",
                       "figure")
        figures.append(Figure(str(f.get("name", "fitness")), str(f.get("title", "")), names))
    if not figures:
        figures = [Figure("fitness", str(exp.get("title", exp["name"])),
                          [v.name for v in variants])]
    traversal = None
    if "traversal" in data:
        t = data["traversal"]
        for k in t:
            if k not in _TRAVERSAL_KEYS:
                raise fail(f"unknown key {k!r} in [traversal]", k, "traversal")
        try:
            traversal = Traversal(str(t["terrain"]), float(t["finish_x"]),
                                  int(t.get("cycles", 10)), str(t["reference"]),
                                  str(t.get("reference_label", "flat-optimised")))
        except KeyError as exc:
            raise fail(f"[traversal] needs `{exc.args[0]}`", "traversal", "traversal") from None
    runs = exp.get("runs", 3)
    if not isinstance(runs, int) or runs < 1:
        raise fail("`runs` must be a whole number >= 1", "runs", "experiment")
    control = exp.get("control")
    if control is not None and control not in seen:
        raise fail(f"`control` names no variant: {control!r}", "control", "experiment",
                   hint=f"variants: {', '.join(v.name for v in variants)}")
    return Experiment(
        name=exp["name"], title=str(exp.get("title", exp["name"])),
        thesis=str(exp.get("thesis", "")), description=str(exp.get("description", "")),
        runs=runs, first_seed=int(exp.get("first_seed", 1)), variants=variants,
        figures=figures, traversal=traversal, source=str(path), base=str(base_path),
        data=data, thesis_finding=str(exp.get("thesis_finding", "")), control=control)


def experiment_names() -> list[str]:
    out = []
    for f in sorted(EXPERIMENT_DIR.glob("*.toml")):
        data, _ = load_toml(f)
        if "experiment" in data:
            out.append(f.stem)
    return out


# ---- running ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Job:
    variant: str
    seed: int
    out: str
    config: dict[str, Any]
    source: str | None
    threads: int | None = None
    finished: Path | None = None  # where compact records live (default FINISHED_DIR)


RUNS_DIR = REPO_ROOT / "results" / "runs"
FINISHED_DIR = RUNS_DIR.parent / "finished"
FINISHED_FORMAT = "muybridge-finished-run"
RUNS_GITIGNORE = """# per-run files kept out of git: checkpoints (large), plots, written grammars
*/checkpoint.json
*/plots/
*/fitness.png
*/grammar.bnf
"""


def run_dir(runs: Path, config: OptimiseConfig, seed: int) -> Path:
    """`runs/GRAMMAR-KEY-sSEED`: one directory per (what is computed, seed)."""
    return runs / f"{Path(config.grammar).stem}-{config.key()}-s{seed}"


def finished_path(run_dir: Path, finished: Path | None = None) -> Path:
    return (finished or FINISHED_DIR) / f"{Path(run_dir).name}.json.gz"


def write_finished(run_dir: Path, summary: dict[str, Any], finished: Path | None = None
                   ) -> Path:
    """The compact record of a finished run (module doc): everything its report needs."""
    config = json.loads((run_dir / "config.json").read_text(encoding="utf-8"))
    stats = json.loads((run_dir / "stats.json").read_text(encoding="utf-8"))["generations"]
    record = {"format": FINISHED_FORMAT, "version": 1, "run": run_dir.name,
              "config": config["config"], "summary": _repo_relative(summary), "stats": stats}
    text = json.dumps(record, separators=(",", ":"), allow_nan=False)
    path = finished_path(run_dir, finished)
    # mtime 0: the same record gives the same bytes (no churn in git)
    write_bytes_atomic(path, gzip.compress(text.encode("utf-8"), mtime=0))
    return path


def read_finished(path: Path) -> dict[str, Any] | None:
    """A compact record's summary (with its statistics), or None when there is none."""
    if not path.is_file():
        return None
    try:
        record = json.loads(gzip.decompress(path.read_bytes()).decode("utf-8"))
    except (OSError, EOFError, ValueError, UnicodeDecodeError) as exc:
        raise ConfigError(f"not a finished-run record: {exc}", file=path) from None
    if not isinstance(record, dict) or record.get("format") != FINISHED_FORMAT:
        raise ConfigError("not a finished-run record", file=path)
    summary = dict(record["summary"])
    summary["stats"] = record["stats"]
    summary["record"] = str(path)
    return summary


def _finished(d: Path, finished: Path | None = None) -> dict[str, Any] | None:
    """A finished run's summary: from its compact record, else from its directory (writing
    the record then)."""
    done = read_finished(finished_path(d, finished))
    if done is not None:
        return done
    p = d / "summary.json"
    if not p.is_file():
        return None
    s = json.loads(p.read_text(encoding="utf-8"))
    if not (s.get("finished") and "verify" in s):
        return None
    write_finished(d, s, finished)
    return s


def run_job(job: Job, progress: bool = False) -> dict[str, Any]:
    """One run of an experiment (in this process): reuse, resume or start it."""
    d = Path(job.out)
    done = _finished(d, job.finished)
    if done is not None:
        return done
    cfg = parse_config(job.config, source=job.source)
    if job.threads is not None:
        cfg = cfg.with_threads(job.threads)
    if has_checkpoint(d):
        summary = optimise(None, d, resume=True, progress=progress, workers=1)
    else:
        summary = optimise(cfg, d, seed=job.seed, progress=progress, workers=1)
    if summary.get("finished") and "verify" in summary:
        write_finished(d, summary, job.finished)
    return summary


def _run_job_quiet(job: Job) -> dict[str, Any]:
    return run_job(job, progress=False)


def run_job_record(job: Job) -> bytes:
    """One run, on a cluster node: its compact record's bytes (for the driver to keep)."""
    run_job(job, progress=False)
    return finished_path(Path(job.out), job.finished).read_bytes()


def run_jobs(jobs: Sequence[Job], *, workers: int = 1, ray: str | None = None,
             progress: bool = True) -> list[dict[str, Any]]:
    """Every job's summary, in order."""
    # on Ray the cluster's progress line (nodes, throughput) replaces this one
    bar = ProgressBar(len(jobs), "runs", enabled=progress and not ray)
    results: list[dict[str, Any] | None] = [None] * len(jobs)

    def done(k: int, s: dict[str, Any], where: str = "") -> None:
        results[k] = s
        finished = sum(r is not None for r in results)
        if progress:
            sys.stderr.write(f"  {jobs[k].variant} seed {jobs[k].seed}: best "
                             f"{s['best']['score']:.2f} ({s['wall_seconds']:.0f} s{where})\n")
        bar.update(finished)

    if ray:
        def landed(k: int, record: bytes, node: str) -> None:
            # the record comes over the wire: the driver keeps it, not the worker's disk
            path = finished_path(Path(jobs[k].out), jobs[k].finished)
            write_bytes_atomic(path, record)
            summary = read_finished(path)
            assert summary is not None
            done(k, summary, f", node {node[:12]}")

        todo = []  # what is finished here is not sent (a worker's disk may not have it)
        for k, j in enumerate(jobs):
            s = _finished(Path(j.out), j.finished)
            if s is not None:
                done(k, s, ", reused")
            else:
                todo.append(k)
        if todo:
            run_on_ray([jobs[k] for k in todo], ray, run_job_record,
                       lambda i, record, node: landed(todo[i], record, node),
                       progress=progress)
    elif workers > 1 and len(jobs) > 1:
        threads = max(1, cores() // workers)
        jobs = [replace(j, threads=threads) for j in jobs]
        with ProcessPoolExecutor(max_workers=workers,
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(_run_job_quiet, j): k for k, j in enumerate(jobs)}
            for f in as_completed(futures):
                done(futures[f], f.result())
    else:
        for k, j in enumerate(jobs):
            done(k, run_job(j, progress=progress))
    return results  # type: ignore[return-value]


def resized(config: OptimiseConfig, population: int | None = None,
            generations: int | None = None) -> OptimiseConfig:
    """The config with another population size and/or number of generations (a cheaper
    version of an experiment). Schedule epochs (Tables 8.3/8.4) keep their share of the run:
    with boundary b(x) = round(x (G + 1) / (G0 + 1)) (generations 0..G against 0..G0), an
    epoch [first, last] becomes [b(first), b(last + 1) - 1]; epochs left empty are dropped."""
    sizes: dict[str, int] = {}
    if population is not None:
        sizes["population_size"] = population
        sizes["elite_size"] = min(config.ge.elite_size, population - 1)
        sizes["tournament_size"] = min(config.ge.tournament_size, population)
    schedule = config.schedule
    if generations is not None:
        g0 = config.ge.generations

        def b(x: int) -> int:
            return round(x * (generations + 1) / (g0 + 1))

        sizes["generations"] = generations
        epochs = []
        for e in config.schedule:
            first = b(e.first)
            last = e.last
            if last is not None:
                last = min(generations, b(last + 1) - 1)
                if last < first:
                    continue
            epochs.append(replace(e, first=first, last=last))
        schedule = tuple(epochs)
    out = replace(config.with_ge(**sizes), schedule=schedule)
    if out.verify.candidates > out.ge.population_size:
        out = replace(out, verify=replace(out.verify, candidates=out.ge.population_size))
    return out


def run_experiment(exp: Experiment, *, runs: int | None = None, out: str | Path | None = None,
                   workers: int = 1, ray: str | None = None, variants: Sequence[str] = (),
                   progress: bool = True, runs_dir: str | Path | None = None,
                   population: int | None = None, generations: int | None = None,
                   finished_only: bool = False) -> dict[str, Any]:
    """Run (or complete) every run of an experiment, then write its summary and report.
    Runs live in `runs_dir` (default results/runs, or OUT/runs when OUT is given), keyed by
    what they compute, so experiments that share a variant share its runs. `population` and
    `generations` resize every variant (`resized`); `finished_only` runs nothing and
    summarises the runs that have finished (a report while the others still run)."""
    if population is not None or generations is not None:
        exp = replace(exp, variants=[replace(v, config=resized(v.config, population,
                                                               generations))
                                     for v in exp.variants])
    out = Path(out) if out else REPO_ROOT / "results" / exp.name
    runs_path = Path(runs_dir) if runs_dir else (out / "runs" if out != REPO_ROOT / "results"
                                                 / exp.name else RUNS_DIR)
    chosen = [v for v in exp.variants if not variants or v.name in variants]
    if variants and len(chosen) != len(set(variants)):
        known = ", ".join(v.name for v in exp.variants)
        raise ConfigError(f"unknown variant in {', '.join(variants)}", hint=f"known: {known}")
    finished = runs_path.parent / "finished"  # results/finished beside results/runs
    out.mkdir(parents=True, exist_ok=True)
    runs_path.mkdir(parents=True, exist_ok=True)
    write_text_atomic(runs_path / ".gitignore", RUNS_GITIGNORE)
    jobs = []
    for v in chosen:
        n = runs or v.runs or exp.runs
        for k in range(n):
            seed = exp.first_seed + k
            jobs.append(Job(v.name, seed, str(run_dir(runs_path, v.config, seed)),
                            v.config.to_dict(), v.config.source, finished=finished))
    pending: dict[str, int] = {}
    if finished_only:
        done = [(j, _finished(Path(j.out), finished)) for j in jobs]
        for j, s in done:
            if s is None:
                pending[j.variant] = pending.get(j.variant, 0) + 1
        jobs = [j for j, s in done if s is not None]
        chosen = [v for v in chosen if any(j.variant == v.name for j in jobs)]
        if not chosen:
            raise ConfigError(f"{exp.name}: no finished runs to report yet",
                              hint="run the experiment without --finished-only first")
    t0 = time.perf_counter()
    summaries = run_jobs(jobs, workers=workers, ray=ray, progress=progress)
    wall = time.perf_counter() - t0
    by_variant: dict[str, list[dict[str, Any]]] = {v.name: [] for v in chosen}
    for j, s in zip(jobs, summaries, strict=True):
        by_variant[j.variant].append(s)
    return summarise(exp, out, chosen, by_variant, wall_seconds=wall, workers=workers, ray=ray,
                     pending=pending)


# ---- summaries ----------------------------------------------------------------------------

def stats_of(values: Sequence[float]) -> dict[str, float | None]:
    """Mean, standard deviation (n - 1) and standard error, as Table 8.2 reports them."""
    a = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if a.size == 0:
        return {"mean": None, "std_dev": None, "std_err": None, "n": 0}
    sd = float(a.std(ddof=1)) if a.size > 1 else 0.0
    return {"mean": float(a.mean()), "std_dev": sd, "std_err": sd / math.sqrt(a.size),
            "n": int(a.size)}


def _selected(run: dict[str, Any]) -> dict[str, Any]:
    """Which candidate a run kept (runs without a selection kept the evolution's best)."""
    sel = run.get("selected") or {"score": run["best"]["score"], "candidates": 1, "rank": 0}
    return {k: sel[k] for k in ("score", "candidates", "rank")}


def _history(run: dict[str, Any]) -> list[dict[str, Any]]:
    if "stats" in run:  # a compact record
        return run["stats"]
    stats = Path(run["out"]) / "stats.json"
    return json.loads(stats.read_text(encoding="utf-8"))["generations"]


def summarise(exp: Experiment, out: Path, variants: Sequence[Variant],
              runs: dict[str, list[dict[str, Any]]], *, wall_seconds: float = 0.0,
              workers: int = 1, ray: str | None = None,
              pending: dict[str, int] | None = None) -> dict[str, Any]:
    rows = []
    for v in variants:
        rs = runs[v.name]
        checks = [r["verify"]["checks"]["best"] for r in rs]
        rows.append({
            "variant": v.name, "label": v.label, "runs": len(rs),
            "grammar": v.config.grammar, "extensions": list(v.config.extensions),
            "invalid": v.config.fitness.invalid, "froude": v.config.froude,
            "population_size": v.config.ge.population_size,
            "generations": v.config.ge.generations,
            "pending_runs": (pending or {}).get(v.name, 0),
            "best": stats_of([r["best"]["score"] for r in rs]),
            "average": stats_of([r["final_average"] for r in rs]),
            "best_thesis": stats_of([r["best"]["details"].get("thesis_score") for r in rs]),
            "verified_valid": sum(c["valid"] for c in checks),
            "verified_pass": sum(c["passes"] for c in checks),
            "wall_seconds": stats_of([r["wall_seconds"] for r in rs]),
            "seed_score": rs[0]["verify"].get("seed_score") if rs else None,
            "per_run": [{
                "seed": r["seed"], "best": r["best"]["score"],
                "selected": _selected(r),
                "best_thesis": r["best"]["details"].get("thesis_score"),
                "final_average": r["final_average"], "wall_seconds": r["wall_seconds"],
                "evaluations": r["evaluations"],
                "verify": r["verify"]["checks"]["best"], "out": r["out"],
                "best_gait": r["files"]["best_gait"],
            } for r in rs],
        })
    figures = []
    for f in exp.figures:
        groups = [(v.label, [_history(r) for r in runs[v.name]]) for v in variants
                  if v.name in f.variants and runs.get(v.name)]
        if not groups:
            continue
        n = max(len(g[1]) for g in groups)
        path = fitness_png(out / f"{f.name}.png", groups,
                           title=f.title or exp.title,
                           note=f"mean over {n} run(s) per variant, shaded +-1 std err; "
                                f"{exp.name}")
        figures.append({"name": f.name, "title": f.title, "path": str(path)})
    thesis = {v.name: v.thesis for v in variants if v.thesis}
    compared = comparison(rows, {v.name: [_history(r) for r in runs[v.name]]
                                 for v in variants}, thesis, exp.control)
    summary: dict[str, Any] = {
        "comparison": compared, "thesis_numbers": thesis,
        "experiment": exp.name, "title": exp.title, "thesis": exp.thesis,
        "description": exp.description, "source": exp.source, "base": exp.base,
        "runs": max((r["runs"] for r in rows), default=0), "variants": rows, "figures": figures,
        "wall_seconds_this_call": wall_seconds, "workers": workers, "ray": ray,
    }
    if exp.traversal is not None:
        summary["traversal"] = traverse(exp, out, variants, runs)
    # committed summaries must not name the machine they were made on
    write_json_atomic(out / "summary.json", _repo_relative(summary))
    write_text_atomic(out / "report.md", report(exp, summary, out))
    return summary


def _repo_relative(value: Any) -> Any:
    """`value` with every absolute path inside the repository made relative to its root."""
    if isinstance(value, dict):
        return {k: _repo_relative(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_repo_relative(v) for v in value]
    if isinstance(value, str) and value.startswith(f"{REPO_ROOT}/"):
        return value[len(str(REPO_ROOT)) + 1:]
    return value


# ---- terrain traversal (§8.4) -------------------------------------------------------------

def traversal_time(t: np.ndarray, x: np.ndarray, finish_x: float) -> float | None:
    """First time the trunk's x reaches finish_x (linear between samples), None if never."""
    idx = np.flatnonzero(x >= finish_x)
    if idx.size == 0:
        return None
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    f = (finish_x - x[i - 1]) / (x[i] - x[i - 1])
    return float(t[i - 1] + f * (t[i] - t[i - 1]))


def traverse(exp: Experiment, out: Path, variants: Sequence[Variant],
             runs: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """Time the reference (flat-optimised) motion and every run's best over the terrain."""
    trav = exp.traversal
    assert trav is not None
    base = variants[0].config
    spec = base.fitness_spec(cycles=trav.cycles, warmup=base.verify.warmup_cycles)
    spec = replace(spec, sim=replace(spec.sim, terrain=trav.terrain))
    motions: list[tuple[str, str, object]] = []
    ref_path = resolve_path(trav.reference, exp.source)
    blocks = read_gait_blocks(ref_path)
    motions.append((trav.reference_label, str(ref_path), blocks[0] if len(blocks) == 1
                    else blocks))
    for v in variants:
        for r in runs[v.name]:
            # the kept phenotype (a compact record has no run directory to read a gait from)
            chosen = (r.get("selected") or r["best"])["phenotype"]
            b = phenotype_motion(chosen, v.config.symmetry)
            motions.append((f"{v.label} seed {r['seed']}", r["files"]["best_gait"],
                            b[0] if len(b) == 1 else b))
    results = []
    traces = []
    with MotionFitness(spec) as fit:
        sim = fit.physics.simulator
        for label, path, gait in motions:
            m, trace = sim.run_traced(gait)
            ev = fit.physics.rescore(m)
            release = sim.plan.lock_time
            t = trace.t - release
            x = trace.root[:, 0, 3]
            fell_at = None
            if not ev.valid:
                times = [v for v in m.first_tilt_time.values() if v is not None]
                if m.explosion_time is not None:
                    times.append(m.explosion_time)
                fell_at = (min(times) - release) if times else None
            tt = traversal_time(t[t >= 0], x[t >= 0], trav.finish_x)
            if tt is not None and fell_at is not None and fell_at < tt:
                tt = None  # it fell before it got there
            results.append({"motion": label, "gait": path, "traversal_seconds": tt,
                            "valid": ev.valid, "invalid_reason": ev.invalid_reason,
                            "fell_at_seconds": fell_at, "distance_m": float(x[-1] - x[0]),
                            "sim_seconds": float(t[-1])})
            traces.append((label + (f": {tt:.2f} s" if tt is not None else ": did not finish"),
                           t, x))
    terrain = load_terrain(trav.terrain)
    plot = traversal_png(out / "traversal.png", traces, terrain, trav.finish_x,
                         title=f"{exp.name}: trunk x over the '{trav.terrain}' terrain")
    return {"terrain": trav.terrain, "finish_x": trav.finish_x, "cycles": trav.cycles,
            "results": results, "plot": str(plot)}


# ---- the markdown report ------------------------------------------------------------------

def _f(v: float | None, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def report(exp: Experiment, s: dict[str, Any], out: Path) -> str:
    lines = [f"# {exp.title}", "",
             f"Experiment `{exp.name}` ({Path(exp.source).name}), thesis {exp.thesis}.", ""]
    if exp.description:
        lines += [exp.description, ""]
    rows = s["variants"]
    n = max(r["runs"] for r in rows)
    base = exp.variants[0].config
    pend = sum(r.get("pending_runs", 0) for r in rows)
    lines += [
        f"Runs: up to **{n}** per variant (the thesis: 30), run k with seed "
        f"{exp.first_seed} + k; sizes (population x generations, Table 8.1 operators; the "
        f"thesis: 75 x 50) and Froude numbers per variant below; {base.gait}, "
        f"{base.sim.cycles} measured cycles per evaluation "
        f"(+{base.sim.warmup_cycles} warm-up), each best re-simulated for "
        f"{base.verify.cycles} cycles.", ""]
    if pend:
        lines += [f"**Partial report:** {pend} run(s) had not finished when it was written "
                  "(column *pending*); rerun the experiment to complete them.", ""]
    lines += [
        "## Table 8.2 style summary (lower is better)", "",
        "| Variant | grammar | P x G | Fr | runs | Avg. Best | Std. Dev. | Std. Err. | "
        "Avg. Avg. | Std. Dev. | Std. Err. | best, thesis score | verified valid | "
        "within 15 % |" + (" pending |" if pend else ""),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if pend else ""),
    ]
    for r in rows:
        b, a, bt = r["best"], r["average"], r["best_thesis"]
        g = r["grammar"] + ("".join(f" + {e}" for e in r["extensions"]))
        lines.append(
            f"| {r['label']} | {g} | {r['population_size']} x {r['generations']} | "
            f"{r['froude']:g} | {r['runs']} | {_f(b['mean'])} | {_f(b['std_dev'])} | "
            f"{_f(b['std_err'])} | {_f(a['mean'])} | {_f(a['std_dev'])} | {_f(a['std_err'])} | "
            f"{_f(bt['mean'])} | {r['verified_valid']}/{r['runs']} | "
            f"{r['verified_pass']}/{r['runs']} |"
            + (f" {r.get('pending_runs', 0)} |" if pend else ""))
    invalids = sorted({r["invalid"] for r in rows})
    lines += ["", "Avg. Best: the final best score averaged over runs; Avg. Avg.: the final "
              "generation's population average, averaged over runs (the thesis's Table 8.2 "
              "columns). Scores use each variant's own fitness (`invalid = "
              + " / ".join(f'"{i}"' for i in invalids) + "`, see the config); the thesis "
              "score column scores the same bests with every invalid motion at 10000.", ""]
    if len(rows) > 1:
        lines += report_lines(s["comparison"], rows, s["thesis_numbers"], exp.thesis_finding)
    seeded = [r for r in rows if r.get("seed_score")]
    if seeded:
        lines += ["## The unoptimised seed", "",
                  "The seed motion re-simulated with each variant's fitness and verification "
                  "length, against that variant's verified bests (lower is better):", "",
                  "| Variant | Fr | seed score | seed thesis score | seed | bests better "
                  "than the seed |", "|---|---|---|---|---|---|"]
        for r in seeded:
            ss = r["seed_score"]
            better = sum(p["selected"]["score"] < ss["score"] for p in r["per_run"])
            lines.append(f"| {r['label']} | {r['froude']:g} | {ss['score']:.1f} | "
                         f"{ss['thesis_score']:.1f} | "
                         + ("valid" if ss["valid"] else f"invalid: {ss['invalid_reason']}")
                         + f" | {better}/{r['runs']} |")
        lines += [""]
    lines += ["## Figures", ""]
    for f in s["figures"]:
        rel = Path(f["path"]).relative_to(out) if Path(f["path"]).is_relative_to(out) \
            else f["path"]
        lines += [f"![{f['title']}]({rel})", ""]
    lines += ["## Every run's best, re-simulated", "",
              "Each best re-simulated from rest for the verification length (valid = no "
              "fall, explosion or out-of-range component over every cycle); errors against "
              "the dynamic-similarity predictions at the variant's Froude number. *kept*: "
              "with `[verify] candidates = K` the run keeps, of the final population's K "
              "best distinct phenotypes re-simulated for the verification length, the "
              "best-scoring one that passes (else the best-scoring one): #rank of K, with "
              "its evolution score; that one is verified here.", "",
              "| Variant | seed | best | thesis score | kept | valid | duty fore | duty hind | "
              "stride fore | stride hind | passes | wall (s) |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        for p in r["per_run"]:
            c = p["verify"]
            e = c["errors"]
            sel = p["selected"]
            kept = "the best" if sel["candidates"] == 1 else (
                f"#{sel['rank'] + 1} of {sel['candidates']} ({sel['score']:.2f})")
            lines.append(
                f"| {r['label']} | {p['seed']} | {p['best']:.2f} | {_f(p['best_thesis'])} | "
                f"{kept} | "
                f"{'yes' if c['valid'] else c['invalid_reason']} | {c['duty_fore']:.3f} "
                f"({e['duty_fore']:+.0%}) | {c['duty_hind']:.3f} ({e['duty_hind']:+.0%}) | "
                f"{c['stride_fore']:.2f} ({e['stride_fore']:+.0%}) | {c['stride_hind']:.2f} "
                f"({e['stride_hind']:+.0%}) | {'yes' if c['passes'] else 'no'} | "
                f"{p['wall_seconds']:.0f} |")
    lines += [""]
    if "traversal" in s:
        t = s["traversal"]
        lines += [f"## Terrain traversal ({t['terrain']}, finish at x = {t['finish_x']:g} m)",
                  "", "| motion | traversal time (s) | valid | distance (m) |",
                  "|---|---|---|---|"]
        for r in t["results"]:
            lines.append(f"| {r['motion']} | {_f(r['traversal_seconds'])} | "
                         f"{'yes' if r['valid'] else r['invalid_reason']} | "
                         f"{r['distance_m']:.2f} |")
        rel = Path(t["plot"]).relative_to(out) if Path(t["plot"]).is_relative_to(out) \
            else t["plot"]
        lines += ["", f"![traversal]({rel})", ""]
    walls = [p["wall_seconds"] for r in rows for p in r["per_run"]]
    if walls:
        lines += ["## Wall time", "",
                  f"{len(walls)} runs, {sum(walls) / 60:.1f} min of run time in all "
                  f"(mean {np.mean(walls):.0f} s per run), on this machine's cores.", ""]
    return "\n".join(lines) + "\n"
