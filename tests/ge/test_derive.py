"""`derive_genome`: a genome for a phenotype, checked by mapping it back."""

import numpy as np
import pytest

from muybridge.ge import parse_grammar
from muybridge.ge.derive import derive_genome, min_lengths
from muybridge.ge.grammar import GrammarError
from muybridge.ge.mapper import Mapper

# left recursion, a single-production rule, a range and terminals that are prefixes of others
GRAMMAR = parse_grammar("""
<e> ::= <e> <op> <e> | ( <e> ) | <v>
<op> ::= + | - | *
<v> ::= x | xx | <n>
<n> ::= 1 | 1.5 | ... | 3
""")


# (bare terminals keep the spaces between them: "x + xx")
@pytest.mark.parametrize("text", ["x", "xx", "x + xx", "( x ) * 2.5", "1.5 - ( xx + 3 ) * x",
                                  "( ( 1 ) )"])
def test_derived_genome_maps_back_to_the_text(text):
    genome = derive_genome(GRAMMAR, text)
    assert genome is not None
    assert Mapper(GRAMMAR).map(genome).phenotype == text


@pytest.mark.parametrize("text", ["", "y", "x +", "( x", "4", "x x", "x+xx"])
def test_text_outside_the_language_has_no_genome(text):
    assert derive_genome(GRAMMAR, text) is None


def test_min_lengths():
    assert min_lengths(GRAMMAR) == {"e": 1, "op": 1, "v": 1, "n": 1}


def test_random_phenotypes_of_the_grammar_round_trip():
    rng = np.random.default_rng(5)
    m = Mapper(GRAMMAR, max_wraps=0)
    texts = {m.map(list(rng.integers(0, 1000, 12))).phenotype for _ in range(200)}
    texts.discard(None)
    assert len(texts) > 20
    for t in texts:
        assert m.map(derive_genome(GRAMMAR, t)).phenotype == t


def test_left_recursion_that_writes_nothing_is_an_error_not_a_hang():
    g = parse_grammar('<s> ::= <a>x\n<a> ::= <a><a> | "" | y\n', source="loop.bnf")
    with pytest.raises(GrammarError, match="loop.bnf: .*left-recursive"):
        derive_genome(g, "yx")
