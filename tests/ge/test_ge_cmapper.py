"""The C mapper (muybridge.ge._cmapper) against the reference stack mapper and hand traces."""

from __future__ import annotations

import math
import os
import time

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from muybridge.ge import DEFAULT_MAX_WRAPS, Mapper, MapResult, parse_grammar
from muybridge.ge import mapper as mapper_module
from muybridge.ge.grammar import Grammar, Production, Rule, Symbol

_cmapper = mapper_module._cmapper

ABC = parse_grammar("<e> ::= a | b | c\n")
PARENS = parse_grammar("<e> ::= (<e>) | x\n")


def test_the_extension_is_built_and_map_uses_it():
    # the package build compiles it (setup.py); a missing compiler must fail, not fall back
    assert _cmapper is not None, "muybridge.ge._cmapper is not built: run tools/setup.sh"
    assert Mapper(ABC).backend == "c"
    assert Mapper(ABC, native=False).backend == "python"


def test_result_types_are_those_of_the_python_mappers():
    r = Mapper(ABC).map([4])
    assert type(r) is MapResult and r == ("b", True, 1, 0, 1)
    assert [type(v) for v in r] == [str, bool, int, int, int]
    bad = Mapper(ABC).map([])
    assert type(bad) is MapResult and bad == (None, False, 0, DEFAULT_MAX_WRAPS, 1)
    assert type(bad.valid) is bool
    assert Mapper(ABC).map_many([[0], [1], [2]]) == [
        ("a", True, 1, 0, 1), ("b", True, 1, 0, 1), ("c", True, 1, 0, 1)]


@pytest.mark.parametrize("codon, letter", [
    (2**31, "c"),         # 2^31 = 2 mod 3 (odd powers of 2 are 2 mod 3)
    (2**31 - 1, "b"),     # 2^31 - 1 = 1 mod 3
    (2**32 + 1, "c"),     # 2^32 = 1 mod 3
    (2**63, "c"),         # beyond int64: reduced in C modulo the grammar's lcm
    (2**64, "b"),
    (2**100 + 2, "a"),    # 2^100 = 1, + 2 = 0 mod 3
    (-1, "c"),            # Python's floor modulo: -1 mod 3 = 2
    (-(2**70), "c"),      # -(2^70) = -1 = 2 mod 3
])
def test_large_and_negative_codons_choose_by_python_modulo(codon, letter):
    for m in (Mapper(ABC), Mapper(ABC, native=False)):
        assert m.map([codon]) == (letter, True, 1, 0, 1)
    assert Mapper(ABC).map_iterative([codon]).phenotype == letter


def test_codons_beyond_64_bits_with_an_overflowing_lcm_fall_back_to_python():
    # production counts 2, 3, 5, ..., 53 (the first 16 primes): their lcm exceeds 2^62, so C
    # cannot reduce a codon beyond 64 bits and the Mapper maps that genome in Python
    primes = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53]
    assert math.prod(primes) > 2**62
    bnf = "<s> ::= " + "".join(f"<r{p}>" for p in primes) + "\n" + "".join(
        f"<r{p}> ::= " + " | ".join(f"{p}.{k}," for k in range(p)) + "\n" for p in primes)
    g = parse_grammar(bnf)
    m = Mapper(g)
    with pytest.raises(OverflowError):
        m._tables.map([2**64 + 5] * 16)
    genome = [2**64 + 5] * 16  # 2^64 + 5 mod p, per rule, by Python's own big ints
    expected = "".join(f"{p}.{(2**64 + 5) % p}," for p in primes)
    assert m.map(genome).phenotype == expected
    assert m.map_many([genome, [1] * 16])[0] == m.map_iterative(genome)
    assert m.map([1] * 16).phenotype == "".join(f"{p}.1," for p in primes)


def test_empty_genomes():
    # a grammar that needs a codon: invalid at once, used = 0 * (wraps + 1), depth 1
    for wraps in (0, 3):
        assert Mapper(ABC, wraps).map([]) == (None, False, 0, wraps, 1)
    # one that needs none: valid, "x y" (depth 2: <s> at 1, <a> at 2)
    g = parse_grammar("<s> ::= <a> y\n<a> ::= x\n")
    assert Mapper(g).map([]) == ("x y", True, 0, 0, 2)
    assert Mapper(g).map_many([[], []]) == [("x y", True, 0, 0, 2)] * 2


def test_max_wraps_zero_and_wrapping():
    # <e> ::= (<e>) | x: even codons open a bracket, odd ones close with x. An invalid genome
    # reports the level of the <e> it could not expand as its depth.
    m0, m2 = Mapper(PARENS, 0), Mapper(PARENS, 2)
    assert m0.map([0, 0, 0, 1]) == ("(((x)))", True, 4, 0, 4)
    assert m0.map([4, 4, 4, 3]) == ("(((x)))", True, 4, 0, 4)
    assert m0.map([0, 0]) == (None, False, 2, 0, 3)  # <e> at level 3 finds no codon
    assert m2.map([0, 0]) == (None, False, 6, 2, 7)  # 2 codons read 3 times
    assert m2.map([2]) == (None, False, 3, 2, 4)
    # three <a>s read the single codon three times: two wraps
    g = parse_grammar("<s> ::= <a><a><a>\n<a> ::= p | q\n")
    assert Mapper(g, 2).map([1]) == ("qqq", True, 3, 2, 2)
    assert Mapper(g, 1).map([1]) == (None, False, 2, 1, 2)
    assert Mapper(g, 0).map([1, 0, 1]) == ("qpq", True, 3, 0, 2)


