"""The shared test vectors of tests/vectors/ (Python writes them; the Rust and Godot runtimes
read them and must reproduce every number within 1e-9). Format: tests/vectors/README.md.

`build_vectors()` makes every file's content in memory; `write_vectors()` writes them
(tools/write_vectors.py); tests/kgts/test_vectors.py fails when the committed files are stale.
The vectors' library is self-contained: every gait uses the trot seed, and the trot and canter
carry the example adjusters of tests/vectors/inputs/ (so the adjuster path is exercised),
whatever data/gaits/ holds.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import REPO_ROOT
from ..fileio import write_text_atomic
from ..kgts.build import SEED_MOTION, build_kgts_data
from ..kgts.data import GAIT_ORDER, LIMBS, KgtsData
from ..kgts.plan import parse_plan, run_plan
from ..kgts.planting import PlantedFrames, Planter
from ..kgts.runtime import Event, Frames, Kgts
from ..kgts.stages import transition_stages
from ..kgts.terrain import Terrain, hills
from ..kgts.transition import transition_curves
from ..model import DEFAULT_MODEL, load_skeleton
from ..motion.slots import SLOTS, slot_curves
from .library import library_to_json, validate_library

VECTORS_DIR = REPO_ROOT / "tests" / "vectors"
INPUTS_DIR = VECTORS_DIR / "inputs"
LIBRARY_FILE = "gait-library.json"
FORMAT = "muybridge-kgts-vectors"
FORMAT_VERSION = 1
THESIS_PLAN_TOML = REPO_ROOT / "data" / "plans" / "table_10_2.toml"

#: event scenarios: name -> (settings overrides, initial Froude, events, sample times)
SCENARIOS: dict[str, dict[str, Any]] = {
    "automatic-cycle-start": {
        "description": "automatic mode, slider checked at every cycle start: a walk->trot "
                       "transition, a within-gait Froude change (adjusters re-applied), a "
                       "non-adjacent request (trot->gallop, ignored, logged once), "
                       "trot->canter, and a slider change during a transition (waits)",
        "settings": {"mode": "automatic", "auto_check": "cycle_start"},
        "froude": 1.2,
        "events": [
            {"time": 1.3, "type": "froude", "froude": 1.9},
            {"time": 4.6, "type": "froude", "froude": 2.3},
            {"time": 7.1, "type": "froude", "froude": 4.2},
            {"time": 8.9, "type": "froude", "froude": 2.9},
            {"time": 9.6, "type": "froude", "froude": 3.4},
        ],
        "end": 13.0,
    },
    "steering": {
        "description": "steering (kgts/path.py): a full left turn at a trot (the path's "
                       "curvature ramps to the speed's tightest turn, the trunk leans, the "
                       "stance limbs abduct), a trot->canter transition while turning, a "
                       "half right turn, straight on again; planted poses on the bent path",
        "settings": {"mode": "automatic", "auto_check": "cycle_start"},
        "froude": 2.0,
        "events": [
            {"time": 1.0, "type": "steer", "steer": 1.0},
            {"time": 3.3, "type": "froude", "froude": 3.1},
            {"time": 5.05, "type": "steer", "steer": -0.5},
            {"time": 8.0, "type": "steer", "steer": 0.0},
        ],
        "end": 10.0,
    },
    "terrain": {
        "description": "open ground (kgts/terrain.py): the steering run's turns and a "
                       "trot->canter transition over periodic hills (inputs/"
                       "hills.terrain.json, grades up to ~12 %), walking off the grid's edge "
                       "into its next tile; plants on the terrain, the trunk following it",
        "settings": {"mode": "automatic", "auto_check": "cycle_start"},
        "froude": 2.0,
        "terrain": "hills.terrain.json",
        "events": [
            {"time": 1.0, "type": "steer", "steer": 0.7},
            {"time": 3.3, "type": "froude", "froude": 3.1},
            {"time": 5.05, "type": "steer", "steer": -0.5},
            {"time": 8.0, "type": "steer", "steer": 0.0},
        ],
        "end": 10.0,
    },
    "automatic-button": {
        "description": "automatic mode checking only on the Transition button: slider moves "
                       "without a press change nothing; a press during a transition waits "
                       "for it to finish; the latest press wins",
        "settings": {"mode": "automatic", "auto_check": "button"},
        "froude": 2.0,
        "events": [
            {"time": 0.4, "type": "froude", "froude": 3.0},
            {"time": 2.2, "type": "press"},
            {"time": 2.5, "type": "froude", "froude": 3.9},
            {"time": 2.6, "type": "press"},
            {"time": 5.0, "type": "froude", "froude": 1.0},
            {"time": 6.0, "type": "froude", "froude": 2.2},
            {"time": 6.05, "type": "press"},
        ],
        "end": 10.0,
    },
    "manual": {
        "description": "manual mode (§10.3.2): select an adjacent gait, set its slider, press "
                       "Transition; a non-adjacent selection is ignored; a slider outside its "
                       "gait's range is clamped; a within-gait change via the current gait's "
                       "slider; stride frequency by eq 4.4",
        "settings": {"mode": "manual", "stride_frequency": "eq_4_4"},
        "froude": 1.05,
        "events": [
            {"time": 0.5, "type": "select", "gait": "trot"},
            {"time": 0.6, "type": "slider", "gait": "trot", "froude": 1.8},
            {"time": 1.0, "type": "press"},
            {"time": 4.0, "type": "select", "gait": "gallop"},
            {"time": 4.1, "type": "slider", "gait": "gallop", "froude": 4.0},
            {"time": 4.2, "type": "press"},
            {"time": 5.5, "type": "select", "gait": "trot"},
            {"time": 5.6, "type": "slider", "gait": "trot", "froude": 2.45},
            {"time": 5.7, "type": "press"},
            {"time": 7.0, "type": "select", "gait": "canter"},
            {"time": 7.1, "type": "slider", "gait": "canter", "froude": 9.0},
            {"time": 7.2, "type": "press"},
        ],
        "end": 11.0,
    },
}

#: adjuster evaluation grid
ADJ_T = (0.0, 0.13, 0.5, 0.77, 0.999)
ADJ_FR = (0.5, 2.0, 3.7)
#: transition curve cases: (gait A, Fr A, gait B, Fr B)
CURVE_CASES = (("walk", 1.2, "trot", 1.9), ("trot", 2.3, "canter", 2.9),
               ("canter", 3.4, "gallop", 4.0), ("canter", 3.0, "trot", 2.0))
CURVE_U = (0.0, 0.005, 0.1, 0.25, 0.333, 0.5, 0.61, 0.75, 0.9, 0.995, 1.0)
#: the terrain scenario's hills: small (25 x 25 points) so the file stays a few KiB
VECTOR_HILLS = {"seed": 3, "size": 48.0, "cell": 2.0, "grade": 0.12, "waves": 5,
                "flat_start": 3.0}
KIN_FROUDE = (0.05, 0.1, 0.37, 1.0, 1.5, 1.505, 1.51, 1.9, 2.5, 2.77, 3.5, 4.0, 4.5, 4.7)


def vector_library() -> tuple[KgtsData, Any]:
    """The vectors' `KgtsData` and skeleton (module doc)."""
    sk = load_skeleton(DEFAULT_MODEL)
    adjusters: dict[str, Path | None] = {g: None for g in GAIT_ORDER}
    adjusters["trot"] = INPUTS_DIR / "trot.adjuster.gait"
    adjusters["canter"] = INPUTS_DIR / "canter.adjuster.gait"
    data = build_kgts_data(skeleton=sk, motion_files={g: SEED_MOTION for g in GAIT_ORDER},
                           adjuster_files=adjusters, gaits_dir=INPUTS_DIR / "none")
    return data, sk


