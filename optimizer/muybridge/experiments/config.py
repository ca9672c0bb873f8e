"""Optimisation configs (TOML): one GE run of a motion grammar on the physics horse.

A config file (examples in `data/experiments/`)::

    [optimise]
    name = "trot-concatenating"
    gait = "trot"                       # Table B.3 phase offsets, Table 4.2 symmetry
    froude = 1.31                       # stride frequency and predictions (eq 4.2-4.4)
    seed_gait = "data/seed/trot.gait"   # seed curves (repo-relative, config-relative or absolute)
    grammar = "concatenating"           # template in grammars/ (or a path)
    extensions = ["stance_warp"]        # grammar fragments (grammars/NAME.bnf): stance_warp,
                                        # swing_gain (needs stance_warp), seed_gain
    seed_in_population = false          # the unmodified seed motion is one of generation 0
    kd = "my.kd"                        # spring-damper file (default: the model's own)

    [grammar]                           # values for the template (Grammar Writer, §9.1.1)
    low_amp_max = 20
    free = ["scapula", "humerus", "femur"]   # curves that may evolve (default: all)

    [ge]                                # muybridge.ge.EngineConfig fields (Table 8.1 defaults)
    population_size = 75
    generations = 50

    [sim]                               # muybridge.sim.SimConfig fields, + timestep
    cycles = 4                          # profile = "thesis" | "horse" (biomech.profiles)
    warmup_cycles = 2
    offsets = [0, 0.5, 0.5, 0]          # limb phase offsets (default: the gait's Table B.3)
    friction = 1.0                      # ground friction
    balance = "torques"                 # or "off": the §7.2.2 corrective torques
    cadence = 1.0                       # cycle frequency / the profile's stride frequency

    [fitness]                           # weights (eq 8.4-8.9) and how invalid motion scores
    stride = 1.0
    duty = 1.0
    energy = 1.0
    distance = 0.0
    band = 0.0                          # an extension: errors beyond band_width (default:
                                        # [verify] tolerance) cost extra (fitness/physics.py)
    flight = 0.0                        # an extension: hoof flight beyond flight_fore /
                                        # flight_hind (m; 0.27 / 0.17) costs extra
    invalid = "graded"                  # or "thesis" (see muybridge.experiments.fitness)

    [verify]                            # the best is re-simulated for longer at the end
    cycles = 10
    tolerance = 0.15                    # dynamic-similarity bar on duty factors and strides
    candidates = 1                      # re-simulate the K best of the final population and
                                        # keep the best-scoring one that passes (runner.py)

    [executor]                          # how, never what (not part of a run's identity)
    workers = 1                         # fitness worker processes (--workers)
    ray = ""                            # a Ray address (--ray)

    [[schedule]]                        # optional epochs (Tables 8.3 / 8.4)
    first = 0
    last = 10
    weights = { distance = 1, duty = 1, stride = 1, energy = 1 }
    free = ["scapula", "humerus", "femur"]

A config is frozen and made of typed parts, validated once, here: an unknown key, a value of
the wrong type (a float for a count, a string for a number, NaN, inf) or out of range is a
`FILE:LINE: message` error before anything runs. Every size a user controls is bounded
(population, generations, cycles, ...). Overrides (`--population`, an experiment's resized
variants) are `dataclasses.replace` on the parts; `to_dict()` is the canonical table form
(every key, defaults included) that `parse_config` reads back to an equal config, and `key()`
digests what a run computes (names, descriptions, the executor and threads left out).
`merge` lays a table of overrides over a table (how an experiment file writes its variants).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from .. import DATA_DIR, GRAMMAR_DIR, REPO_ROOT
from ..biomech.profiles import DEFAULT_PROFILE, PROFILES, gait_profile
from ..biomech.tables import GAITS
from ..errors import ConfigError
from ..fileio import parse_user_toml
from ..fitness.physics import FitnessWeights
from ..ge import EngineConfig
from ..motion.bones import SYM_CURVES
from ..named_files import find_named, names_in
from ..sim.backend import BACKENDS
from ..sim.mjcf import BalanceSettings, ContactSettings, PhysicsSettings
from ..sim.simulator import SimConfig
from .fitness import GRADED_WORST, INVALID_MODES, WORST_SCORE, FitnessSpec
from .grammars import EXTENSIONS

EXPERIMENT_DIR = DATA_DIR / "experiments"
MAX_CONFIG_BYTES = 1 << 20  # a config is a page of TOML

# bounds on what a user sizes (memory and time grow with them)
MAX_POPULATION = 100_000
MAX_GENERATIONS = 100_000
MAX_CYCLES = 1_000
MAX_SEED = 2 ** 63 - 1

_SECTIONS = ("optimise", "grammar", "ge", "sim", "fitness", "verify", "executor", "schedule")
_EPOCH_KEYS = ("first", "last", "weights", "free")


@dataclass(frozen=True)
class FitnessConfig:
    """[fitness]: the component weights (eq 8.4-8.9 + the band) and how invalid motion
    scores (`experiments.fitness`)."""

    weights: FitnessWeights = field(default_factory=FitnessWeights)
    invalid: str = "thesis"

    @property
    def worst(self) -> float:
        return GRADED_WORST if self.invalid == "graded" else WORST_SCORE


@dataclass(frozen=True)
class VerifyConfig:
    """[verify]: the final re-simulation of the best (runner.py)."""

    cycles: int = 10
    warmup_cycles: int = 2
    tolerance: float = 0.15
    candidates: int = 1


@dataclass(frozen=True)
class ExecutorConfig:
    """[executor]: where the fitness runs; results never depend on it."""

    workers: int = 1
    ray: str | None = None


@dataclass(frozen=True)
class EpochConfig:
    first: int
    last: int | None
    weights: Mapping[str, float] = field(default_factory=dict)
    free: tuple[str, ...] | None = None


@dataclass(frozen=True)
class OptimiseConfig:
    """A parsed optimisation config (module doc)."""

    name: str
    gait: str
    froude: float
    grammar: str
    seed_gait: str | None = None
    seed_in_population: bool = False
    kd: str | None = None  # spring-damper file (default: the model's)
    extensions: tuple[str, ...] = ()
    symmetry: str = "SYM"
    grammar_values: Mapping[str, Any] = field(default_factory=dict)
    free: tuple[str, ...] | None = None
    ge: EngineConfig = field(default_factory=EngineConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    fitness: FitnessConfig = field(default_factory=FitnessConfig)
    verify: VerifyConfig = field(default_factory=VerifyConfig)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    schedule: tuple[EpochConfig, ...] = ()
    description: str = ""
    thesis: str = ""
    source: str | None = None  # the file it came from (relative paths resolve against it)

    # ---- paths ---------------------------------------------------------------------------
    def grammar_path(self) -> Path:
        return resolve_grammar(self.grammar, self.source)

    def seed_path(self) -> Path | None:
        return resolve_path(self.seed_gait, self.source) if self.seed_gait else None

    def kd_path(self) -> Path | None:
        return resolve_path(self.kd, self.source) if self.kd else None

    # ---- derived parts -------------------------------------------------------------------
    def fitness_spec(self, *, cycles: int | None = None,
                     warmup: int | None = None) -> FitnessSpec:
        """What a fitness worker builds (`cycles`/`warmup`: the verification's lengths)."""
        sim = self.sim
        if cycles is not None:
            sim = replace(sim, cycles=cycles)
        if warmup is not None:
            sim = replace(sim, warmup_cycles=warmup)
        kd = self.kd_path()
        return FitnessSpec(sim=sim, weights=self.fitness.weights, invalid=self.fitness.invalid,
                           symmetry=self.symmetry, kd=None if kd is None else str(kd))

    def verify_spec(self) -> FitnessSpec:
        return self.fitness_spec(cycles=self.verify.cycles, warmup=self.verify.warmup_cycles)

    def with_ge(self, **changes: Any) -> OptimiseConfig:
        """Another GE size or seed (`--population`, `--generations`, `--seed`), validated."""
        ge = replace(self.ge, **changes)
        try:
            ge.validate()
            _bound_ge(ge)
        except ConfigError as exc:
            raise ConfigError(exc.message, file=self.source, hint=exc.hint) from None
        return replace(self, ge=ge)

    def with_profile(self, profile: str) -> OptimiseConfig:
        """Another gait profile (`--profile`), checked against the Froude number."""
        top = gait_profile(profile).limits[1]
        if self.froude > top:
            raise ConfigError(f"froude {self.froude:g} is above {top:g}, the top of gait "
                              f"profile {profile!r}", file=self.source)
        return replace(self, sim=replace(self.sim, profile=profile))

    def with_threads(self, threads: int | None) -> OptimiseConfig:
        return replace(self, sim=replace(self.sim, threads=threads))

    # ---- table form ----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The canonical table form: every key, defaults included (`parse_config` reads it
        back to an equal config)."""
        ge = self.ge.to_dict()
        ge.pop("worst_score")  # derived from [fitness] invalid
        sim = asdict(self.sim)
        for k in ("gait", "froude", "physics"):
            sim.pop(k)
        if sim["profile"] == DEFAULT_PROFILE:
            sim.pop("profile")  # so every run made before profiles keeps its key
        sim["timestep"] = self.sim.physics.timestep
        # written only when set, so every run made before they existed keeps its key
        if self.sim.physics.contact.friction != ContactSettings().friction:
            sim["friction"] = self.sim.physics.contact.friction
        if not self.sim.physics.balance.enabled:
            sim["balance"] = "off"
        if sim.get("offsets") is not None:
            sim["offsets"] = list(sim["offsets"])
        if sim["cadence"] == SimConfig().cadence:
            sim.pop("cadence")
        opt: dict[str, Any] = {
            "name": self.name, "description": self.description, "thesis": self.thesis,
            "gait": self.gait, "froude": self.froude, "grammar": self.grammar,
            "extensions": list(self.extensions), "symmetry": self.symmetry,
            "seed_in_population": self.seed_in_population}
        if self.seed_gait is not None:
            opt["seed_gait"] = self.seed_gait
        if self.kd is not None:
            opt["kd"] = self.kd
        grammar = copy.deepcopy(dict(self.grammar_values))
        if self.free is not None:
            grammar["free"] = list(self.free)
        out: dict[str, Any] = {
            "optimise": opt, "grammar": grammar, "ge": ge,
            "sim": {k: v for k, v in sim.items() if v is not None},
            "fitness": {**_weights_dict(self.fitness.weights),
                        "invalid": self.fitness.invalid},
            "verify": asdict(self.verify),
            "executor": {k: v for k, v in asdict(self.executor).items() if v is not None},
        }
        if self.schedule:
            out["schedule"] = [
                {"first": e.first, **({"last": e.last} if e.last is not None else {}),
                 "weights": dict(e.weights), **({"free": list(e.free)} if e.free is not None
                                                else {})}
                for e in self.schedule]
        return out

    def identity(self) -> dict[str, Any]:
        """What a run computes: the table form without names, descriptions, the executor
        and the thread count (none of which changes a result)."""
        data = self.to_dict()
        for k in ("name", "description", "thesis"):
            data["optimise"].pop(k)
        data.pop("executor")
        data["sim"].pop("threads", None)
        data["sim"].pop("chunk", None)
        return data

    def key(self) -> str:
        text = json.dumps(self.identity(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:10]


def _weights_dict(w: FitnessWeights) -> dict[str, Any]:
    """The weights as a config table; the flight component's keys only where it has weight,
    so every run made before it existed keeps its identity (`key`)."""
    out = asdict(w)
    if not w.flight:
        for k in ("flight", "flight_fore", "flight_hind"):
            out.pop(k)
    return out


# ---- files --------------------------------------------------------------------------------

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
        if pattern.match(line) and (section is None or current == section
                                    or current.endswith("." + section)):
            return no
    return None


def load_toml(path: str | Path) -> tuple[dict[str, Any], str]:
    path = Path(path)
    try:
        if path.is_dir():
            raise ConfigError("is a directory, not a config file", file=path)
        if path.stat().st_size > MAX_CONFIG_BYTES:
            raise ConfigError(f"config is larger than {MAX_CONFIG_BYTES >> 10} KiB", file=path)
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read config: {exc.strerror}", file=path) from None
    except UnicodeDecodeError as exc:
        line = path.read_bytes()[:exc.start].count(b"\n") + 1
        raise ConfigError("config is not UTF-8 text", file=path, line=line) from None
    return parse_user_toml(text, path, "config", ConfigError), text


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


# ---- parsing ------------------------------------------------------------------------------

Fail = Callable[..., ConfigError]


class _Table:
    """One TOML table read key by key with type and range checks; `done()` rejects the keys
    nobody took."""

    def __init__(self, data: object, section: str, fail: Fail) -> None:
        if not isinstance(data, dict):
            raise fail(f"[{section}] must be a table", section)
        self.data, self.section, self.fail = dict(data), section, fail
        self.taken: set[str] = set()

    def _bad(self, key: str, msg: str, hint: str | None = None) -> ConfigError:
        return self.fail(f"[{self.section}] `{key}` {msg}", key, self.section, hint=hint)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = None) -> Any:
        self.taken.add(key)
        return self.data.get(key, default)

    def int(self, key: str, default: int, lo: int, hi: int) -> int:
        v = self.raw(key, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self._bad(key, f"must be a whole number, not {_kind(v)}")
        if not lo <= v <= hi:
            raise self._bad(key, f"must lie in {lo}..{hi}, got {_short(v)}")
        return v

    def float(self, key: str, default: float, lo: float, hi: float, *,
              open_lo: bool = False, open_hi: bool = False) -> float:
        v = self.raw(key, default)
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self._bad(key, f"must be a number, not {_kind(v)}")
        v = float(v)
        if not math.isfinite(v):
            raise self._bad(key, f"must be finite, got {v}")
        if v < lo or v > hi or (open_lo and v == lo) or (open_hi and v == hi):
            lb, rb = "(" if open_lo else "[", ")" if open_hi else "]"
            raise self._bad(key, f"must lie in {lb}{lo:g}, {hi:g}{rb}, got {v:g}")
        return v

    def bool(self, key: str, default: bool) -> bool:
        v = self.raw(key, default)
        if not isinstance(v, bool):
            raise self._bad(key, f"must be true or false, not {_kind(v)}")
        return v

    def str(self, key: str, default: str | None, choices: Sequence[str] | None = None,
            max_len: int = 4096) -> str | None:
        v = self.raw(key, default)
        if v is None:
            return None
        if not isinstance(v, str):
            raise self._bad(key, f"must be a string, not {_kind(v)}")
        if len(v) > max_len:
            raise self._bad(key, f"is longer than {max_len} characters")
        if choices is not None and v not in choices:
            raise self._bad(key, f"must be one of {', '.join(map(repr, choices))}, got {v!r}")
        return v

    def names(self, key: str, choices: Sequence[str] | None = None) -> tuple[str, ...] | None:
        v = self.raw(key, None)
        if v is None:
            return None
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise self._bad(key, "must be a list of names")
        if choices is not None:
            bad = [x for x in v if x not in choices]
            if bad:
                raise self._bad(key, f"names unknown entries: {', '.join(bad)}",
                                hint=f"known: {', '.join(choices)}")
        return tuple(v)

    def done(self, also: Sequence[str] = ()) -> None:
        for k in self.data:
            if k not in self.taken and k not in also:
                known = sorted(self.taken | set(also))
                raise self.fail(f"unknown key {k!r} in [{self.section}]", k, self.section,
                                hint=f"known: {', '.join(known)}")


def _kind(v: object) -> str:
    return {bool: "true/false", int: "a whole number", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(v), type(v).__name__)


def _short(v: int) -> str:
    s = str(v) if abs(v) < 10 ** 30 else f"a {len(str(abs(v)))}-digit number"
    return s


def _bound_ge(ge: EngineConfig) -> None:
    if ge.population_size > MAX_POPULATION:
        raise ConfigError(f"population_size must be at most {MAX_POPULATION}")
    if ge.generations > MAX_GENERATIONS:
        raise ConfigError(f"generations must be at most {MAX_GENERATIONS}")


def parse_config(data: Mapping[str, Any], *, source: str | None = None,
                 text: str = "") -> OptimiseConfig:
    def fail(msg: str, key: str | None = None, section: str | None = None,
             hint: str | None = None) -> ConfigError:
        line = _line_of(text, key, section) if (key and text) else None
        return ConfigError(msg, file=source, line=line, hint=hint)

    if not isinstance(data, Mapping):
        raise fail("a config is a table of sections")
    for k in data:
        if k not in _SECTIONS:
            raise fail(f"unknown section [{k}]", k, hint=f"sections: {', '.join(_SECTIONS)}")

    opt = _Table(data.get("optimise", {}), "optimise", fail)
    name = opt.str("name", None, max_len=200)
    grammar = opt.str("grammar", None)
    for key, v in (("name", name), ("grammar", grammar)):
        if not v:
            raise fail(f"[optimise] needs `{key}` (a string)", key, "optimise")
    gait = opt.str("gait", "trot", choices=GAITS)
    # the profile's own limit is checked with [sim] below (thesis 4.5, horse 18.4)
    froude = opt.float("froude", 1.0, 0.0, max(gait_profile(p).limits[1] for p in PROFILES),
                       open_lo=True)
    seed_gait = opt.str("seed_gait", None)
    seed_in_population = opt.bool("seed_in_population", False)
    kd = opt.str("kd", None)
    if seed_in_population and not seed_gait:
        raise fail("`seed_in_population` needs a `seed_gait`", "seed_in_population",
                   "optimise")
    symmetry = opt.str("symmetry", "SYM")
    if symmetry != "SYM":
        raise fail("only SYM motion (12 curves) is supported by the motion grammars",
                   "symmetry", "optimise")
    extensions = opt.names("extensions", tuple(EXTENSIONS)) or ()
    description = opt.str("description", "", max_len=100_000) or ""
    thesis = opt.str("thesis", "", max_len=1000) or ""
    opt.done()

    gtab = _Table(data.get("grammar", {}), "grammar", fail)
    free = gtab.names("free", SYM_CURVES)
    grammar_values = {k: v for k, v in gtab.data.items() if k != "free"}
    for k, v in grammar_values.items():
        if isinstance(v, dict | list) or (isinstance(v, float) and not math.isfinite(v)):
            raise fail(f"[grammar] `{k}` must be a number, string or boolean", k, "grammar")

    ge = _parse_ge(data.get("ge", {}), fail)
    fitness = _parse_fitness(data.get("fitness", {}), fail, data.get("verify", {}))
    ge = replace(ge, worst_score=fitness.worst)
    sim = _parse_sim(data.get("sim", {}), fail, gait, froude)
    top = gait_profile(sim.profile).limits[1]
    if froude > top:
        raise fail(f"froude {froude:g} is above {top:g}, the top of gait profile "
                   f"{sim.profile!r}", "froude", "optimise",
                   hint='[sim] profile = "horse" reaches Fr 18.4' if sim.profile == "thesis"
                   else None)
    verify = _parse_verify(data.get("verify", {}), fail, sim.warmup_cycles, ge.population_size)
    executor = _parse_executor(data.get("executor", {}), fail)
    schedule = _parse_schedule(data.get("schedule", []), fail, ge.generations)

    return OptimiseConfig(
        name=name, gait=gait, froude=froude, grammar=grammar,  # type: ignore[arg-type]
        seed_gait=seed_gait, seed_in_population=seed_in_population, kd=kd,
        extensions=tuple(extensions), symmetry=symmetry, grammar_values=grammar_values,
        free=free, ge=ge, sim=sim, fitness=fitness, verify=verify, executor=executor,
        schedule=schedule, description=description, thesis=thesis, source=source)


def _parse_ge(data: object, fail: Fail) -> EngineConfig:
    t = _Table(data, "ge", fail)
    d = EngineConfig()
    pop = t.int("population_size", d.population_size, 2, MAX_POPULATION)
    ge = EngineConfig(
        population_size=pop,
        generations=t.int("generations", d.generations, 0, MAX_GENERATIONS),
        elite_size=t.int("elite_size", min(d.elite_size, pop - 1), 0, pop - 1),
        tournament_size=t.int("tournament_size", d.tournament_size, 1, pop),
        crossover_probability=t.float("crossover_probability", d.crossover_probability, 0, 1),
        crossover_within_used=t.bool("crossover_within_used", d.crossover_within_used),
        mutation_probability=t.float("mutation_probability", d.mutation_probability, 0, 1),
        max_wraps=t.int("max_wraps", d.max_wraps, 0, 100),
        codon_size=t.int("codon_size", d.codon_size, 2, 2 ** 31 - 1),
        initialisation=t.str("initialisation", d.initialisation,  # type: ignore[arg-type]
                             choices=("ramped", "random")),
        max_init_depth=t.int("max_init_depth", d.max_init_depth, 1, 100),
        grow_probability=t.float("grow_probability", d.grow_probability, 0, 1),
        init_tail_ratio=t.float("init_tail_ratio", d.init_tail_ratio, 0, 10),
        init_genome_length=t.int("init_genome_length", d.init_genome_length, 1, 100_000),
        seed=t.int("seed", d.seed, 0, MAX_SEED),
    )
    t.done()
    return ge


def _parse_sim(data: object, fail: Fail, gait: str, froude: float) -> SimConfig:
    t = _Table(data, "sim", fail)
    d = SimConfig()
    warmup = t.int("warmup_cycles", d.warmup_cycles, 0, 100)
    threads = t.raw("threads", None)
    if threads is not None:
        threads = t.int("threads", 1, 1, 1024)
    terrain = t.str("terrain", None)
    offsets = t.raw("offsets", None)
    if offsets is not None and not (
            isinstance(offsets, list) and len(offsets) == 4
            and all(isinstance(o, int | float) and not isinstance(o, bool) and 0 <= o < 1
                    for o in offsets)):
        raise t._bad("offsets", "must be four numbers in [0, 1) (FL FR HL HR)")
    contact = ContactSettings(friction=t.float("friction", ContactSettings().friction, 0, 10,
                                               open_lo=True))
    balance = BalanceSettings() if t.str("balance", "torques", choices=("torques", "off")) \
        == "torques" else BalanceSettings(stiffness=0.0, damping=0.0)
    sim = SimConfig(
        gait=gait, froude=froude,
        cycles=t.int("cycles", d.cycles, 1, MAX_CYCLES),
        warmup_cycles=warmup,
        ramp_cycles=t.float("ramp_cycles", d.ramp_cycles, 0, 100),
        lock_time=t.float("lock_time", d.lock_time, 0, 10),
        physics=PhysicsSettings(timestep=t.float("timestep", PhysicsSettings().timestep, 0,
                                                 0.05, open_lo=True),
                                contact=contact, balance=balance),
        backend=t.str("backend", d.backend, choices=BACKENDS),  # type: ignore[arg-type]
        threads=threads,
        chunk=t.int("chunk", d.chunk, 1, 10_000),
        terrain=terrain,
        profile=t.str("profile", d.profile, choices=PROFILES),  # type: ignore[arg-type]
        offsets=None if offsets is None else tuple(float(o) for o in offsets),
        cadence=t.float("cadence", d.cadence, 0.5, 2.0),
    )
    t.done()
    return sim


def _parse_fitness(data: object, fail: Fail, verify: object) -> FitnessConfig:
    t = _Table(data, "fitness", fail)
    d = FitnessWeights()
    tolerance = verify.get("tolerance", 0.15) if isinstance(verify, dict) else 0.15
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | float):
        tolerance = 0.15  # [verify] reports its own error
    big = 1e6
    weights = FitnessWeights(
        stride=t.float("stride", d.stride, 0, big), duty=t.float("duty", d.duty, 0, big),
        energy=t.float("energy", d.energy, 0, big),
        distance=t.float("distance", d.distance, 0, big),
        deviation=t.float("deviation", d.deviation, 0, big),
        band=t.float("band", d.band, 0, big),
        band_width=t.float("band_width", min(max(float(tolerance), 1e-6), 0.999999), 0, 1,
                           open_lo=True, open_hi=True),
        flight=t.float("flight", d.flight, 0, big),
        flight_fore=t.float("flight_fore", d.flight_fore, 0, 10, open_lo=True),
        flight_hind=t.float("flight_hind", d.flight_hind, 0, 10, open_lo=True))
    invalid = t.str("invalid", "thesis", choices=INVALID_MODES)
    t.done()
    return FitnessConfig(weights=weights, invalid=invalid)  # type: ignore[arg-type]


def _parse_verify(data: object, fail: Fail, warmup: int, population: int) -> VerifyConfig:
    t = _Table(data, "verify", fail)
    v = VerifyConfig(
        cycles=t.int("cycles", 10, 1, MAX_CYCLES),
        warmup_cycles=t.int("warmup_cycles", warmup, 0, 100),
        tolerance=t.float("tolerance", 0.15, 0, 1, open_lo=True, open_hi=True),
        candidates=t.int("candidates", 1, 1, population))
    t.done()
    return v


def _parse_executor(data: object, fail: Fail) -> ExecutorConfig:
    t = _Table(data, "executor", fail)
    e = ExecutorConfig(workers=t.int("workers", 1, 1, 1024), ray=t.str("ray", None) or None)
    t.done()
    return e


def _parse_schedule(raw: object, fail: Fail, generations: int) -> tuple[EpochConfig, ...]:
    if not isinstance(raw, list):
        raise fail("`schedule` must be an array of tables ([[schedule]])", "schedule")
    epochs = []
    weight_names = tuple(k for k in asdict(FitnessWeights())
                         if k not in ("band_width", "flight_fore", "flight_hind"))
    for k, e in enumerate(raw):
        t = _Table(e, "schedule", fail)
        if not t.has("first"):
            raise fail(f"[[schedule]] entry {k + 1} needs `first` (a generation)", "first",
                       "schedule")
        first = t.int("first", 0, 0, MAX_GENERATIONS)
        last = t.int("last", 0, 0, MAX_GENERATIONS) if t.has("last") else None
        w = t.raw("weights", {})
        if not isinstance(w, dict) or any(x not in weight_names for x in w):
            raise fail(f"[[schedule]] entry {k + 1}: `weights` keys are "
                       f"{', '.join(weight_names)}", "weights", "schedule")
        wt = _Table(w, "schedule.weights", fail)
        weights = {x: wt.float(x, 0.0, 0, 1e6) for x in w}
        free = t.names("free", SYM_CURVES)
        t.done()
        epochs.append(EpochConfig(first, last, weights, free))
    return tuple(epochs)