def test_the_node_cap_makes_runaway_derivations_invalid():
    # (<e>) adds 3 nodes, x adds 1, the start symbol is 1: [0, 0, 1] derives 1 + 3 + 3 + 1 = 8
    genome = [0, 0, 1]
    for native in (None, False):
        assert Mapper(PARENS, max_nodes=8, native=native).map(genome) == (
            "((x))", True, 3, 0, 3)
        # with 7 the third read picks x, the 8th node: invalid, 3 codons read, depth 3
        assert Mapper(PARENS, max_nodes=7, native=native).map(genome) == (
            None, False, 3, 0, 3)
    assert Mapper(PARENS, max_nodes=7).map_iterative(genome) == (None, False, 3, 0, 3)
    # a chain of single-production rules doubling 40 times reads no codon and would derive
    # 2^41 - 1 rule nodes and 2^40 x's: the default cap stops it at once
    bnf = "".join(f"<a{i}> ::= <a{i + 1}><a{i + 1}>\n" for i in range(40)) + "<a40> ::= x\n"
    chain = parse_grammar(bnf)
    t0 = time.perf_counter()
    r = Mapper(chain).map([])
    assert time.perf_counter() - t0 < 1.0
    assert (r.valid, r.used_codons, r.wraps) == (False, 0, 0)
    small = Mapper(chain, max_nodes=5000)
    assert small.map([]) == small.map_iterative([]) == Mapper(
        chain, max_nodes=5000, native=False).map([])
    # 10 links: 2^11 - 1 = 2047 rule nodes (levels 1..11) and 2^10 = 1024 x's, 3071 nodes
    ten = parse_grammar("".join(f"<a{i}> ::= <a{i + 1}><a{i + 1}>\n" for i in range(10))
                        + "<a10> ::= x\n")
    for native in (None, False):
        assert Mapper(ten, max_nodes=3071, native=native).map([]) == (
            "x" * 1024, True, 0, 0, 11)
        assert Mapper(ten, max_nodes=3070, native=native).map([]).valid is False


def test_deep_recursion_in_c():
    depth = 100_000
    m = Mapper(PARENS, max_wraps=0)
    r = m.map([0] * (depth - 1) + [1])
    assert r == ("(" * (depth - 1) + "x" + ")" * (depth - 1), True, depth, 0, depth)
    assert m.map([0] * depth) == m.map_iterative([0] * depth)


def test_bad_tables_and_genomes_raise_clear_errors():
    t = Mapper(ABC)._tables
    with pytest.raises(TypeError):
        t.map(5)
    with pytest.raises(TypeError):
        t.map([1.5])
    with pytest.raises(TypeError):
        t.map_many([[1], None])
    Tables = _cmapper.Tables
    ok = ([(("a",), ("b",))], 0, 3, 100, 2, MapResult)
    Tables(*ok)
    with pytest.raises(ValueError, match="not a non-terminal id"):
        Tables([((1,),)], 0, 3, 100, 1, MapResult)
    with pytest.raises(ValueError, match="no production"):
        Tables([()], 0, 3, 100, 1, MapResult)
    with pytest.raises(TypeError, match="int .non-terminal. or a str"):
        Tables([((1.0,),)], 0, 3, 100, 1, MapResult)
    with pytest.raises(ValueError, match="start"):
        Tables(ok[0], 1, 3, 100, 2, MapResult)
    with pytest.raises(TypeError, match="tuple subclass"):
        Tables(ok[0], 0, 3, 100, 2, dict)
    with pytest.raises(ValueError, match="max_nodes"):
        Tables(ok[0], 0, 3, 0, 2, MapResult)
    with pytest.raises(ValueError):
        Mapper(ABC, max_nodes=0)


def test_a_codon_that_changes_its_genome_does_no_harm():
    genome: list = []

    class Shrinking:
        def __index__(self) -> int:
            genome.clear()
            return 0

    genome.extend([Shrinking(), 1, 1])
    with pytest.raises(RuntimeError, match="changed size"):
        Mapper(PARENS)._tables.map(genome)


# --------------------------------------------------------------------------------------------
# C == reference on random grammars and genomes

TEXTS = st.one_of(
    st.sampled_from(["", "x", " ", "+", "sin(", "{", '"', "\\", "\n", "é", "日本", "\x00",
                     "\ud800", "\udc00", "\U0001f600", "0.25*cos(", "a-long-terminal-text-"
                     "beyond-sixteen-bytes"]),
    st.text(max_size=24),
)