def _sample_times(end: float, kgts: Kgts) -> list[float]:
    """Every 0.5 s, plus a point just into each change's ramp and one a few stages into each
    limb's switch (its transition cycle or its re-adjusted cycle)."""
    times = {0.5 * i for i in range(int(end / 0.5) + 1)}
    for c in kgts.changes:
        if c.kind == "ignored":
            continue
        times.add(c.time + 1e-3)
        for sig in c.starts.values():
            t = kgts.time_of(sig + 7.25)
            if t < end:
                times.add(t)
    return sorted(t for t in times if t <= end)


def frames_json(frames: Frames, planted: PlantedFrames | None = None) -> list[dict[str, Any]]:
    """Frame records; with `planted`, each carries the planted pose too: {root [9 rotation
    (row-major) + 3 origin], q [n_dof] (radians), plants [[x, y, z] x 4], heave, pitch, roll,
    tuck}."""
    out = []
    for i in range(len(frames)):
        r = frames.record(i)
        extra: dict[str, Any] = {}
        if planted is not None:
            R = planted.root[i]
            extra["planted"] = {
                "root": [float(R[a, b]) for a in range(3) for b in range(3)]
                + [float(R[a, 3]) for a in range(3)],
                "q": [float(v) for v in planted.q[i]],
                "plants": [[float(v) for v in planted.plants[i, k]] for k in range(4)],
                "heave": float(planted.heave[i]), "pitch": float(planted.pitch[i]),
                "roll": float(planted.roll[i]), "tuck": float(planted.tuck[i])}
        out.append({
            "time": r["time"], "sigma": r["sigma"], "gait": r["gait"], "froude": r["froude"],
            "velocity": r["velocity"], "stride_frequency": r["stride_frequency"],
            "root_x": r["root_x"], "transition": r["transition"],
            "limbs": {limb: [r["limbs"][limb][k] for k in ("mode", "gait", "froude", "phase",
                                                          "stage", "stages", "contact")]
                      for limb in LIMBS},
            "angles": [float(frames.angles[i, s]) for s in range(len(SLOTS))],
            **extra,
        })
    return out


