"""Controller sessions as Standard MIDI Files: what `muybridge midi record` writes, what the
game replays (`--midi SESSION.mid`, through the same input path as a live controller) and what
`muybridge midi script` makes without hardware.

A session is a format-0 file at 120 bpm, 960 ticks per beat (0.52 ms resolution); only channel
messages matter to the game (control change, note on/off); the end-of-track time is the
session's length. Times here are seconds from the session start.

`muybridge midi script` input:
- a KGTS plan (TOML, Table 10.2 format; or its JSON twin `{"steps": [...]}`): the automatic
  mode's Froude slider (`froude` in the map) moves to each step's Froude number half a cycle
  before the cycle start at which the reference KGTS flags it, so that the game, checking the
  slider at every cycle start, changes at the same cycles. The cycle times come from the
  reference KGTS (`muybridge.kgts`) run on the 7-bit slider values the file can carry.
- a JSON list of events, `[{...}, ...]` or `{"events": [...], "end": SECONDS}`, each with
  `time` (s) and one of: `cc` + `value` (+ `channel`, default 0) raw; `control` (a map name) +
  `value` (0-127); `control` + `froude` (a slider, converted by the map's rule); `control`
  alone for a button (a press: 127, and 0 after 50 ms); `control` "steer" + `steer`
  (-1 full right .. 1 full left) for the heading knob.
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import MuybridgeError
from ..kgts.plan import Plan, PlanStep, run_plan
from ..kgts.runtime import Event, Kgts
from .mapfile import (
    BUTTONS,
    CONTROLS,
    DEFAULT_MAP,
    KNOBS,
    SLIDERS,
    MidiMap,
    knob_steer,
    read_map,
    slider_froude,
    slider_value,
    steer_value,
)

TICKS_PER_BEAT = 960
TEMPO = 500_000  # microseconds per beat (120 bpm)
PRESS_S = 0.05  # a scripted button press lasts this long


class MidiSessionError(MuybridgeError):
    """A bad session file or session script."""


@dataclass(frozen=True, slots=True)
class SessionEvent:
    time: float  # s from the session start
    kind: str  # "cc" | "note_on" | "note_off"
    number: int  # controller or note number
    value: int  # controller value or velocity
    channel: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {"time": self.time, "kind": self.kind, "channel": self.channel,
                "number": self.number, "value": self.value}


def _ticks(seconds: float) -> int:
    return round(seconds * 1e6 / TEMPO * TICKS_PER_BEAT)


def session_bytes(events: list[SessionEvent], end: float | None = None) -> bytes:
    """A format-0 Standard MIDI File of `events` (sorted by time, stable); the track ends at
    `end` (default: the last event)."""
    import mido

    ordered = sorted(events, key=lambda e: e.time)
    last = ordered[-1].time if ordered else 0.0
    end = last if end is None else max(end, last)
    track = mido.MidiTrack()
    track.append(mido.MetaMessage("set_tempo", tempo=TEMPO, time=0))
    now = 0
    for e in ordered:
        tick = _ticks(e.time)  # absolute ticks, so rounding never accumulates
        delta, now = tick - now, tick
        if e.kind == "cc":
            msg = mido.Message("control_change", channel=e.channel, control=e.number,
                               value=e.value, time=delta)
        else:
            msg = mido.Message(e.kind, channel=e.channel, note=e.number, velocity=e.value,
                               time=delta)
        track.append(msg)
    track.append(mido.MetaMessage("end_of_track", time=_ticks(end) - now))
    mf = mido.MidiFile(type=0, ticks_per_beat=TICKS_PER_BEAT)
    mf.tracks.append(track)
    buf = io.BytesIO()
    mf.save(file=buf)
    return buf.getvalue()


def read_session(path: str | Path) -> tuple[list[SessionEvent], float]:
    """The channel messages of a MIDI file (any format, tempo map applied) and its length."""
    import mido

    path = Path(path)
    try:
        mf = mido.MidiFile(path)
    except FileNotFoundError:
        raise MidiSessionError("MIDI session not found", file=path) from None
    except (OSError, EOFError, ValueError, KeyError, IndexError) as exc:
        raise MidiSessionError(f"not a readable Standard MIDI File: {exc}", file=path) from None
    events: list[SessionEvent] = []
    t = 0.0
    for msg in mf:  # merged tracks, times in seconds
        t += msg.time
        if msg.type == "control_change":
            events.append(SessionEvent(t, "cc", msg.control, msg.value, msg.channel))
        elif msg.type in ("note_on", "note_off"):
            events.append(SessionEvent(t, msg.type, msg.note, msg.velocity, msg.channel))
    return events, t


def kgts_events(events: list[SessionEvent], midi_map: MidiMap, library: Any) -> list[Event]:
    """The reference KGTS's inputs for a session, by the game's rule (`midi_map.gd`
    interpret, `input_router.gd`): the first control bound to a message takes it; a slider's
    7-bit value sets its Froude number (`slider_froude`); a button acts when pressed (a value
    >= 64 after one below, or every message for press "any"). The `mode` button cannot be
    replayed: the reference runs in one mode (`kgts run --mode`)."""
    last: dict[str, int] = {}
    out: list[Event] = []
    for e in events:
        kind = "cc" if e.kind == "cc" else "note"
        value = 0 if e.kind == "note_off" else e.value
        name = next((n for n, b in midi_map.controls.items() if b.type == kind
                     and b.number == e.number and (b.channel is None or b.channel == e.channel)),
                    None)
        if name is None:
            continue
        before, last[name] = last.get(name, 0), value
        if name in KNOBS:
            out.append(Event(e.time, "steer", steer=knob_steer(value)))
        elif name in SLIDERS:
            fr = slider_froude(value, *_slider_range(library, name))
            out.append(Event(e.time, "froude", froude=fr) if name == "froude" else
                       Event(e.time, "slider", froude=fr, gait=name.removeprefix("slider_")))
        elif midi_map.controls[name].press == "any" or (value >= 64 and before < 64):
            if name == "mode":
                raise MidiSessionError(f"the session toggles the mode at {e.time:.3f} s: the "
                                       "reference KGTS runs in one mode",
                                       hint="script the session in one mode and pass --mode")
            out.append(Event(e.time, "press") if name == "transition" else
                       Event(e.time, "select", gait=name.removeprefix("select_")))
    return out


def session_kgts(library: Any, session: str | Path, *, midi_map: str | Path | None = None,
                 froude: float = 1.0, mode: str | None = None, auto_check: str | None = None,
                 tail: float = 1.0) -> tuple[Kgts, float]:
    """The reference KGTS replaying a controller session as the game does (from `froude`,
    in one `mode`, `tail` seconds past the session's end), advanced to that end, and the end
    time: what `kgts run --session` traces and `export usd|gltf --session` bakes."""
    events, length = read_session(session)
    m = read_map(midi_map or DEFAULT_MAP)
    over = {k: v for k, v in (("mode", mode), ("auto_check", auto_check)) if v}
    settings = library.settings.with_(**over) if over else library.settings
    kgts = Kgts(library, froude, settings=settings, events=kgts_events(events, m, library))
    end = length + max(0.0, tail)
    kgts.advance_to(end)
    return kgts, end


def _binding_events(midi_map: MidiMap, control: str, time: float, value: int
                    ) -> list[SessionEvent]:
    b = midi_map.binding(control)
    ch = b.channel or 0
    if b.type == "cc":
        return [SessionEvent(time, "cc", b.number, value, ch)]
    return [SessionEvent(time, "note_on" if value > 0 else "note_off", b.number, value, ch)]


def _press(midi_map: MidiMap, control: str, time: float) -> list[SessionEvent]:
    return (_binding_events(midi_map, control, time, 127)
            + _binding_events(midi_map, control, time + PRESS_S, 0))


def _slider_range(library: Any, control: str) -> tuple[float, float]:
    if control == "froude":
        return library.settings.froude_min, library.settings.froude_max
    return tuple(library.gait(control.removeprefix("slider_")).slider)  # type: ignore[return-value]


def _element_lines(text: str) -> list[int]:
    """Line numbers where each element of the event array starts (the document's top-level
    array, or the array under "events"), for error messages."""
    lines, depth, line, i, target = [], 0, 1, 0, None
    in_str = False
    while i < len(text):
        ch = text[i]
        if in_str:
            if ch == "\\":
                i += 1
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
            if target is None and text.startswith('"events"', i):
                target = depth + 1  # the array is one level below the object holding it
        elif ch in "[{":
            depth += 1
            if ch == "{" and depth == (target or 1) + 1 and (target is not None
                                                              or text.lstrip()[0] == "["):
                lines.append(line)
        elif ch in "]}":
            depth -= 1
        if ch == "\n":
            line += 1
        i += 1
    return lines


def events_from_json(path: str | Path, midi_map: MidiMap, library: Any
                     ) -> tuple[list[SessionEvent], float | None]:
    """Events of a JSON session script (module doc) and its `end` (None: the last event)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
        doc = json.loads(text)
    except FileNotFoundError:
        raise MidiSessionError("session script not found", file=path) from None
    except json.JSONDecodeError as exc:
        raise MidiSessionError(f"not valid JSON: {exc.msg} (column {exc.colno})", file=path,
                               line=exc.lineno) from None
    end = None
    if isinstance(doc, dict):
        end = doc.get("end")
        if end is not None and (isinstance(end, bool) or not isinstance(end, int | float)
                                or not math.isfinite(end) or end < 0):
            raise MidiSessionError(f"end must be a number of seconds >= 0, got {end!r}",
                                   file=path, line=1)
        doc = doc.get("events")
    if not isinstance(doc, list):
        raise MidiSessionError('a session script is a list of events or {"events": [...]}',
                               file=path, line=1)
    lines = _element_lines(text)
    out: list[SessionEvent] = []
    for i, e in enumerate(doc):
        line = lines[i] if i < len(lines) else None

        def fail(msg: str, hint: str | None = None, _i: int = i, _line: int | None = line
                 ) -> MidiSessionError:
            return MidiSessionError(f"event {_i + 1}: {msg}", file=path, line=_line, hint=hint)

        if not isinstance(e, dict):
            raise fail("an event is an object with a time")
        t = e.get("time")
        if isinstance(t, bool) or not isinstance(t, int | float) or not math.isfinite(t) or t < 0:
            raise fail(f"time must be seconds >= 0, got {t!r}")
        unknown = set(e) - {"time", "cc", "value", "channel", "control", "froude", "steer"}
        if unknown:
            raise fail(f"unknown field(s) {sorted(unknown)}",
                       "fields: time, cc, value, channel, control, froude, steer")
        value = e.get("value")
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                  or not 0 <= value <= 127):
            raise fail(f"value must be 0-127, got {value!r}")
        if "cc" in e:
            cc, ch = e["cc"], e.get("channel", 0)
            if isinstance(cc, bool) or not isinstance(cc, int) or not 0 <= cc <= 127:
                raise fail(f"cc must be 0-127, got {cc!r}")
            if isinstance(ch, bool) or not isinstance(ch, int) or not 0 <= ch <= 15:
                raise fail(f"channel must be 0-15, got {ch!r}")
            if value is None:
                raise fail("a cc event needs a value")
            out.append(SessionEvent(float(t), "cc", cc, value, ch))
            continue
        control = e.get("control")
        if control not in CONTROLS:
            raise fail(f"needs cc or a control, one of {', '.join(CONTROLS)}; got {control!r}")
        if "froude" in e:
            fr = e["froude"]
            if control not in SLIDERS:
                raise fail(f"{control} is a button; froude is for the sliders")
            if isinstance(fr, bool) or not isinstance(fr, int | float) or not math.isfinite(fr):
                raise fail(f"froude must be a number, got {fr!r}")
            value = slider_value(float(fr), *_slider_range(library, control))
        if "steer" in e:
            sv = e["steer"]
            if control not in KNOBS:
                raise fail(f"steer is for the steer knob, not {control}")
            if isinstance(sv, bool) or not isinstance(sv, int | float) or not -1 <= sv <= 1:
                raise fail(f"steer must be a number in [-1, 1], got {sv!r}")
            value = steer_value(float(sv))
        if value is None:
            if control not in BUTTONS:
                raise fail(f"{control} is a slider or knob: give a value (0-127), a froude or "
                           "a steer")
            out.extend(_press(midi_map, control, float(t)))
        else:
            out.extend(_binding_events(midi_map, control, float(t), value))
    return out, None if end is None else float(end)


