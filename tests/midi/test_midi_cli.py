"""`muybridge midi script|replay|record`: sessions the game replays (`--midi S.mid`)."""

from __future__ import annotations

import json

import mido
import pytest

from muybridge import REPO_ROOT
from muybridge.cli import main
from muybridge.export.library import read_library
from muybridge.kgts.plan import THESIS_PLAN
from muybridge.kgts.runtime import Event, Kgts
from muybridge.midi.mapfile import read_map, slider_froude
from muybridge.midi.session import read_session

LIBRARY = REPO_ROOT / "godot_project" / "data" / "horse.gaits.json"


def _messages(path):
    """(absolute tick, message) of the file's single track."""
    mf = mido.MidiFile(path)
    tick, out = 0, []
    for msg in mf.tracks[0]:
        tick += msg.time
        out.append((tick, msg))
    return mf, out


def test_script_from_events_writes_ticks_and_values(tmp_path, capsys):
    script = tmp_path / "s.json"
    script.write_text(json.dumps({"events": [
        {"time": 0.5, "control": "froude", "froude": 2.0},
        {"time": 1.25, "cc": 7, "value": 99, "channel": 3},
        {"time": 2.0, "control": "transition"},
    ], "end": 4.0}))
    out = tmp_path / "s.mid"
    assert main(["midi", "script", str(script), "--out", str(out)]) == 0
    mf, msgs = _messages(out)
    assert mf.type == 0 and mf.ticks_per_beat == 960
    cc = [(t, m.control, m.value, m.channel) for t, m in msgs if m.type == "control_change"]
    # 120 bpm, 960 ticks/beat: 1920 ticks per second. Froude 2.0 on the automatic slider
    # (0.1..4.5, 127 steps in sqrt(Fr)): (sqrt 2 - sqrt 0.1) / (sqrt 4.5 - sqrt 0.1) * 127
    # = 77.25 -> 77. Transition is CC 45 (PLAY).
    assert cc == [(960, 2, 77, 0), (2400, 7, 99, 3), (3840, 45, 127, 0), (3936, 45, 0, 0)]
    assert msgs[-1][1].type == "end_of_track" and msgs[-1][0] == 4 * 1920
    events, length = read_session(out)
    assert length == pytest.approx(4.0)
    assert [round(e.time, 6) for e in events] == [0.5, 1.25, 2.0, 2.05]


def test_steer_knob_events_script_and_replay_as_steer_events(tmp_path, capsys):
    """A `steer` event in a script becomes the steer knob's CC (knob 1, CC 14: value 64 - 63
    steer), which the reference replays as a steer Event (the game's rule)."""
    from muybridge.midi.session import kgts_events

    script = tmp_path / "turn.json"
    script.write_text(json.dumps({"events": [
        {"time": 0.55, "control": "steer", "steer": 1.0},
        {"time": 1.05, "control": "steer", "steer": -0.5},
        {"time": 1.55, "control": "steer", "steer": 0},
    ], "end": 2.0}))
    out = tmp_path / "turn.mid"
    assert main(["midi", "script", str(script), "--out", str(out)]) == 0
    _, msgs = _messages(out)
    assert [(m.control, m.value) for _, m in msgs if m.type == "control_change"] == \
        [(14, 1), (14, 96), (14, 64)]
    events = kgts_events(read_session(out)[0], read_map(), read_library(LIBRARY))
    assert [(e.kind, round(e.steer, 4)) for e in events] == \
        [("steer", 1.0), ("steer", round(-32 / 63, 4)), ("steer", 0.0)]
    script.write_text('[{"time": 0.1, "control": "steer", "steer": 2}]')
    assert main(["midi", "script", str(script), "--out", str(out)]) == 2
    assert "steer must be a number in [-1, 1]" in capsys.readouterr().err


