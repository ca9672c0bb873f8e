"""Messages of the Motion Lab protocol, version 1 (docs/lab-protocol.md), checked against
`schema/lab-message.schema.json`: the one definition the server, the tests and the Godot
client's vectors (tests/lab/lab-messages.json) share."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

from jsonschema import Draft202012Validator

from .live import LabError

VERSION = 1
MAX_MESSAGE_BYTES = 64 * 1024
"""Longest message the Lab reads (the largest real one, a 200-point set_curve, is ~4 KiB)."""

SCHEMA_PATH = Path(__file__).with_name("schema") / "lab-message.schema.json"
_ENVELOPE = ("v", "type", "id")


class ProtocolError(LabError):
    """A message that breaks the protocol: it gets an error reply and changes nothing."""


@cache
def schema() -> dict[str, Any]:
    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))  # type: ignore[no-any-return]


@cache
def _validator(kind: str, strict: bool):  # type: ignore[no-untyped-def]
    root = schema()
    body = dict(root["$defs"][kind])
    if strict:  # client messages: unknown fields are mistakes, not extensions
        allowed = {*body.get("properties", {}), *_ENVELOPE}
        body["propertyNames"] = {"enum": sorted(allowed)}
    return Draft202012Validator({"$defs": root["$defs"], **body})


def check(message: object, side: str = "client") -> dict[str, Any]:
    """`message` if it is a valid `side` ("client" or "server") message, else ProtocolError
    with one line saying what is wrong."""
    root = schema()
    envelope = Draft202012Validator(root["$defs"]["envelope"])
    error = next(iter(envelope.iter_errors(message)), None)
    if error is not None:
        raise ProtocolError(f"bad message: {_describe(error)}")
    assert isinstance(message, dict)
    kind = message["type"]
    if kind not in root[side]:
        raise ProtocolError(f"unknown message type {kind!r}",
                            hint=f"{side} messages: {', '.join(root[side])}")
    error = next(iter(_validator(kind, side == "client").iter_errors(message)), None)
    if error is not None:
        raise ProtocolError(f"bad {kind} message: {_describe(error)}")
    return message


def parse(text: str | bytes) -> dict[str, Any]:
    """A client message from one WebSocket frame (ProtocolError if it is not one)."""
    if isinstance(text, bytes):
        raise ProtocolError("binary frames are not part of the protocol: send JSON text")
    if len(text.encode("utf-8", "surrogatepass")) > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"message of {len(text)} characters is over the "
                            f"{MAX_MESSAGE_BYTES // 1024} KiB limit")
    try:
        message = json.loads(text, parse_constant=_no_constant)
    except (ValueError, RecursionError) as exc:
        raise ProtocolError(f"not JSON: {str(exc)[:120]}") from None
    return check(message, "client")


def encode(message: dict[str, Any]) -> str:
    """One server message as JSON text (NaN / inf are not JSON: they become null)."""
    return json.dumps(_jsonable(message), separators=(",", ":"), allow_nan=False)


def reply(kind: str, message_id: int | None = None, **fields: object) -> dict[str, Any]:
    out: dict[str, Any] = {"v": VERSION, "type": kind, **fields}
    if message_id is not None:
        out["id"] = message_id
    return out


def _no_constant(name: str) -> object:
    raise ValueError(f"{name} is not a JSON number")


def _jsonable(x: object) -> object:
    if isinstance(x, float):
        return x if x == x and abs(x) != float("inf") else None
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    return x


def _describe(error) -> str:  # type: ignore[no-untyped-def]
    where = "/".join(str(p) for p in error.absolute_path)
    text = error.message if len(error.message) <= 160 else error.message[:157] + "..."
    return f"{where}: {text}" if where else text
