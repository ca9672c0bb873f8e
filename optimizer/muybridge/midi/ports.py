"""Live MIDI ports through mido (python-rtmidi backend): listing, recording, playing back.

Machines without a MIDI system (no ALSA sequencer, as in CI containers) get a `MidiPortError`
saying so; the C library's own complaint on stderr is kept out of the way.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from typing import Any

from ..errors import MuybridgeError
from .session import SessionEvent


class MidiPortError(MuybridgeError):
    """No MIDI system, no such port, or a port that cannot be opened."""


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[list[str]]:
    """Collect what C code writes to fd 2 (ALSA prints its errors there) instead of showing it."""
    captured: list[str] = []
    try:
        saved = os.dup(2)
    except OSError:  # no fd 2
        yield captured
        return
    with tempfile.TemporaryFile() as tmp:
        sys.stderr.flush()
        os.dup2(tmp.fileno(), 2)
        try:
            yield captured
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            captured.append(tmp.read().decode("utf-8", "replace").strip())


def _names(direction: str) -> list[str]:
    import mido

    get: Callable[[], list[str]] = (mido.get_input_names if direction == "input"
                                    else mido.get_output_names)
    with _quiet_stderr() as err:
        try:
            return list(get())
        except Exception as exc:  # rtmidi raises SystemError subclasses without ALSA
            failure = exc
    detail = err[0] if err and err[0] else str(failure)
    raise MidiPortError(f"no MIDI system on this machine ({detail.splitlines()[-1]})",
                        hint="connect a controller (Linux: the ALSA sequencer, /dev/snd/seq, "
                             "must exist); `muybridge midi script` makes sessions without one")


def input_names() -> list[str]:
    return _names("input")


def output_names() -> list[str]:
    return _names("output")


def _resolve(name: str, names: list[str], direction: str) -> str:
    if name in names:
        return name
    matches = [n for n in names if name.lower() in n.lower()]
    if len(matches) == 1:
        return matches[0]
    listed = ", ".join(repr(n) for n in names) or "none"
    raise MidiPortError(f"no MIDI {direction} port {name!r} (ports: {listed})",
                        hint="give a port name or a unique part of one")


def record(port: str, *, duration: float | None = None,
           on_event: Callable[[SessionEvent], None] | None = None,
           clock: Callable[[], float] = time.monotonic) -> tuple[list[SessionEvent], float]:
    """Channel messages from input `port` until Ctrl-C or `duration` s; times from the start."""
    import mido

    name = _resolve(port, input_names(), "input")
    events: list[SessionEvent] = []
    with _quiet_stderr():
        try:
            inport = mido.open_input(name)
        except Exception as exc:
            raise MidiPortError(f"cannot open MIDI input {name!r}: {exc}") from None
    t0 = clock()
    try:
        with inport:
            while duration is None or clock() - t0 < duration:
                for msg in inport.iter_pending():
                    ev = _event(msg, clock() - t0)
                    if ev is not None:
                        events.append(ev)
                        if on_event:
                            on_event(ev)
                time.sleep(0.001)
    except KeyboardInterrupt:
        pass
    return events, clock() - t0


def _event(msg: Any, t: float) -> SessionEvent | None:
    if msg.type == "control_change":
        return SessionEvent(t, "cc", msg.control, msg.value, msg.channel)
    if msg.type in ("note_on", "note_off"):
        return SessionEvent(t, msg.type, msg.note, msg.velocity, msg.channel)
    return None


def play(port: str, events: list[SessionEvent], end: float,
         on_event: Callable[[SessionEvent], None] | None = None) -> None:
    """Send `events` to output `port` in real time."""
    import mido

    name = _resolve(port, output_names(), "output")
    with _quiet_stderr():
        try:
            out = mido.open_output(name)
        except Exception as exc:
            raise MidiPortError(f"cannot open MIDI output {name!r}: {exc}") from None
    t0 = time.monotonic()
    with out:
        for ev in sorted(events, key=lambda e: e.time):
            wait = ev.time - (time.monotonic() - t0)
            if wait > 0:
                time.sleep(wait)
            if ev.kind == "cc":
                msg = mido.Message("control_change", channel=ev.channel, control=ev.number,
                                   value=ev.value)
            else:
                msg = mido.Message(ev.kind, channel=ev.channel, note=ev.number,
                                   velocity=ev.value)
            out.send(msg)
            if on_event:
                on_event(ev)
        rest = end - (time.monotonic() - t0)
        if rest > 0:
            time.sleep(rest)
