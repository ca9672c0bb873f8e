"""Genotype-to-phenotype mapping (thesis §3.5.3).

Standard GE: a leftmost, depth-first derivation from the start symbol; at a non-terminal with
n > 1 productions the next codon c picks production ``c mod n`` (a non-terminal with one
production consumes no codon). When the genome runs out it is read again from the start, up to
`max_wraps` times (0 = no wrapping); a derivation still unfinished then is invalid.

A derivation is capped at `max_nodes` tree nodes (default 1,000,000, some 700 times what a
Listing 8.1 genome derives): a genome whose tree would grow past it is invalid, so no genome
and no grammar (a chain of single-production rules can double the tree at each link without
reading a codon) makes mapping take unbounded time or memory.

Three implementations give identical results (property tests hold them together):

- `map_iterative`, the reference: integer tables and an explicit stack; handles any depth.
- The C extension `muybridge.ge._cmapper` (built from `_cmapper.c` when the package is
  installed): the same integer tables in C arrays, the phenotype built in C. `Mapper.map` and
  `Mapper.map_many` use it whenever it imports, because it is the only path that meets issue
  3's goal of >= 20,000 genomes/s on one core -- about 6 times the compiled Python path and 3
  times a bare Python loop that only reads the codons (tools/bench/ge.py). The GIL is held
  throughout a call; a `Mapper` is safe to share between threads.
- The compiled Python path, used when the extension is not importable or with
  ``native=False``: the grammar is compiled once into Python functions that read codons from a
  list iterator -- one function per recursive non-terminal, every other rule inlined into its
  callers, rules of terminals only reduced to a tuple lookup, literal text joined. Invalid
  genomes, derivations deeper than Python's recursion limit and genomes long enough to reach
  the node cap are finished by the stack mapper.

`Mapper.backend` says which one `map` uses ("c" or "python").
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Sequence
from typing import NamedTuple

from .grammar import Grammar

try:
    from . import _cmapper
except ImportError:  # not built (a source tree used without installing): Python serves
    _cmapper = None

#: Codons are integers in [0, DEFAULT_CODON_SIZE): Java's Integer.MAX_VALUE as in GEVA.
DEFAULT_CODON_SIZE = 2**31 - 1
DEFAULT_MAX_WRAPS = 3
#: Largest derivation tree (nodes, the start symbol included) a valid genome may have.
DEFAULT_MAX_NODES = 1_000_000
MAX_NODES_LIMIT = 2**31 - 2  # the C tables count levels and nodes in 32 bits


class MapResult(NamedTuple):
    """Outcome of mapping one genome.

    `phenotype` is None when invalid. `used_codons` counts codon reads (with wrapping it may
    exceed the genome length, never ``len(genome) * (wraps + 1)``); `wraps` is how many times
    reading restarted at the first codon; `depth` is the derivation-tree depth (start symbol at
    level 1), of the unfinished tree when invalid. A genome that runs out of codons reports
    ``len(genome) * (max_wraps + 1)`` used codons and `max_wraps` wraps; one stopped by the node
    cap reports the codons read until then (the one that chose the production too many
    included) and the wraps they took.
    """

    phenotype: str | None
    valid: bool
    used_codons: int
    wraps: int
    depth: int

    def to_dict(self) -> dict:
        return self._asdict()


class Mapper:
    """Maps genomes with one grammar. Cheap to call; build once per grammar.

    `native`: None uses the C extension when it imports, True requires it (RuntimeError when
    it is missing), False uses the compiled Python path (for comparisons).
    """

    def __init__(self, grammar: Grammar, max_wraps: int = DEFAULT_MAX_WRAPS, *,
                 max_nodes: int = DEFAULT_MAX_NODES, native: bool | None = None) -> None:
        if max_wraps < 0:
            raise ValueError("max_wraps must be >= 0")
        if not 1 <= max_nodes <= MAX_NODES_LIMIT:
            raise ValueError(f"max_nodes must be in [1, {MAX_NODES_LIMIT}]")
        if native and _cmapper is None:
            raise RuntimeError("the C mapper muybridge.ge._cmapper is not built "
                               "(reinstall the package: tools/setup.sh)")
        self.grammar = grammar
        self.max_wraps = max_wraps
        self.max_nodes = max_nodes
        names = list(grammar.rules)
        index = {n: i for i, n in enumerate(names)}
        self._start = index[grammar.start]
        # productions as tuples of items: int = non-terminal id, str = terminal text
        self._prods: list[tuple[tuple[int | str, ...], ...]] = [
            tuple(
                tuple(index[s.text] if s.is_nonterminal else s.text for s in p.symbols)
                for p in grammar.rules[n].productions
            )
            for n in names
        ]
        self._nprod = [len(p) for p in self._prods]
        self._reversed = [tuple(p[::-1] for p in ps) for ps in self._prods]
        self._globals, self._root = _compile(self._prods, self._start)
        self._lock = threading.Lock()
        fixed, per_read = _node_bounds(self._prods, self._start)
        self._fixed_nodes, self._nodes_per_codon = fixed, per_read * (max_wraps + 1)
        self._tables = None
        if _cmapper is not None and native is not False:
            counts = [n for n in self._nprod if n > 1]
            lcm = math.lcm(*counts) if counts else 1
            self._tables = _cmapper.Tables(self._prods, self._start, max_wraps, max_nodes,
                                           lcm if lcm <= 2**62 else 0, MapResult)
        self.backend = "python" if self._tables is None else "c"

    def map(self, genome: Sequence[int]) -> MapResult:
        if type(genome) is list:
            codons = genome
        else:
            codons = genome.tolist() if hasattr(genome, "tolist") else list(genome)
        if self._tables is not None:
            try:
                return self._tables.map(codons)
            except OverflowError:  # a codon beyond 64 bits and a grammar whose production
                return self.map_iterative(codons)  # counts have an lcm beyond 2**62
        return self._map_compiled(codons)

    def map_many(self, genomes: Sequence[Sequence[int]]) -> list[MapResult]:
        """Map a batch of genomes; with the C extension in one call."""
        if self._tables is not None:
            batch = genomes if type(genomes) is list else list(genomes)
            try:
                return self._tables.map_many(batch)
            except OverflowError:
                return [self.map(g) for g in batch]
        return [self.map(g) for g in genomes]

    def _map_compiled(self, codons: list[int]) -> MapResult:
        if self._fixed_nodes + len(codons) * self._nodes_per_codon > self.max_nodes:
            return self.map_iterative(codons)  # might reach the cap: count nodes
        seq = codons * (self.max_wraps + 1)
        it = iter(seq)
        parts: list[str] = []
        g = self._globals
        with self._lock:
            g["nxt"], g["out"] = it.__next__, parts.append
            try:
                depth = self._root()
            except (StopIteration, RecursionError):
                # invalid, or deeper than Python's recursion limit: the stack mapper handles
                # both and reports the depth of an unfinished tree
                return self.map_iterative(codons)
        used = len(seq) - it.__length_hint__()
        wraps = (used - 1) // len(codons) if used else 0
        return MapResult("".join(parts), True, used, wraps, depth)

    def map_iterative(self, genome: Sequence[int]) -> MapResult:
        """Reference implementation: an explicit stack of symbols and their tree levels."""
        codons = genome.tolist() if hasattr(genome, "tolist") else list(genome)
        length = len(codons)
        limit = length * (self.max_wraps + 1)
        rprods, nprod, max_nodes = self._reversed, self._nprod, self.max_nodes
        pos = depth = 0
        nodes = 1
        out: list[str] = []
        stack: list[int | str] = [self._start]  # symbols, and beside them their tree levels
        levels = [1]
        while stack:
            item = stack.pop()
            level = levels.pop()
            if type(item) is str:
                out.append(item)
                continue
            if level > depth:
                depth = level
            n = nprod[item]
            if n == 1:
                prod = rprods[item][0]
            else:
                if pos >= limit:
                    return MapResult(None, False, limit, self.max_wraps, depth)
                prod = rprods[item][codons[pos % length] % n]
                pos += 1
            nodes += len(prod)
            if nodes > max_nodes:
                return MapResult(None, False, pos, (pos - 1) // length if pos else 0, depth)
            stack.extend(prod)
            levels.extend((level + 1,) * len(prod))
        wraps = (pos - 1) // length if pos else 0
        return MapResult("".join(out), True, pos, wraps, depth)


def map_genome(grammar: Grammar, genome: Sequence[int], max_wraps: int = DEFAULT_MAX_WRAPS
               ) -> MapResult:
    """One-off convenience; build a `Mapper` to map many genomes."""
    return Mapper(grammar, max_wraps).map(genome)


def _node_bounds(prods: list[tuple[tuple[int | str, ...], ...]], start: int
                 ) -> tuple[int, int]:
    """(nodes derived before the first codon read, most nodes one codon read can add).

    A derivation's node count is at most ``first + codons_read * per_read``: every expansion
    either reads a codon or belongs to a chain of single-production rules below the start
    symbol or below a codon-reading expansion. Counts are clipped to ``MAX_NODES_LIMIT + 1``
    (more than any cap), which also stands for a cycle of single-production rules (such a
    derivation never ends; the node cap stops it). Integers, so that 0 codons times a clipped
    count is 0 (with math.inf it would be NaN, and NaN compares False).
    """
    big = MAX_NODES_LIMIT + 1
    single = [len(ps) == 1 for ps in prods]
    free: dict[int, int] = {}  # nodes a single-production rule adds, with its chain
    for root in range(len(prods)):
        if not single[root] or root in free:
            continue
        todo, open_ = [(root, False)], set()
        while todo:  # depth-first without recursion; grammars may chain many rules
            nt, finish = todo.pop()
            kids = [s for s in prods[nt][0] if type(s) is int and single[s]]
            if finish:  # a kid still open is on a cycle: its chain never ends
                free[nt] = min(big, len(prods[nt][0]) + sum(free.get(k, big) for k in kids))
                open_.discard(nt)
            elif nt not in free and nt not in open_:
                open_.add(nt)
                todo.append((nt, True))
                todo.extend((k, False) for k in kids if k not in free and k not in open_)

    def added(prod: tuple[int | str, ...]) -> int:
        return min(big, len(prod) + sum(free[s] for s in prod if type(s) is int and single[s]))

    per_read = max((added(p) for ps in prods if len(ps) > 1 for p in ps), default=0)
    return 1 + free.get(start, 0), per_read


# --------------------------------------------------------------------------------------------
# compilation to Python functions
#
# The generated module has one function per non-terminal that lies on a cycle (they recurse);
# every other non-terminal is expanded inline in its callers. Rules of terminals only become a
# tuple lookup ``T7[nxt() % 81]``; the text an alternative writes between two calls is joined
# into one f-string. Each function returns the depth of the subtree it derived. `nxt` (the next
# codon, StopIteration when the genome and its wraps are used up) and `out` (append to the
# phenotype) are module globals of the generated code, set for each call under a lock.

_INLINE_LINES = 400  # larger acyclic rules become functions instead of being copied inline


def _fstring(parts: list[tuple[bool, str]]) -> str:
    """Source of an f-string from (is_code, text) parts; literal text escaped by hand."""
    out = ['f"']
    for is_code, text in parts:
        if is_code:
            out.append("{" + text + "}")
            continue
        for ch in text:
            if ch in "{}":
                out.append(ch * 2)
            elif ch in '"\\':
                out.append("\\" + ch)
            elif ch.isprintable():
                out.append(ch)
            else:
                out.append(f"\\U{ord(ch):08x}")
    out.append('"')
    return "".join(out)


class _Codegen:
    def __init__(self, prods: list[tuple[tuple[int | str, ...], ...]], start: int) -> None:
        self.prods = prods
        self.start = start
        n = len(prods)
        self.leaf = [all(all(type(s) is str for s in p) for p in ps) for ps in prods]
        succ = [{s for p in ps for s in p if type(s) is int} for ps in prods]
        reach: list[set[int]] = []
        for nt in range(n):  # transitive successors, grammars are small
            seen, todo = set(), list(succ[nt])
            while todo:
                x = todo.pop()
                if x not in seen:
                    seen.add(x)
                    todo.extend(succ[x])
            reach.append(seen)
        self.cyclic = [nt in reach[nt] for nt in range(n)]
        self.min_depth = self._min_depths()
        self.consts: dict[str, object] = {}
        self.functions: set[int] = set()
        self.var = 0
        self._size: dict[int, int] = {}
        self._static: dict[int, int | None] = {}

    def _min_depths(self) -> list[float]:
        d = [float("inf")] * len(self.prods)
        changed = True
        while changed:
            changed = False
            for nt, ps in enumerate(self.prods):
                best = min(1 + max((d[s] for s in p if type(s) is int), default=0) for p in ps)
                if best < d[nt]:
                    d[nt], changed = best, True
        return d

    def is_function(self, nt: int) -> bool:
        if nt == self.start or self.cyclic[nt]:
            return True
        if nt not in self._size:
            self._size[nt] = _INLINE_LINES + 1  # guard while measuring
            saved = (self.var, dict(self.consts), set(self.functions))
            self._size[nt] = len(self.expand(nt, "")[0])
            self.var, self.consts, self.functions = saved[0], saved[1], saved[2]
        return self._size[nt] > _INLINE_LINES

    def leaf_texts(self, nt: int) -> tuple[str, ...]:
        return tuple("".join(p) for p in self.prods[nt])  # type: ignore[arg-type]

    def production(self, prod: tuple[int | str, ...], indent: str,
                   prefix: tuple[tuple[bool, str], ...] = ()
                   ) -> tuple[list[str], int, list[tuple[str, float]]]:
        """Code writing one alternative, after literal `prefix` text; returns
        (lines, static depth, [(depth variable, its lower bound)])."""
        code: list[str] = []
        parts: list[tuple[bool, str]] = list(prefix)
        static = 0
        dynamic: list[tuple[str, float]] = []

        def flush() -> None:
            if parts:
                if any(is_code for is_code, _ in parts):
                    code.append(f"{indent}out({_fstring(parts)})")
                else:
                    code.append(f"{indent}out({''.join(t for _, t in parts)!r})")
                parts.clear()

        for sym in prod:
            if type(sym) is str:
                if sym:
                    parts.append((False, sym))
            elif self.leaf[sym]:
                static = max(static, 1)
                texts = self.leaf_texts(sym)
                if len(texts) == 1:
                    if texts[0]:
                        parts.append((False, texts[0]))
                else:
                    self.consts[f"T{sym}"] = texts
                    parts.append((True, f"T{sym}[nxt() % {len(texts)}]"))
            elif self.is_function(sym):
                flush()
                self.functions.add(sym)
                fixed = self.static_depth(sym)
                if fixed is None:
                    v = self.new_var()
                    code.append(f"{indent}{v} = f{sym}()")
                    dynamic.append((v, self.min_depth[sym]))
                else:
                    code.append(f"{indent}f{sym}()")
                    static = max(static, fixed)
            else:
                # literal text before an inline choice moves into its branches (one out() call
                # fewer); text that reads codons must stay before the choice's codon
                carry: tuple[tuple[bool, str], ...] = ()
                if all(not is_code for is_code, _ in parts):
                    carry = tuple(parts)
                    parts.clear()
                else:
                    flush()
                lines, depth = self.expand(sym, indent, carry)
                code += lines
                if isinstance(depth, int):
                    static = max(static, depth)
                else:
                    dynamic.append((depth, self.min_depth[sym]))
        flush()
        return code, static, dynamic

    def new_var(self) -> str:
        self.var += 1
        return f"d{self.var}"

    def depth_code(self, static: int, dynamic: list[tuple[str, float]], indent: str
                   ) -> tuple[list[str], int | str]:
        """Lines computing 1 + max(static, dynamic...); returns (lines, int or var name)."""
        if not dynamic:
            return [], static + 1
        v = dynamic[0][0]
        code = [f"{indent}if {w} > {v}: {v} = {w}" for w, _ in dynamic[1:]]
        if static > max(lb for _, lb in dynamic):
            code.append(f"{indent}if {static} > {v}: {v} = {static}")
        return code, f"{v} + 1"

    def choose(self, nt: int, indent: str, branch) -> list[str]:
        """Code reading one codon and running branch(k, indent) for production k (binary tree)."""
        n = len(self.prods[nt])
        if n == 1:
            return branch(0, indent)
        code = [f"{indent}r = nxt() % {n}"]

        def block(k: int, ind: str) -> list[str]:
            return branch(k, ind) or [f"{ind}pass"]  # a production that writes nothing

        def tree(lo: int, hi: int, ind: str) -> list[str]:
            if hi - lo == 1:
                return block(lo, ind)
            if hi - lo == 2:
                return [f"{ind}if r == {lo}:", *block(lo, ind + "    "),
                        f"{ind}else:", *block(lo + 1, ind + "    ")]
            mid = (lo + hi) // 2
            return [f"{ind}if r < {mid}:", *tree(lo, mid, ind + "    "),
                    f"{ind}else:", *tree(mid, hi, ind + "    ")]

        return code + tree(0, n, indent)

    def static_depth(self, nt: int) -> int | None:
        """Depth of every tree `nt` derives when it is always the same (None otherwise)."""
        if nt not in self._static:
            if self.cyclic[nt]:
                result: int | None = None
            elif self.leaf[nt]:
                result = 1
            else:
                depths: set[int | None] = set()
                for p in self.prods[nt]:
                    kids = [self.static_depth(s) for s in p if type(s) is int]
                    depths.add(None if None in kids else 1 + max(kids, default=0))  # type: ignore
                result = depths.pop() if len(depths) == 1 else None
            self._static[nt] = result
        return self._static[nt]

    def expand(self, nt: int, indent: str, prefix: tuple[tuple[bool, str], ...] = ()
               ) -> tuple[list[str], int | str]:
        """Inline code writing `prefix` and deriving `nt`; returns (lines, depth as int or
        variable name)."""
        fixed = self.static_depth(nt)
        if fixed is not None:
            return self.choose(
                nt, indent, lambda k, ind: self.production(self.prods[nt][k], ind, prefix)[0]
            ), fixed
        var = self.new_var()

        def branch(k: int, ind: str) -> list[str]:
            lines, static, dynamic = self.production(self.prods[nt][k], ind, prefix)
            dlines, dexpr = self.depth_code(static, dynamic, ind)
            return [*lines, *dlines, f"{ind}{var} = {dexpr}"]

        return self.choose(nt, indent, branch), var

    def function(self, nt: int) -> list[str]:
        def branch(k: int, ind: str) -> list[str]:
            lines, static, dynamic = self.production(self.prods[nt][k], ind)
            dlines, dexpr = self.depth_code(static, dynamic, ind)
            return [*lines, *dlines, f"{ind}return {dexpr}"]

        return [f"def f{nt}():", *self.choose(nt, "    ", branch)]

    def source(self) -> str:
        lines: list[str] = []
        done: set[int] = set()
        todo = [self.start]
        self.functions.add(self.start)
        while todo:
            nt = todo.pop()
            if nt in done:
                continue
            done.add(nt)
            lines += self.function(nt)
            todo += sorted(self.functions - done)
        return "\n".join(lines) + "\n"


def _compile(prods: list[tuple[tuple[int | str, ...], ...]], start: int
             ) -> tuple[dict[str, object], Callable[[], int]]:
    """(globals of the generated module, root function); see the comment above."""
    gen = _Codegen(prods, start)
    src = gen.source()
    namespace: dict[str, object] = {"nxt": None, "out": None, **gen.consts}
    exec(compile(src, "<ge-mapper>", "exec"), namespace)  # noqa: S102
    return namespace, namespace[f"f{start}"]  # type: ignore[return-value]