def _with_settings(data: KgtsData, overrides: dict[str, Any]) -> KgtsData:
    return KgtsData(data.gaits, data.hip_height, data.gravity, data.settings.with_(**overrides),
                    data.provenance)


def _plan_vector(data: KgtsData) -> dict[str, Any]:
    text = THESIS_PLAN_TOML.read_text(encoding="utf-8")
    plan = parse_plan(text, file=THESIS_PLAN_TOML)
    kgts, _, end_sigma = run_plan(data, plan)
    end = kgts.time_of(end_sigma)
    times = _sample_times(end, kgts)
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "kind": "plan",
        "description": "the thesis plan (Table 10.2) with the library's settings; expected "
                       "transition stages are Table 10.3",
        "input": {"library": LIBRARY_FILE, "plan": plan.to_dict()["steps"],
                  "sample_times": times},
        "expected": {
            "end_sigma": end_sigma, "end_time": end,
            "transitions": [{"from": c.source[0], "to": c.target[0], "cycle": c.cycle,
                             "stages": c.stages} for c in kgts.changes
                            if c.kind == "transition"],
            "changes": [c.to_dict() for c in kgts.changes],
            "frames": frames_json(kgts.sample(times), _planted(data, kgts, times)),
        },
    }


def _planted(data: KgtsData, kgts: Kgts, times: list[float],
             ground: Terrain | None = None) -> PlantedFrames:
    sk = load_skeleton(DEFAULT_MODEL)
    return Planter(kgts, sk, data.settings.planting, ground).pose(np.array(times))


def _scenario_vector(data: KgtsData, name: str, spec: dict[str, Any]) -> dict[str, Any]:
    d = _with_settings(data, spec["settings"])
    events = [Event(e["time"], e["type"], e.get("froude"), e.get("gait"), e.get("steer"))
              for e in spec["events"]]
    kgts = Kgts(d, spec["froude"], events=events)
    kgts.advance_to(spec["end"])
    times = _sample_times(spec["end"], kgts)
    frames = kgts.sample(times)
    terrain = hills(**VECTOR_HILLS) if "terrain" in spec else None
    doc = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "kind": "events",
        "description": spec["description"],
        "input": {"library": LIBRARY_FILE, "settings": d.settings.to_dict(),
                  "froude": spec["froude"], "events": [e.to_dict() for e in events],
                  "sample_times": times},
        "expected": {"changes": [c.to_dict() for c in kgts.changes],
                     "frames": frames_json(frames, _planted(d, kgts, times, terrain))},
    }
    if "terrain" in spec:
        doc["input"]["terrain"] = "inputs/" + spec["terrain"]
    return doc


def _adjuster_vector(data: KgtsData) -> dict[str, Any]:
    t = np.array(ADJ_T)
    cases = []
    for g in data.gaits.values():
        motion = g.adjusted
        grid = [[motion.evaluate(t, np.full(t.shape, fr))[j].tolist() for j in range(len(t))]
                for fr in ADJ_FR]
        adj = []
        if g.adjuster is not None:

            curves = slot_curves(g.adjuster)
            adj = [[[float(c.evaluate(np.array(tv), np.array(fr))) for c in curves]
                    for tv in ADJ_T] for fr in ADJ_FR]
        cases.append({"gait": g.name, "adjuster": adj, "adjusted": grid})
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "kind": "curves",
        "description": "adjuster ASTs (adjuster) and adjusted curves (gait + adjuster) of "
                       "every gait of the library, per [Fr][t][slot], slots in SLOTS order",
        "input": {"library": LIBRARY_FILE, "t": list(ADJ_T), "froude": list(ADJ_FR),
                  "slots": list(SLOTS)},
        "expected": {"gaits": cases},
    }


