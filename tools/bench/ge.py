"""Benchmark of the GE library: mapping throughput and engine overhead per generation.

    .venv/bin/python tools/bench/ge.py [--genomes 1000] [--generations 20]

1. Genomes mapped per second with the Listing 8.1 grammar (grammars/concatenating.bnf) filled
   with 12 seed-like curves, genomes from the ramped half-and-half initialiser (Table 8.1:
   max depth 10), by each mapper: the C extension (what `Mapper.map` uses when it is built),
   one genome per call and a whole batch per call (`map_many`, as the engine maps), the
   grammar compiled to Python functions, and the reference stack loop. Baseline, same
   genomes: a bare Python loop that only reads each used codon and takes it mod 3 -- no
   mapper can beat it in pure Python. Rates are best-of-N wall clock and, beside them, per
   CPU second of this process (less sensitive to other processes on the machine).
2. Engine overhead per 75-individual generation with a trivial fitness (everything but the
   fitness call: selection, crossover, mutation, mapping, caching, statistics), with and
   without the per-generation atomic checkpoint. Baseline: mapping those 75 genomes alone.

Goals (issue 3): >= 20 000 genomes/s mapped on one core; < 50 ms overhead per generation.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np

from muybridge import GRAMMAR_DIR
from muybridge.ge import Engine, EngineConfig, Mapper, parse_grammar, ramped_half_and_half
from muybridge.ge import mapper as mapper_module
from muybridge.ge.writer import write_grammar_file

# Listing 8.1's <curve0>, then 11 made-up curves of the same shape (the real seed replaces them)
SEEDS = [
    (6.97, [(1, 7.7, -1.07), (2, 2.56, 2.97)]),
    (-12.4, [(1, 9.31, 0.42), (2, 3.08, -2.2), (3, 1.12, 0.9)]),
    (21.0, [(1, 14.2, -0.35), (2, 4.9, 1.77)]),
    (-33.5, [(1, 18.6, 2.41), (2, 7.05, -0.63), (3, 2.3, 1.4)]),
    (15.8, [(1, 22.4, -1.9), (2, 5.5, 0.31)]),
    (4.2, [(1, 11.3, 0.88), (2, 2.02, -2.75)]),
    (-8.9, [(1, 16.7, -2.6), (2, 6.61, 1.05), (3, 1.8, -0.4)]),
    (27.3, [(1, 20.1, 1.33), (2, 3.34, -1.48)]),
    (-19.6, [(1, 25.8, -0.12), (2, 8.8, 2.63), (3, 2.9, 0.7)]),
    (3.1, [(1, 4.4, 1.95), (2, 1.6, -0.84)]),
    (10.5, [(1, 6.2, -1.31), (2, 2.25, 0.57)]),
    (-2.7, [(1, 3.9, 0.64), (2, 1.15, -1.92)]),
]


def listing_8_1() -> object:
    return parse_grammar(write_grammar_file(GRAMMAR_DIR / "concatenating.bnf", curves=SEEDS))


def best_of(repeats: int, fn) -> float:
    return timed(repeats, fn)[0]


def timed(repeats: int, fn) -> tuple[float, float]:
    """(best wall-clock seconds, best CPU seconds of this process) over `repeats` calls."""
    wall = cpu = float("inf")
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def load_average() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def bare_reads(genomes: list[list[int]], used: list[int]) -> None:
    for genome, n in zip(genomes, used, strict=True):
        nxt = iter(genome * 4).__next__
        for _ in range(n):
            nxt() % 3


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--genomes", type=int, default=1000)
    ap.add_argument("--generations", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    load_start = load_average()
    grammar = listing_8_1()
    genomes = ramped_half_and_half(grammar, args.genomes, np.random.default_rng(0))
    mapper = Mapper(grammar)
    python = Mapper(grammar, native=False)
    results = [mapper.map_iterative(g) for g in genomes]
    # every mapper timed here gives the reference's results on these genomes
    assert [mapper.map(g) for g in genomes] == results == mapper.map_many(genomes)
    assert [python.map(g) for g in genomes] == results
    used = [r.used_codons for r in results]
    n = len(genomes)
    rows = [("baseline: bare Python loop reading each used codon, mod 3",
             timed(args.repeats, lambda: bare_reads(genomes, used)))]
    if mapper.backend == "c":
        rows += [
            ("Mapper.map, C extension, one genome per call",
             timed(args.repeats, lambda: [mapper.map(g) for g in genomes])),
            ("Mapper.map_many, C extension, one call for all",
             timed(args.repeats, lambda: mapper.map_many(genomes))),
        ]
    rows += [
        ("Mapper.map, grammar compiled to Python (native=False)",
         timed(args.repeats, lambda: [python.map(g) for g in genomes])),
        ("Mapper.map_iterative (reference: tables, stack)",
         timed(1, lambda: [mapper.map_iterative(g) for g in genomes])),
    ]

    def trivial(phenotypes, context):
        # costs nothing, yet scores differ, so selection and caching behave as in a real run
        return [float(zlib.crc32(p.encode()) % 1000) for p in phenotypes]

    overhead = {}
    for label, with_checkpoint in (("no checkpoint", False),
                                   ("checkpoint every generation", True)):
        with tempfile.TemporaryDirectory() as tmp:
            ck = Path(tmp) / "checkpoint.json" if with_checkpoint else None
            eng = Engine(grammar, trivial, EngineConfig(generations=args.generations, seed=3),
                         checkpoint=ck)
            eng.step()
            first = [ind.genome for ind in eng.population]
            eng.run()
        gens = eng.history[1:]  # generation 0 is initialisation
        overhead[label] = [s.seconds - s.fitness_seconds for s in gens]
    t_map75 = best_of(args.repeats * 5, lambda: mapper.map_many(first))  # as the engine does

    load_end = load_average()
    print(f"GE benchmark  python {platform.python_version()}  {platform.machine()}  "
          f"cores {os.cpu_count()}  load average (1 min) {load_start:.2f} at start, "
          f"{load_end:.2f} at end")
    if max(load_start, load_end) > 1.5:
        print("  note: load > 1.5, other processes share the cores: wall-clock rates are low; "
              "rerun when the machine is idle (the per-CPU-second column is less affected)")
    if mapper.backend == "c":
        where = Path(mapper_module._cmapper.__file__).name
        print(f"Mapper.map uses: the C extension muybridge.ge._cmapper ({where})")
    else:
        print("Mapper.map uses: the grammar compiled to Python -- the C extension "
              "muybridge.ge._cmapper is not built (run tools/setup.sh)")
    print(f"grammar: Listing 8.1 with 12 seed curves ({len(grammar.rules)} rules); {n} genomes "
          f"from ramped half-and-half (max depth 10): length mean "
          f"{statistics.mean(len(g) for g in genomes):.0f}, median "
          f"{statistics.median(len(g) for g in genomes):.0f}, max {max(map(len, genomes))}; "
          f"depth mean {statistics.mean(r.depth for r in results):.1f}")
    print()
    print(f"{'mapping (one core)':<56}{'genomes/s':>10}{'per CPU-s':>11}{'Mcodons/s':>11}"
          f"{'vs baseline':>13}")
    codons = sum(used)
    t_bare = rows[0][1][0]
    for label, (wall, cpu) in rows:
        print(f"{label:<56}{n / wall:>10,.0f}{n / cpu:>11,.0f}{codons / wall / 1e6:>11.2f}"
              f"{t_bare / wall:>12.2f}x")
    print(f"{'goal (issue 3)':<56}{20000:>10,}")
    print()
    print(f"{'engine, 75 individuals, trivial fitness':<52}{'median ms':>10}{'min ms':>9}"
          f"{'max ms':>9}")
    print(f"{'baseline: mapping 75 initial genomes alone (map_many)':<52}{t_map75 * 1e3:>10.1f}")
    for label, values in overhead.items():
        ms = sorted(v * 1e3 for v in values)
        print(f"{'overhead, ' + label:<52}{statistics.median(ms):>10.1f}{ms[0]:>9.1f}"
              f"{ms[-1]:>9.1f}")
    print(f"{'goal':<52}{'< 50':>10}")
    print("(overhead per generation: everything but the fitness call; generations 1..N; the "
          "machine's load skews maxima)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
