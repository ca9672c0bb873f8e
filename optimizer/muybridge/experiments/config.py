"""Optimisation configs (TOML): one GE run of a motion grammar on the physics horse.

A config file (examples in `data/experiments/`)::

    [optimise]
    name = "trot-concatenating"
    gait = "trot"                       # Table B.3 phase offsets, Table 4.2 symmetry
    froude = 1.31                       # stride frequency and predictions (eq 4.2-4.4)
    seed_gait = "data/seed/trot.gait"   # seed curves (repo-relative, config-relative or absolute)
    grammar = "concatenating"           # template in grammars/ (or a path)
    extensions = ["stance_warp"]        # grammar fragments put before it (grammars/NAME.bnf)
    seed_in_population = false          # the unmodified seed motion is one of generation 0

    [grammar]                           # values for the template (Grammar Writer, §9.1.1)
    low_amp_max = 20
    free = ["scapula", "humerus", "femur"]   # curves that may evolve (default: all)

    [ge]                                # muybridge.ge.EngineConfig fields (Table 8.1 defaults)
    population_size = 75
    generations = 50

    [sim]                               # muybridge.sim.SimConfig fields, + timestep
    cycles = 4
    warmup_cycles = 2

    [fitness]                           # weights (eq 8.4-8.9) and how invalid motion scores
    stride = 1.0
    duty = 1.0
    energy = 1.0
    distance = 0.0
    band = 0.0                          # an extension: errors beyond band_width (default:
                                        # [verify] tolerance) cost extra (fitness/physics.py)
    invalid = "graded"                  # or "thesis" (see muybridge.experiments.fitness)

    [verify]                            # the best is re-simulated for longer at the end
    cycles = 10
    tolerance = 0.15                    # dynamic-similarity bar on duty factors and strides
    candidates = 1                      # re-simulate the K best of the final population and
                                        # keep the best-scoring one that passes (runner.py)

    [[schedule]]                        # optional epochs (Tables 8.3 / 8.4)
    first = 0
    last = 10
    weights = { distance = 1, duty = 1, stride = 1, energy = 1 }
    free = ["scapula", "humerus", "femur"]

Unknown keys are errors naming the file and line. `merge` lays a table of overrides over a
config's table form (the experiment suite's variants).
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from .. import DATA_DIR, GRAMMAR_DIR, REPO_ROOT
from ..errors import ConfigError
from ..ge import EngineConfig
from ..motion.bones import SYM_CURVES
from ..named_files import find_named, names_in

EXPERIMENT_DIR = DATA_DIR / "experiments"

_SECTIONS = ("optimise", "grammar", "ge", "sim", "fitness", "verify", "schedule")
_OPTIMISE_KEYS = {"name", "description", "gait", "froude", "seed_gait", "grammar", "extensions",
                  "symmetry", "thesis", "seed_in_population"}
_SIM_KEYS = {"cycles", "warmup_cycles", "ramp_cycles", "lock_time", "backend", "threads",
             "chunk", "terrain", "timestep"}
_FITNESS_KEYS = {"stride", "duty", "energy", "distance", "deviation", "band", "band_width",
                 "invalid"}
_VERIFY_KEYS = {"cycles", "tolerance", "warmup_cycles", "candidates"}
_EPOCH_KEYS = {"first", "last", "weights", "free"}


@dataclass
class EpochConfig:
    first: int
    last: int | None
    weights: dict[str, float] = field(default_factory=dict)
    free: list[str] | None = None


@dataclass
class OptimiseConfig:
    """A parsed optimisation config; `data` keeps the table form (saved beside results)."""

    name: str
    gait: str
    froude: float
    grammar: str
    seed_gait: str | None
    seed_in_population: bool
    extensions: list[str]
    symmetry: str
    grammar_values: dict[str, Any]
    free: list[str] | None
    ge: EngineConfig
    sim: dict[str, Any]
    weights: dict[str, float]
    invalid: str
    verify_cycles: int
    verify_warmup: int
    tolerance: float
    verify_candidates: int
    schedule: list[EpochConfig]
    description: str = ""
    thesis: str = ""
    source: str | None = None
    data: dict[str, Any] = field(default_factory=dict)

    # ---- paths ---------------------------------------------------------------------------
    def grammar_path(self) -> Path:
        return resolve_grammar(self.grammar, self.source)

    def seed_path(self) -> Path | None:
        return resolve_path(self.seed_gait, self.source) if self.seed_gait else None

    def to_dict(self) -> dict[str, Any]:
        return copy.deepcopy(self.data)


def resolve_path(value: str, source: str | None) -> Path:
    """A path as written in a config: absolute, relative to the config file, or to the repo."""
    p = Path(value)
    if p.is_absolute():
        return p
    if source is not None and (Path(source).parent / p).exists():
        return Path(source).parent / p
    return REPO_ROOT / p


def resolve_grammar(name: str, source: str | None = None) -> Path:
    for cand in (GRAMMAR_DIR / f"{name}.bnf", GRAMMAR_DIR / name):
        if cand.is_file():
            return cand
    p = resolve_path(name, source)
    if p.is_file():
        return p
    raise ConfigError(f"no grammar {name!r}", file=source,
                      hint=f"grammars/: {names_in(GRAMMAR_DIR, '.bnf')}")


def _line_of(text: str, key: str, section: str | None = None) -> int | None:
    """Line of `key = ...` (inside [section] when given) in a TOML text, best effort."""
    current = None
    pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for no, line in enumerate(text.splitlines(), 1):
        head = re.match(r"^\s*\[\[?\s*([A-Za-z0-9_.]+)\s*\]\]?", line)
        if head:
            current = head.group(1)
            if current == key and section in (None, key):
                return no
            continue
        if pattern.match(line) and (section is None or current == section):
            return no
    return None


def load_toml(path: str | Path) -> tuple[dict[str, Any], str]:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read config: {exc.strerror}", file=path) from None
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as exc:
        found = re.search(r"\(at line (\d+), column \d+\)", str(exc))
        raise ConfigError(f"not valid TOML: {exc}", file=path,
                          line=int(found.group(1)) if found else None) from None


def resolve_config(name_or_path: str | Path) -> Path:
    found = find_named(name_or_path, EXPERIMENT_DIR, ".toml")
    if found is None:
        raise ConfigError(f"no config {str(name_or_path)!r}",
                          hint=f"data/experiments/: {names_in(EXPERIMENT_DIR, '.toml')}")
    return found


def load_config(path: str | Path) -> OptimiseConfig:
    path = resolve_config(path)
    data, text = load_toml(path)
    return parse_config(data, source=str(path), text=text)


def merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """`over` laid on `base`, tables merged key by key, everything else replaced."""
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def parse_config(data: Mapping[str, Any], *, source: str | None = None,
                 text: str = "") -> OptimiseConfig:
    def fail(msg: str, key: str | None = None, section: str | None = None,
             hint: str | None = None) -> ConfigError:
        line = _line_of(text, key, section) if (key and text) else None
        return ConfigError(msg, file=source, line=line, hint=hint)

    def table(name: str) -> dict[str, Any]:
        v = data.get(name, {})
        if not isinstance(v, dict):
            raise fail(f"[{name}] must be a table", name)
        return dict(v)

    def check_keys(values: Mapping[str, Any], known: set[str], section: str) -> None:
        for k in values:
            if k not in known:
                raise fail(f"unknown key {k!r} in [{section}]", k, section,
                           hint=f"known: {', '.join(sorted(known))}")

    for k in data:
        if k not in _SECTIONS:
            raise fail(f"unknown section [{k}]", k, hint=f"sections: {', '.join(_SECTIONS)}")
    opt = table("optimise")
    check_keys(opt, _OPTIMISE_KEYS, "optimise")
    for key in ("name", "grammar"):
        if not isinstance(opt.get(key), str) or not opt[key]:
            raise fail(f"[optimise] needs `{key}` (a string)", key, "optimise")
    froude = opt.get("froude", 1.0)
    if isinstance(froude, bool) or not isinstance(froude, int | float) or not 0 < froude <= 4.5:
        raise fail("`froude` must be a number in (0, 4.5]", "froude", "optimise")
    seed_in_population = opt.get("seed_in_population", False)
    if not isinstance(seed_in_population, bool):
        raise fail("`seed_in_population` must be true or false", "seed_in_population",
                   "optimise")
    if seed_in_population and not opt.get("seed_gait"):
        raise fail("`seed_in_population` needs a `seed_gait`", "seed_in_population",
                   "optimise")
    symmetry = opt.get("symmetry", "SYM")
    if symmetry != "SYM":
        raise fail("only SYM motion (12 curves) is supported by the motion grammars",
                   "symmetry", "optimise")
    extensions = opt.get("extensions", [])
    if not isinstance(extensions, list) or not all(isinstance(e, str) for e in extensions):
        raise fail("`extensions` must be a list of grammar fragment names", "extensions",
                   "optimise")

    grammar_values = table("grammar")
    free = grammar_values.pop("free", None)
    if free is not None:
        _check_free(free, fail, "grammar")

    ge_values = table("ge")
    try:
        ge = EngineConfig.from_dict(ge_values)
    except ConfigError as exc:
        key = next((k for k in ge_values if k in exc.message), None)
        raise fail(exc.message, key, "ge", hint=exc.hint) from None
    except TypeError as exc:
        raise fail(f"[ge]: {exc}") from None

    sim = table("sim")
    check_keys(sim, _SIM_KEYS, "sim")
    for key in ("cycles", "warmup_cycles"):
        if key in sim and (not isinstance(sim[key], int) or sim[key] < (1 if key == "cycles"
                                                                         else 0)):
            raise fail(f"[sim] `{key}` must be a whole number >= 1", key, "sim")

    fit = table("fitness")
    check_keys(fit, _FITNESS_KEYS, "fitness")
    invalid = fit.pop("invalid", "thesis")
    if invalid not in ("thesis", "graded"):
        raise fail("[fitness] `invalid` must be \"thesis\" or \"graded\"", "invalid",
                   "fitness")
    weights = {"stride": 1.0, "duty": 1.0, "energy": 1.0, "distance": 0.0, "deviation": 0.0,
               "band": 0.0}
    for k, v in fit.items():
        if isinstance(v, bool) or not isinstance(v, int | float) or v < 0:
            raise fail(f"[fitness] weight `{k}` must be a number >= 0", k, "fitness")
        weights[k] = float(v)

    ver = table("verify")
    check_keys(ver, _VERIFY_KEYS, "verify")
    tolerance = float(ver.get("tolerance", 0.15))
    if not 0 < tolerance < 1:
        raise fail("[verify] `tolerance` must lie in (0, 1)", "tolerance", "verify")
    weights.setdefault("band_width", tolerance)
    if not 0 < weights["band_width"] < 1:
        raise fail("[fitness] `band_width` must lie in (0, 1)", "band_width", "fitness")
    candidates = ver.get("candidates", 1)
    if isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 1:
        raise fail("[verify] `candidates` must be an integer >= 1", "candidates", "verify")

    epochs = []
    raw_schedule = data.get("schedule", [])
    if not isinstance(raw_schedule, list):
        raise fail("`schedule` must be an array of tables ([[schedule]])", "schedule")
    for k, e in enumerate(raw_schedule):
        if not isinstance(e, dict):
            raise fail("each [[schedule]] entry must be a table", "schedule")
        check_keys(e, _EPOCH_KEYS, "schedule")
        if not isinstance(e.get("first"), int):
            raise fail(f"[[schedule]] entry {k + 1} needs `first` (a generation)", "first",
                       "schedule")
        w = e.get("weights", {})
        if not isinstance(w, dict) or any(x not in weights for x in w):
            raise fail(f"[[schedule]] entry {k + 1}: `weights` keys are {', '.join(weights)}",
                       "weights", "schedule")
        if e.get("free") is not None:
            _check_free(e["free"], fail, "schedule")
        epochs.append(EpochConfig(e["first"], e.get("last"),
                                  {x: float(y) for x, y in w.items()}, e.get("free")))

    return OptimiseConfig(
        name=opt["name"], gait=str(opt.get("gait", "trot")), froude=float(froude),
        grammar=opt["grammar"], seed_gait=opt.get("seed_gait"),
        seed_in_population=seed_in_population, extensions=list(extensions),
        symmetry=symmetry, grammar_values=grammar_values, free=free, ge=ge, sim=sim,
        weights=weights, invalid=invalid, verify_cycles=int(ver.get("cycles", 10)),
        verify_warmup=int(ver.get("warmup_cycles", sim.get("warmup_cycles", 2))),
        tolerance=tolerance, verify_candidates=candidates, schedule=epochs,
        description=str(opt.get("description", "")),
        thesis=str(opt.get("thesis", "")), source=source, data=copy.deepcopy(dict(data)))


def _check_free(free: object, fail: Any, section: str) -> None:
    if not isinstance(free, list) or not all(isinstance(x, str) for x in free):
        raise fail("`free` must be a list of curve names", "free", section)
    bad = [x for x in free if x not in SYM_CURVES]
    if bad:
        raise fail(f"`free` names unknown curves: {', '.join(bad)}", "free", section,
                   hint=f"curves: {', '.join(SYM_CURVES)}")


def free_mask(free: list[str] | None) -> list[bool] | None:
    """Per SYM curve, whether it may evolve (None: all)."""
    if free is None:
        return None
    return [name in free for name in SYM_CURVES]


def engine_fields() -> set[str]:
    return {f.name for f in fields(EngineConfig)}
