"""Genotype-phenotype mapping (thesis §3.5.3), traced by hand, plus properties."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muybridge.ge import Mapper, map_genome, parse_grammar

# A grammar of the kind Figure 3.11 describes: the start symbol has a single rule, <expr> has
# three productions and <pre-op> two, giving sums of sinusoids of t with fixed amplitudes and
# frequencies.
FIG_3_11 = parse_grammar(
    """
    <start>  ::= <expr>
    <expr>   ::= <expr><op><expr>
               | <amp>*<pre-op>(<freq>*2*PI*t)
               | <amp>
    <op>     ::= + | -
    <pre-op> ::= sin | cos
    <amp>    ::= 1 | 2 | 3
    <freq>   ::= 1 | 2
    """,
    "fig311.bnf",
)


def test_225_mod_3_is_0_at_expr():
    # codon  rule      n  codon mod n  choice
    # -      <start>   1  -            <expr>            (one production: no codon read)
    # 225    <expr>    3  0            <expr><op><expr>  (the thesis's 225 mod 3 = 0)
    # 16     <expr>    3  1            <amp>*<pre-op>(<freq>*2*PI*t)
    # 37     <amp>     3  1            2
    # 4      <pre-op>  2  0            sin
    # 99     <freq>    2  1            2
    # 150    <op>      2  0            +
    # 2      <expr>    3  2            <amp>
    # 40     <amp>     3  1            2
    # The last codon (7) is never read. Levels: <start> 1, <expr> 2, its <expr>/<op>/<expr>
    # children 3, <amp>/<pre-op>/<freq> 4, so the tree depth is 4.
    r = map_genome(FIG_3_11, [225, 16, 37, 4, 99, 150, 2, 40, 7])
    assert r.valid
    assert r.phenotype == "2*sin(2*2*PI*t)+2"
    assert (r.used_codons, r.wraps, r.depth) == (8, 0, 4)


def test_codons_are_polymorphic():
    # the same 225 at <pre-op> (2 productions) gives 225 mod 2 = 1: cos
    # 16 <expr> -> 1 (<amp>*<pre-op>(...)), 37 <amp> -> 1 ("2"), 225 <pre-op> -> 1, 99 <freq> -> 1
    r = map_genome(FIG_3_11, [16, 37, 225, 99])
    assert r.phenotype == "2*cos(2*2*PI*t)"
    assert (r.used_codons, r.wraps, r.depth) == (4, 0, 3)


def test_wrapping_seven_codons():
    # Hand trace in the spirit of Figure 3.12: a 7-codon genome that needs an eighth read.
    # read  position  codon  rule     n  mod  choice
    # 1     0         225    <expr>   3  0    <expr><op><expr>
    # 2     1         16     <expr>   3  1    <amp>*<pre-op>(<freq>*2*PI*t)
    # 3     2         37     <amp>    3  1    2
    # 4     3         4      <pre-op> 2  0    sin
    # 5     4         99     <freq>   2  1    2
    # 6     5         151    <op>     2  1    -
    # 7     6         5      <expr>   3  2    <amp>
    #       -- end of the genome: wrap to position 0 (wraps = 1) --
    # 8     0         225    <amp>    3  0    1
    genome = [225, 16, 37, 4, 99, 151, 5]
    r = map_genome(FIG_3_11, genome, max_wraps=3)
    assert r.valid and r.phenotype == "2*sin(2*2*PI*t)-1"
    assert (r.used_codons, r.wraps, r.depth) == (8, 1, 4)
    # without wrapping the same genome is invalid after its 7 codons
    r0 = map_genome(FIG_3_11, genome, max_wraps=0)
    assert not r0.valid and r0.phenotype is None
    assert (r0.used_codons, r0.wraps) == (7, 0)


def test_endless_derivation_is_invalid_after_max_wraps():
    # ending in 3 (3 mod 3 = 0, <expr><op><expr>) every pass through the genome opens one more
    # <expr> than it closes, so no number of wraps finishes the tree
    genome = [225, 16, 37, 4, 99, 150, 3]
    for wraps in (0, 1, 3, 10):
        r = map_genome(FIG_3_11, genome, max_wraps=wraps)
        assert not r.valid
        assert r.used_codons == 7 * (wraps + 1) and r.wraps == wraps


def test_single_production_rules_read_no_codon():
    g = parse_grammar("<s> ::= <a><b><a>\n<a> ::= x\n<b> ::= y | z\n")
    r = map_genome(g, [5])  # only <b> reads: 5 mod 2 = 1
    assert (r.phenotype, r.used_codons) == ("xzx", 1)
    assert map_genome(g, []).valid is False
    only_one = parse_grammar("<s> ::= <a> <a>\n<a> ::= x\n")
    r = map_genome(only_one, [])
    assert (r.valid, r.phenotype, r.used_codons, r.wraps, r.depth) == (True, "x x", 0, 0, 2)


def test_codons_beyond_the_default_range_still_map_by_mod():
    r = map_genome(FIG_3_11, [2**40 + 2, 2**33 + 1])  # mod 3 = 0? 2**40+2 = 1+2 = 0 mod 3
    assert r.used_codons >= 2


def test_deeper_than_the_recursion_limit_falls_back_to_the_stack():
    g = parse_grammar("<e> ::= (<e>) | x\n")
    depth = 5000
    r = Mapper(g, max_wraps=0, native=False).map([0] * (depth - 1) + [1])
    assert r.valid and r.phenotype == "(" * (depth - 1) + "x" + ")" * (depth - 1)
    assert (r.used_codons, r.depth) == (depth, depth)


LISTING_8_1_SMALL = parse_grammar(
    """
    <prog> ::= <fcurve0> <newline> <fcurve1>
    <fcurve0> ::= <curve0> | <curve0> + <funcs>
    <fcurve1> ::= <curve1> | <curve1> + <funcs>
    <funcs> ::= <funcs> <op> <funcs> | <function> | <med_freq_amp_var>
    <op> ::= + | -
    <function> ::= <low_freq_amp_var> * sin( <low_freq_var> * 2 * PI * t )
                 | <med_freq_amp_var> * cos( <med_freq_var> * 2 * PI * t )
                 | <hi_freq_amp_var> * sin( <hi_freq_var> * 2 * PI * t )
    <low_freq_var> ::= 1 | 2
    <med_freq_var> ::= 3 | 4
    <hi_freq_var> ::= 5 | 6 | 7 | 8
    <low_freq_amp_var> ::= 0 | 0.25 | 0.5 | ... | 20
    <med_freq_amp_var> ::= 0 | 0.1 | 0.2 | ... | 4
    <hi_freq_amp_var> ::= 0 | 0.05 | 0.1 | ... | 1
    <curve0> ::= 6.97+7.7*sin(1*2*PI*t+-1.07)
    <curve1> ::= 1.5
    """
)
WIDE = parse_grammar(
    "<s> ::= <x> | <s>;<s> | [<s>] | <y>\n<x> ::= " + " | ".join(f"a{i}<y>" for i in range(9))
    + "\n<y> ::= " + " | ".join(str(i) for i in range(13)) + " | <z>\n<z> ::= z | {<s>}\n"
)
GRAMMARS = [FIG_3_11, LISTING_8_1_SMALL, WIDE,
            parse_grammar("<s> ::= <a> <newline> <b>\n<a> ::= p | q\n<b> ::= <a> | \"{r}\\\"\"\n")]

genomes = st.lists(st.integers(0, 2**31 - 2), max_size=60)


@settings(max_examples=300, deadline=None)
@given(grammar=st.sampled_from(GRAMMARS), genome=genomes, wraps=st.integers(0, 4))
def test_fast_mappers_equal_stack_mapper(grammar, genome, wraps):
    m = Mapper(grammar, wraps)  # C
    expected = m.map_iterative(genome)
    assert m.map(genome) == expected
    assert Mapper(grammar, wraps, native=False).map(genome) == expected  # compiled Python


@settings(max_examples=200, deadline=None)
@given(grammar=st.sampled_from(GRAMMARS), genome=genomes, wraps=st.integers(0, 4))
def test_mapping_properties(grammar, genome, wraps):
    m = Mapper(grammar, wraps)
    r = m.map(genome)
    assert r == m.map(list(genome))  # deterministic
    assert r.used_codons <= len(genome) * (r.wraps + 1)
    assert 0 <= r.wraps <= wraps
    if r.valid:
        assert r.used_codons == 0 or r.used_codons > len(genome) * r.wraps
        assert r.depth >= grammar.min_depth()
    else:
        assert r.phenotype is None and r.used_codons == len(genome) * (wraps + 1)


def test_map_result_as_dict():
    r = map_genome(FIG_3_11, [16, 37, 225, 99])
    assert r.to_dict() == {"phenotype": "2*cos(2*2*PI*t)", "valid": True, "used_codons": 4,
                           "wraps": 0, "depth": 3}


def test_negative_max_wraps_is_refused():
    with pytest.raises(ValueError):
        Mapper(FIG_3_11, -1)


def test_numpy_genomes_and_threads_map_like_lists():
    from concurrent.futures import ThreadPoolExecutor

    import numpy as np

    rng = np.random.default_rng(0)
    genomes = [rng.integers(0, 2**31 - 1, size=int(n)) for n in rng.integers(1, 40, size=200)]
    for native in (None, False):
        m = Mapper(LISTING_8_1_SMALL, native=native)
        expected = [m.map_iterative(g.tolist()) for g in genomes]
        assert [m.map(g) for g in genomes] == expected
        assert m.map_many(genomes) == expected
        with ThreadPoolExecutor(4) as pool:  # one Mapper shared by threads
            assert list(pool.map(m.map, [g.tolist() for g in genomes])) == expected
    assert all(type(r.used_codons) is int for r in expected)