def events_from_plan(plan: Any, midi_map: MidiMap, library: Any
                     ) -> tuple[list[SessionEvent], float, list[dict[str, Any]]]:
    """Automatic-slider events that replay `plan` (module doc); also its length and, per step,
    the slider value and the cycle at which the reference KGTS flags it."""

    lo, hi = _slider_range(library, "froude")
    values = [slider_value(s.froude, lo, hi) for s in plan.steps]
    quantised = Plan(tuple(PlanStep(s.gait, slider_froude(v, lo, hi), s.cycles, s.line)
                           for s, v in zip(plan.steps, values, strict=True)),
                     source=plan.source, title=plan.title)
    for s, q in zip(plan.steps, quantised.steps, strict=True):
        if library.gait_for_froude(q.froude) != s.gait:
            raise MidiSessionError(f"Froude {s.froude:g} on a 7-bit slider is {q.froude:.4f}, "
                                   f"not a {s.gait}", file=plan.source, line=s.line)
    kgts, controller, end_sigma = run_plan(library, quantised)
    events = _binding_events(midi_map, "froude", 0.0, values[0])
    steps = [{"gait": plan.steps[0].gait, "froude": quantised.steps[0].froude,
              "value": values[0], "time": 0.0, "cycle": 0}]
    requests = [c for c in kgts.changes if c.kind != "ignored"]
    if len(requests) != len(plan.steps) - 1:
        raise MidiSessionError(f"the reference KGTS made {len(requests)} changes for "
                               f"{len(plan.steps)} steps", file=plan.source)
    for step, value, change in zip(plan.steps[1:], values[1:], requests, strict=True):
        t_prev = kgts.time_of(kgts.S * (change.cycle - 1))
        t = 0.5 * (t_prev + change.time)
        events += _binding_events(midi_map, "froude", t, value)
        steps.append({"gait": step.gait, "froude": slider_froude(value, lo, hi),
                      "value": value, "time": t, "cycle": change.cycle})
    return events, kgts.time_of(end_sigma), steps