def test_script_from_the_thesis_plan_replays_its_gait_sequence(tmp_path, capsys):
    out = tmp_path / "plan.mid"
    assert main(["midi", "script", str(THESIS_PLAN), "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    values = [e["value"] for e in report["events"]]
    # (sqrt Fr - sqrt 0.1) / (sqrt 4.5 - sqrt 0.1) * 127 rounded (48.11, 77.25, 99.61, 118.46),
    # for Table 10.2's Froude numbers 1 2 3 4 3 2 1
    assert values == [48, 77, 100, 118, 100, 77, 48]
    # Replayed through the reference KGTS as the game does (automatic mode checking the slider
    # at every cycle start), the session changes gait at the plan's flag cycles
    # (docs/kgts-runtime.md §8: 3, 8, 13, 19, 24, 29), in the plan's order.
    lib = read_library(LIBRARY)
    m = read_map()
    lo, hi = lib.settings.froude_min, lib.settings.froude_max
    events, length = read_session(out)
    first = slider_froude(events[0].value, lo, hi)
    kgts = Kgts(lib, first, events=[Event(e.time, "froude", froude=slider_froude(e.value, lo, hi))
                                    for e in events if e.number == m.binding("froude").number])
    kgts.advance_to(length)
    transitions = [(c.cycle, c.target[0]) for c in kgts.changes if c.kind == "transition"]
    assert transitions == [(3, "trot"), (8, "canter"), (13, "gallop"), (19, "canter"),
                           (24, "trot"), (29, "walk")]


def test_a_horse_profile_plan_scripts_over_the_horse_librarys_range(tmp_path, capsys):
    """Without --library, a plan that names the horse profile gets the horse library's slider
    range (0.1-18.4): its Fr 10 gallop is slider value (sqrt 10 - sqrt 0.1) / (sqrt 18.4 -
    sqrt 0.1) * 127 = 90.97 -> 91 (the thesis range would clamp it to 4.5)."""
    from muybridge import REPO_ROOT

    out = tmp_path / "horse.mid"
    plan = REPO_ROOT / "data" / "plans" / "horse_profile.toml"
    assert main(["midi", "script", str(plan), "--out", str(out), "--json"]) == 0
    values = [e["value"] for e in json.loads(capsys.readouterr().out)["events"]]
    assert values[3] == 91


def test_bad_event_names_file_and_line(tmp_path, capsys):
    script = tmp_path / "bad.json"
    script.write_text('[\n  {"time": 0.1, "cc": 2, "value": 10},\n'
                      '  {"time": -1, "cc": 2, "value": 3}\n]\n')
    assert main(["midi", "script", str(script), "--out", str(tmp_path / "x.mid")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{script}:3: event 2: time must be seconds >= 0")
    assert "\n" not in err
    script.write_text('{"events": [\n  {"time": 0.1,\n   "control": "walk_slider", "value": 1}]}')
    assert main(["midi", "script", str(script), "--out", str(tmp_path / "x.mid")]) == 2
    assert capsys.readouterr().err.startswith(f"{script}:2: event 1: needs cc or a control")


def test_bad_map_names_file_and_line(tmp_path, capsys):
    bad = tmp_path / "map.json"
    bad.write_text('{"format": "muybridge-midi-map", "format_version": 1, "controls": {\n'
                   '  "froude": {"type": "cc", "channel": null, "number": 2},\n'
                   '  "transition": {"type": "cc", "channel": 16, "number": 45}\n}}\n')
    script = tmp_path / "s.json"
    script.write_text("[]")
    assert main(["midi", "script", str(script), "--out", str(tmp_path / "x.mid"),
                 "--map", str(bad)]) == 2
    assert capsys.readouterr().err.startswith(
        f"{bad}:3: transition: channel must be 0-15 or null, got 16")


def test_replay_without_a_port_lists_and_sends_nothing(tmp_path, capsys):
    script = tmp_path / "s.json"
    script.write_text('[{"time": 0.25, "control": "select_trot"}]')
    out = tmp_path / "s.mid"
    assert main(["midi", "script", str(script), "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["midi", "replay", str(out)]) == 0
    text = capsys.readouterr().out
    assert "No --port given, so nothing was sent" in text
    assert "#25  = 127 select_trot" in text  # nanoKONTROL: the button above slider 4


def test_record_needs_a_port_and_says_why(tmp_path, capsys):
    assert main(["midi", "record", "--out", str(tmp_path / "r.mid")]) == 2
    err = capsys.readouterr().err
    # either there is no MIDI system here (CI) or there is one and no --port was given
    assert ("no MIDI system on this machine" in err) or ("no --port given" in err)
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "r.mid").exists()


def test_not_a_midi_file_is_an_error(tmp_path, capsys):
    bad = tmp_path / "bad.mid"
    bad.write_bytes(b"RIFF....")
    assert main(["midi", "replay", str(bad)]) == 2
    assert capsys.readouterr().err.startswith(f"{bad}: not a readable Standard MIDI File")
