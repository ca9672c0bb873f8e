"""MIDI controller sessions for the Godot game (thesis §10.3.2: a Korg nanoKONTROL drives the
KGTS): the controller map the game reads (`mapfile`), Standard MIDI File sessions — recorded
from a port, replayed to one, or scripted from a plan or a list of events (`session`), and the
live ports through mido (`ports`)."""

from .mapfile import DEFAULT_MAP, Binding, MidiMap, MidiMapError, read_map
from .session import (
    SessionEvent,
    events_from_json,
    events_from_plan,
    read_session,
    session_bytes,
)

__all__ = [
    "DEFAULT_MAP", "Binding", "MidiMap", "MidiMapError", "read_map", "SessionEvent",
    "events_from_json", "events_from_plan", "read_session", "session_bytes",
]