def _transition_vector(data: KgtsData) -> dict[str, Any]:

    u = np.array(CURVE_U)
    cases = []
    for ga, fa, gb, fb in CURVE_CASES:
        ma, mb = data.gait(ga).adjusted, data.gait(gb).adjusted
        curves = transition_curves(lambda t, m=ma, f=fa: m.evaluate(t, np.full(t.shape, f)),
                                   lambda t, m=mb, f=fb: m.evaluate(t, np.full(t.shape, f)),
                                   data.settings.transition_samples)
        cases.append({"from": {"gait": ga, "froude": fa}, "to": {"gait": gb, "froude": fb},
                      "curves": [{"slot": s, "piecewise": c.to_text(),
                                  "values": c.evaluate(u).tolist()}
                                 for s, c in zip(SLOTS, curves, strict=True)]})
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "kind": "transition_curves",
        "description": "transitional curves (docs/kgts-runtime.md, transition.py) per slot, "
                       "as piecewise text (shortest round-trip numbers) and evaluated at u",
        "input": {"library": LIBRARY_FILE, "samples": data.settings.transition_samples,
                  "u": list(CURVE_U)},
        "expected": {"cases": cases},
    }


def _tables_vector(data: KgtsData) -> dict[str, Any]:
    stage_cases = [(0, 0), (80, 10), (80, 50), (50, 60), (75, 55), (25, 6), (50, 49),
                   (6, 50), (10, 80), (49, 80), (0, 50), (50, 0), (25, 75), (75, 25),
                   (12.5, 70.25), (99, 1), (1, 99)]
    rows = []
    for fr in KIN_FROUDE:
        gait = data.gait_for_froude(fr)
        rows.append({"froude": fr, "gait": gait, "velocity": data.velocity(fr),
                     "stride_length": data.gait(gait).kinematics.stride_length_at(fr),
                     "stride_frequency_no_slip": data.stride_frequency(gait, fr),
                     "stride_frequency_eq_4_4": _with_settings(
                         data, {"stride_frequency": "eq_4_4"}).stride_frequency(gait, fr),
                     "duty": {limb: data.gait(gait).duty(limb, fr) for limb in LIMBS},
                     "slider_automatic": data.clamp_slider(None, fr),
                     "slider_gait": {g: data.clamp_slider(g, fr) for g in data.order}})
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "kind": "tables",
        "description": "Table 10.1 stages (current, target in percent), and per Froude "
                       "number: gait (Table 4.1), velocity (eq 4.2), tabulated stride length "
                       "and both stride frequency rules, duty factors (Table 4.2), slider "
                       "clamping",
        "input": {"library": LIBRARY_FILE},
        "expected": {
            "stages": [{"current": a, "target": b, "stages": transition_stages(a, b)}
                       for a, b in stage_cases],
            "froude": rows,
        },
    }


def build_vectors() -> dict[str, str]:
    """file name -> content of every vector file."""

    data, sk = vector_library()
    lib = library_to_json(data, sk)
    validate_library(lib)
    files: dict[str, Any] = {LIBRARY_FILE: lib,
                             "kgts-plan-table-10-2.json": _plan_vector(data),
                             "adjusters.json": _adjuster_vector(data),
                             "transition-curves.json": _transition_vector(data),
                             "tables.json": _tables_vector(data)}
    for name, spec in SCENARIOS.items():
        files[f"kgts-{name}.json"] = _scenario_vector(data, name, spec)
        if "terrain" in spec:
            files["inputs/" + spec["terrain"]] = hills(**VECTOR_HILLS).to_json()
    return {name: _dumps(doc) for name, doc in files.items()}


def _dumps(doc: Any) -> str:
    def clean(o: Any) -> Any:
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, list | tuple):
            return [clean(v) for v in o]
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, float) and not math.isfinite(o):
            raise ValueError("vectors must be finite")
        return o

    return json.dumps(clean(doc), separators=(",", ":"), allow_nan=False) + "\n"


def write_vectors(directory: Path = VECTORS_DIR) -> list[Path]:
    out = []
    for name, text in build_vectors().items():
        out.append(write_text_atomic(directory / name, text))
    return out
