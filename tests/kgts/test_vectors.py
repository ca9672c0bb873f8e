"""The shared vectors of tests/vectors/: current (regenerated in memory, compared with the
committed files), small, and reproducible from the committed library alone (what the Rust and
Godot runtimes do)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from muybridge.export.library import library_from_json
from muybridge.export.vectors import LIBRARY_FILE, VECTORS_DIR, build_vectors, frames_json
from muybridge.kgts.plan import parse_plan, run_plan
from muybridge.kgts.planting import Planter
from muybridge.kgts.runtime import Event, Kgts
from muybridge.kgts.terrain import load_terrain
from muybridge.model import DEFAULT_MODEL, load_skeleton
from tests_helpers_json import assert_json_close

# every generated vector; the hand-written reject vectors (library-reject.json) are not
FILES = sorted(p.relative_to(VECTORS_DIR).as_posix() for p in VECTORS_DIR.rglob("*.json")
               if not p.name.endswith("-reject.json"))


@pytest.fixture(scope="module")
def fresh():
    return build_vectors()


def load(name):
    return json.loads((VECTORS_DIR / name).read_text())


def test_committed_vectors_are_current(fresh):
    assert sorted(fresh) == FILES, "run tools/write_vectors.py"
    for name, text in fresh.items():
        # numbers within 1e-12: another CPU's libm may round sin/cos in the last bit
        assert_json_close(load(name), json.loads(text), name)


def test_vectors_stay_small():
    total = sum((VECTORS_DIR / n).stat().st_size for n in FILES)
    assert total < 700 * 1024


def close_frames(got, want):
    # the contract the ports meet: numbers within 1e-9, the rest exactly
    assert_json_close(got, want, "frames", rel=0.0, abs_=1e-9)


@pytest.fixture(scope="module")
def library():
    return library_from_json(load(LIBRARY_FILE))


def test_replay_from_the_committed_library_the_way_a_port_does(library):
    for name in FILES:
        doc = load(name)
        if doc.get("kind") == "plan":
            plan = parse_plan("\n".join(
                f'[[step]]\ngait = "{s["gait"]}"\nfroude = {s["froude"]!r}\n'
                f'cycles = {s["cycles"]}' for s in doc["input"]["plan"]))
            kgts, _, end = run_plan(library, plan)
            assert end == doc["expected"]["end_sigma"]
        elif doc.get("kind") == "events":
            i = doc["input"]
            s = i["settings"]
            settings = library.settings.with_(**s)
            events = [Event(e["time"], e["type"], e.get("froude"), e.get("gait"), e.get("steer"))
                      for e in i["events"]]
            kgts = Kgts(library, i["froude"], settings=settings, events=events)
        else:
            continue
        times = np.array(doc["input"]["sample_times"])
        # the planted poses too (the skeleton the library was written from: the default model)
        terrain = (load_terrain(VECTORS_DIR / doc["input"]["terrain"])
                   if "terrain" in doc["input"] else None)
        planted = Planter(kgts, load_skeleton(DEFAULT_MODEL), library.settings.planting,
                          terrain)
        frames = frames_json(kgts.sample(times), planted.pose(times))
        close_frames(frames, doc["expected"]["frames"])
        assert_json_close(json.loads(json.dumps([c.to_dict() for c in kgts.changes])),
                          doc["expected"]["changes"], "changes", rel=0.0, abs_=1e-9)


def test_plan_vector_holds_table_10_3():
    doc = load("kgts-plan-table-10-2.json")
    stages = {(t["from"], t["to"]): [t["stages"][x] for x in ("FL", "HL", "HR", "FR")]
              for t in doc["expected"]["transitions"]}
    assert stages[("trot", "canter")] == [100, 125, 144, 131]
    assert stages[("gallop", "canter")] == [100, 130, 90, 70]


def test_event_vectors_cover_every_kind_of_change():
    kinds = set()
    for name in FILES:
        doc = load(name)
        if doc.get("kind") == "events":
            kinds |= {c["kind"] for c in doc["expected"]["changes"]}
            kinds |= {e["type"] for e in doc["input"]["events"]}
    assert {"transition", "froude", "ignored", "press", "select", "slider"} <= kinds
