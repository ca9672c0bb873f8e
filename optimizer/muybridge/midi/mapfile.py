"""The controller map (`godot_project/config/midi_map.json`, format `muybridge-midi-map` 1):
which MIDI control drives which KGTS control. The game reads the same file (and a MIDI-learn
copy in `user://midi_map.json`); this module reads it for `muybridge midi script`.

Controls: `froude` (automatic mode's slider), `slider_GAIT` (manual mode's gait sliders),
`steer` (a knob: the heading control), `select_GAIT`, `mode`, `transition` (buttons). A
binding is `{"type": "cc"|"note", "channel": 0-15 or null (any), "number": 0-127}`; buttons
may add `"press": "rise"|"any"`.
A slider value v (0-127) means Froude `(sqrt(lo) + (sqrt(hi) - sqrt(lo)) * v / 127) ** 2` over
its range (the library's `kgts.froude_min..froude_max` for `froude`, the gait's `slider` for
`slider_GAIT`): linear in sqrt(Fr), so linear in speed (v = sqrt(Fr g h)), as the keys'
steps are. Linear in Fr, the `horse` profile's range (0.1-18.4) left its whole walk
(Fr 0.1-0.35) under 2 slider steps of up to 0.6 m/s each; now every step is the same 0.11 m/s
(0.05 m/s under `thesis`), 9 of them across the walk. The steer
knob's value v means steer (64 - v) / 63 clamped to [-1, 1]: centred (64) straight on, turned
left (0) a full left turn, right (127) a full right turn (kgts/path.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .. import REPO_ROOT
from ..errors import MuybridgeError
from ..fileio import parse_user_json, read_user_text

DEFAULT_MAP = REPO_ROOT / "godot_project" / "config" / "midi_map.json"
GAITS = ("walk", "trot", "canter", "gallop")
SLIDERS = ("froude", *(f"slider_{g}" for g in GAITS))
BUTTONS = ("mode", *(f"select_{g}" for g in GAITS), "transition")
KNOBS = ("steer",)
CONTROLS = SLIDERS + KNOBS + BUTTONS


class MidiMapError(MuybridgeError):
    """A malformed controller map."""


@dataclass(frozen=True, slots=True)
class Binding:
    type: str  # "cc" | "note"
    number: int
    channel: int | None = None  # None: any channel
    press: str = "rise"


@dataclass(frozen=True)
class MidiMap:
    controls: dict[str, Binding]
    source: str | None = None

    def binding(self, control: str) -> Binding:
        if control not in self.controls:
            raise MidiMapError(f"the map binds no control {control!r}", file=self.source,
                               hint=f"controls: {', '.join(CONTROLS)}")
        return self.controls[control]


def _line_of(text: str, key: str) -> int | None:
    needle = f'"{key}"'
    for i, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return i
    return None


def read_map(path: str | Path = DEFAULT_MAP) -> MidiMap:
    path = Path(path)
    text = read_user_text(path, "MIDI map", MidiMapError)
    doc = parse_user_json(text, path, "MIDI map", MidiMapError)
    if not isinstance(doc, dict) or doc.get("format") != "muybridge-midi-map":
        raise MidiMapError('not a MIDI map (needs "format": "muybridge-midi-map")', file=path,
                           line=1)
    if doc.get("format_version") != 1:
        raise MidiMapError(f"unsupported format_version {doc.get('format_version')!r} "
                           "(this version reads 1)", file=path, line=_line_of(text,
                                                                              "format_version"))
    controls = doc.get("controls")
    if not isinstance(controls, dict):
        raise MidiMapError('"controls" must be an object', file=path,
                           line=_line_of(text, "controls"))
    out: dict[str, Binding] = {}
    for name, b in controls.items():
        line = _line_of(text, name)
        if name not in CONTROLS:
            raise MidiMapError(f"unknown control {name!r}", file=path, line=line,
                               hint=f"controls: {', '.join(CONTROLS)}")
        if not isinstance(b, dict):
            raise MidiMapError(f"{name}: a binding is an object", file=path, line=line)
        kind, number, channel = b.get("type"), b.get("number"), b.get("channel")
        press = b.get("press", "rise")
        if kind not in ("cc", "note"):
            raise MidiMapError(f"{name}: type must be \"cc\" or \"note\", got {kind!r}",
                               file=path, line=line)
        if isinstance(number, bool) or not isinstance(number, int) or not 0 <= number <= 127:
            raise MidiMapError(f"{name}: number must be 0-127, got {number!r}", file=path,
                               line=line)
        if channel is not None and (isinstance(channel, bool) or not isinstance(channel, int)
                                    or not 0 <= channel <= 15):
            raise MidiMapError(f"{name}: channel must be 0-15 or null, got {channel!r}",
                               file=path, line=line)
        if press not in ("rise", "any"):
            raise MidiMapError(f"{name}: press must be \"rise\" or \"any\", got {press!r}",
                               file=path, line=line)
        out[name] = Binding(kind, number, channel, press)
    return MidiMap(out, str(path))


def slider_value(froude: float, lo: float, hi: float) -> int:
    """The 7-bit slider value nearest to `froude` on a slider over [lo, hi] (in sqrt(Fr))."""
    r = (math.sqrt(max(froude, 0.0)) - math.sqrt(lo)) / (math.sqrt(hi) - math.sqrt(lo))
    return max(0, min(127, round(r * 127)))


def slider_froude(value: int, lo: float, hi: float) -> float:
    """The Froude number a slider value means (the game's rule, module doc)."""
    return (math.sqrt(lo) + (math.sqrt(hi) - math.sqrt(lo)) * value / 127) ** 2


def knob_steer(value: int) -> float:
    """The steering command a steer knob value means (module doc; the game's rule)."""
    return max(-1.0, min(1.0, (64 - value) / 63))


def steer_value(steer: float) -> int:
    """The knob value nearest to a steering command in [-1, 1]."""
    return max(0, min(127, round(64 - 63 * steer)))
