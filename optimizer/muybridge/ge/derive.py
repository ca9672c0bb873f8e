"""A genome for a given phenotype: the inverse of the mapper, by a leftmost backtracking parse.

Seeding a population with a known solution (e.g. the unmodified seed motion) needs a genome
that maps to it. The mapper expands the leftmost non-terminal and consumes one codon where a
rule has more than one production (codon mod count); so the choices of a leftmost derivation
of the text, in order, are such a genome. The parse tries productions in order, matches
terminals as literal prefixes and prunes a branch once the shortest text its pending symbols
can write no longer fits, which also stops left recursion (`<e> ::= <e> <op> <e>`) as long as
each expansion writes something. A left-recursive rule that can write nothing (`<a> ::= <a><a>
| ""`) would recurse without end: that is a `GrammarError`, not a hang.
"""

from __future__ import annotations

import math
import sys

from .grammar import Grammar, GrammarError, Symbol


def min_lengths(grammar: Grammar) -> dict[str, float]:
    """The fewest characters each non-terminal can write (a fixed point)."""
    best = {name: math.inf for name in grammar.rules}
    changed = True
    while changed:
        changed = False
        for name, rule in grammar.rules.items():
            for p in rule.productions:
                n = sum(best[s.text] if s.is_nonterminal else len(s.text) for s in p.symbols)
                if n < best[name]:
                    best[name], changed = n, True
    return best


def derive_genome(grammar: Grammar, phenotype: str) -> list[int] | None:
    """Codons that map to exactly `phenotype` (the first derivation in production order), or
    None when the grammar cannot write it."""
    lengths = min_lengths(grammar)
    rules = grammar.rules

    def size(sym: Symbol) -> float:
        return lengths[sym.text] if sym.is_nonterminal else len(sym.text)

    def search(stack: list[Symbol], pos: int, pending: float, choices: list[int]) -> bool:
        # stack: symbols still to write, the next one last; pending: their shortest text
        while stack:
            sym = stack.pop()
            pending -= size(sym)
            if not sym.is_nonterminal:
                if not phenotype.startswith(sym.text, pos):
                    return False
                pos += len(sym.text)
                continue
            prods = rules[sym.text].productions
            if len(prods) == 1:
                stack.extend(reversed(prods[0].symbols))
                pending += sum(size(s) for s in prods[0].symbols)
                continue
            for k, p in enumerate(prods):
                add = sum(size(s) for s in p.symbols)
                if pos + pending + add > len(phenotype):
                    continue
                choices.append(k)
                if search(stack + list(reversed(p.symbols)), pos, pending + add, choices):
                    return True
                choices.pop()
            return False
        return pos == len(phenotype)

    start = Symbol(grammar.start, True)
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 20_000))
    try:
        choices: list[int] = []
        return choices if search([start], 0, size(start), choices) else None
    except RecursionError:
        raise GrammarError(f"{grammar.source}: cannot derive a genome: a left-recursive rule "
                           "can write nothing, so the parse does not end") from None
    finally:
        sys.setrecursionlimit(old)