@st.composite
def grammars(draw) -> Grammar:
    n = draw(st.integers(1, 6))
    symbol = st.one_of(st.integers(0, n - 1).map(lambda i: Symbol(f"r{i}", True)),
                       TEXTS.map(lambda t: Symbol(t, False)))
    rules = {}
    for i in range(n):
        prods = draw(st.lists(st.lists(symbol, max_size=5), min_size=1, max_size=5))
        rules[f"r{i}"] = Rule(f"r{i}", tuple(Production(tuple(p), 1) for p in prods), 1)
    return Grammar(rules, "<random>")


CODONS = st.one_of(st.integers(0, 7), st.integers(0, 2**31 - 2), st.integers(2**31, 2**66),
                   st.integers(-(2**70), -1))


@settings(max_examples=400, deadline=None)
@given(grammar=grammars(), genomes=st.lists(st.lists(CODONS, max_size=40), max_size=4),
       wraps=st.integers(0, 4), max_nodes=st.integers(1, 3000))
def test_c_equals_the_reference_on_random_grammars(grammar, genomes, wraps, max_nodes):
    m = Mapper(grammar, wraps, max_nodes=max_nodes)
    expected = [m.map_iterative(g) for g in genomes]
    for g, r in zip(genomes, expected, strict=True):
        event("valid" if r.valid else "capped" if r.used_codons < len(g) * (wraps + 1)
              else "out of codons")
        if r.valid and r.wraps:
            event("valid after wrapping")
    assert [m.map(g) for g in genomes] == expected
    assert m.map_many(genomes) == expected
    py = Mapper(grammar, wraps, max_nodes=max_nodes, native=False)
    assert [py.map(g) for g in genomes] == expected


@pytest.mark.slow
@settings(max_examples=1000, deadline=None)
@given(grammar=grammars(), genome=st.lists(CODONS, max_size=40), wraps=st.integers(0, 4),
       max_nodes=st.integers(1, 3000))
def test_c_equals_the_reference_on_many_more_random_grammars(grammar, genome, wraps,
                                                             max_nodes):
    m = Mapper(grammar, wraps, max_nodes=max_nodes)
    expected = m.map_iterative(genome)
    assert m.map(genome) == expected
    assert Mapper(grammar, wraps, max_nodes=max_nodes, native=False).map(genome) == expected


def test_found_by_the_random_grammars():
    # productions that write nothing inside an inline choice (the Python code generator once
    # emitted an empty `if` block): <a> 1, <b> 2, <c> 3
    g = parse_grammar('<a> ::= <b>x\n<b> ::= <c> | <c> | y\n<c> ::= ""\n')
    # one production of one empty terminal: 1 + 1 = 2 nodes, over a cap of 1, with no codon
    # read (the Python path's node bound once computed 0 * inf = NaN and kept going)
    empty = parse_grammar('<r> ::= ""\n')
    for native in (None, False):
        m = Mapper(g, native=native)
        assert m.map([0]) == m.map([4]) == ("x", True, 1, 0, 3)
        assert m.map([2]) == ("yx", True, 1, 0, 2)
        assert Mapper(empty, 0, max_nodes=1, native=native).map([]) == (None, False, 0, 0, 1)
        assert Mapper(empty, 0, max_nodes=2, native=native).map([]) == ("", True, 0, 0, 1)


DEEP = parse_grammar("<e> ::= <e><e> | (<e>) | [<e>,<x>] | <x>\n<x> ::= 0 | 1 | <e>\n")


@settings(max_examples=100, deadline=None)
@given(genome=st.lists(st.integers(0, 11), max_size=3000), wraps=st.integers(0, 3))
def test_c_equals_the_reference_on_deep_recursion(genome, wraps):
    m = Mapper(DEEP, wraps)
    assert m.map(genome) == m.map_iterative(genome)


# --------------------------------------------------------------------------------------------
# memory


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs Linux /proc")
def test_no_memory_grows_over_many_maps():
    # valid, invalid (out of codons), capped and big-codon genomes, one at a time and batched
    g = parse_grammar("<e> ::= <e>+<e> | sin(<e>) | <v>\n<v> ::= t | 1.5 | é\n")
    m = Mapper(g, max_nodes=400)
    genomes = [[0, 1, 2, 2, 5, 2, 2 + 3 * k] for k in range(50)] + [[0]] + [[0] * 200] + [
        [2**65 + 2, 2**64]]
    assert {r.valid for r in m.map_many(genomes)} == {True, False}
    for _ in range(2000):  # warm up allocator pools
        m.map_many(genomes)
    before = _rss_bytes()
    for _ in range(20_000):  # 1,060,000 maps
        m.map_many(genomes)
        for gen in genomes[::10]:
            m.map(gen)
    grown = _rss_bytes() - before
    # a leak of one 16-byte block per map would be 17 MB
    assert grown < 2 * 2**20, f"RSS grew by {grown / 2**20:.1f} MiB"
