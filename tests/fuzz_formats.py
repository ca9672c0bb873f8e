"""The input formats a user hands the optimiser, each with a valid example and its one reader,
and a seeded mutator that breaks examples the ways people and disks do (issue 17): shared by
the CI property test (tests/test_fuzz.py) and the long run (tools/fuzz.py).

A reader may accept an input or reject it with a `MuybridgeError` (one line, `FILE:LINE:
message`, exit 2 at the command line); anything else it raises is a bug.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _readers() -> dict[str, tuple[Path, str, Callable[[Path], object]]]:
    from functools import cache

    from muybridge.commands.map import parse_genome
    from muybridge.experiments.config import load_config
    from muybridge.export.library import read_library
    from muybridge.ge.checkpoint import load_checkpoint
    from muybridge.ge.grammar import load_grammar
    from muybridge.ge.mapper import Mapper
    from muybridge.kgts.plan import read_plan
    from muybridge.kgts.terrain import load_terrain
    from muybridge.midi.mapfile import read_map
    from muybridge.midi.session import read_session
    from muybridge.model.modelfile import parse_model_file
    from muybridge.motion.gaitfile import read_gait_blocks, read_gait_json_blocks
    from muybridge.sim.kd import load_kd

    @cache
    def grammar():  # the genome is mapped with the written motion grammar, as a run maps it
        return load_grammar(REPO / "tests/fixtures/concatenating-written.bnf")

    return {  # name -> (example, suffix the reader expects, reader)
        "model": (REPO / "data/horse/dutch_warmblood.horse", ".horse", parse_model_file),
        "kd": (REPO / "data/horse/dutch_warmblood.kd", ".kd", load_kd),
        "gait": (REPO / "data/seed/trot.gait", ".gait", read_gait_blocks),
        "gait-json": (REPO / "data/seed/trot.json", ".json", read_gait_json_blocks),
        # a motion grammar as the Grammar Writer wrote it for a run (the files in grammars/
        # are templates)
        "grammar": (REPO / "tests/fixtures/concatenating-written.bnf", ".bnf", load_grammar),
        "config": (REPO / "data/experiments/demo.toml", ".toml", load_config),
        "plan": (REPO / "data/plans/table_10_2.toml", ".toml", read_plan),
        "library": (REPO / "tests/vectors/gait-library.json", ".json", read_library),
        "midi": (REPO / "data/sessions/sweep-60s.mid", ".mid", lambda p: read_session(p)),
        "midi-map": (REPO / "godot_project/config/midi_map.json", ".json", read_map),
        "checkpoint": (REPO / "tests/fixtures/checkpoint.json", ".json", load_checkpoint),
        "terrain": (REPO / "tests/vectors/inputs/hills.terrain.json", ".json", load_terrain),
        # `muybridge map GRAMMAR --genome TEXT`: argv arrives decoded with surrogateescape
        "genome": (REPO / "tests/fixtures/genome.txt", ".txt", lambda p: Mapper(grammar()).map(
            parse_genome(p.read_bytes().decode("utf-8", "surrogateescape")))),
    }


READERS = _readers()
FORMATS = tuple(READERS)

#: bytes that break parsers: separators, quotes, brackets, digits, signs, non-UTF-8, NUL
SPICE = [b"\n", b" ", b"=", b"\"", b"'", b"[", b"]", b"{", b"}", b"(", b")", b",", b":", b"#",
         b"-", b"+", b".", b"e", b"0", b"9" * 40, b"1e309", b"nan", b"inf", b"-1", b"\xff\xfe",
         b"\xc3", b"\x00", b"\t", b"\r", b"[" * 3000, b"{\"a\":" * 3000, b"<x>", b"::=", b"|",
         b"\xd9\xa3", b"99999999999999999999999999", b"true", b"null", b"END", b"GAIT"]


def mutate(data: bytes, rng: random.Random, edits: int | None = None) -> bytes:
    """`data` broken by 1-8 edits: flips, deletions, duplications, truncation, spice."""
    buf = bytearray(data)
    for _ in range(edits or rng.randint(1, 8)):
        op = rng.randrange(6)
        i = rng.randrange(len(buf) + 1)
        if op == 0 and buf:  # flip a byte
            j = min(i, len(buf) - 1)
            buf[j] = rng.randrange(256)
        elif op == 1 and buf:  # delete a run
            del buf[i:i + rng.randint(1, 64)]
        elif op == 2:  # duplicate a run
            j = rng.randrange(len(buf) + 1)
            buf[i:i] = buf[j:j + rng.randint(1, 256)]
        elif op == 3:  # truncate
            del buf[i:]
        else:  # insert spice
            buf[i:i] = rng.choice(SPICE)
    return bytes(buf)


def read(name: str, data: bytes, directory: Path) -> bool:
    """Feed `data` to the reader of `name` as a file; True: accepted, False: rejected with a
    MuybridgeError. Anything else propagates (a bug)."""
    from muybridge.errors import MuybridgeError

    _, suffix, reader = READERS[name]
    path = directory / f"input{suffix}"
    path.write_bytes(data)
    try:
        reader(path)
    except MuybridgeError as exc:
        text = str(exc)
        assert "\n" not in text.strip(), f"{name}: a rejection is one line: {text!r}"
        return False
    return True
