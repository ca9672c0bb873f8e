"""`muybridge map GRAMMAR --genome 12,7,255`: map one genome with a grammar (thesis §3.5.3)."""

from __future__ import annotations

import argparse

from . import CommandResult, add_json_flag


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "map", help="map a genome (list of codons) to its phenotype with a BNF grammar",
        description="Map a genome to its phenotype: standard GE, codon mod number of "
                    "productions, wrapping up to --max-wraps times.",
    )
    p.add_argument("grammar", help="BNF grammar file (a template must be written first)")
    p.add_argument("--genome", required=True, metavar="C1,C2,...",
                   help="codons, comma or space separated non-negative integers")
    p.add_argument("--max-wraps", type=int, default=3, metavar="N",
                   help="times the genome may be reread from the start (default 3)")
    add_json_flag(p)
    p.set_defaults(handler=run)


MAX_GENOME_CODONS = 1_000_000  # far beyond any evolved genome (Table 8.1 starts at 200)


def parse_genome(text: str) -> list[int]:
    """Codons from `--genome` text: ASCII digits only (str.isdigit also takes '²' and Arabic
    digits), each below the codon size, at most MAX_GENOME_CODONS of them."""
    from ..errors import ConfigError
    from ..ge.mapper import DEFAULT_CODON_SIZE

    hint = "codons are non-negative integers, e.g. --genome 12,7,255"
    codons = []
    for item in text.replace(",", " ").split():
        if not (item.isascii() and item.isdigit()) or len(item) > 10 \
                or int(item) >= DEFAULT_CODON_SIZE:
            shown = item if len(item) <= 24 else item[:21] + "..."
            raise ConfigError(f"bad codon {shown!r} in --genome (a whole number 0 to "
                              f"{DEFAULT_CODON_SIZE - 1})", hint=hint)
        codons.append(int(item))
        if len(codons) > MAX_GENOME_CODONS:
            raise ConfigError(f"--genome has more than {MAX_GENOME_CODONS} codons", hint=hint)
    if not codons:
        raise ConfigError("--genome has no codons", hint=hint)
    return codons


def run(args: argparse.Namespace) -> CommandResult:
    from ..errors import ConfigError
    from ..ge import Mapper, load_grammar

    if args.max_wraps < 0:
        raise ConfigError("--max-wraps must be 0 or more")
    genome = parse_genome(args.genome)
    result = Mapper(load_grammar(args.grammar), args.max_wraps).map(genome)
    data = {k: result.to_dict()[k] for k in ("valid", "phenotype", "used_codons", "wraps",
                                             "depth")}
    lines = [
        f"valid        {'yes' if result.valid else 'no (unfinished after the last wrap)'}",
        f"used codons  {result.used_codons} of {len(genome)} (wraps {result.wraps})",
        f"depth        {result.depth}",
    ]
    if result.valid:
        lines.append("phenotype")
        lines += [f"  {line}" for line in result.phenotype.split("\n")]  # type: ignore[union-attr]
    return CommandResult(data=data, text="\n".join(lines))
