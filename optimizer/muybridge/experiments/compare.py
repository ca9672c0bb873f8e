"""A study's variants compared, pair by pair, and beside the thesis (issue 18).

For every pair of variants, on each run's final best score (lower is better) and on the speed
of the search (the mean of the best score over the generations: lower = better sooner):

- the Mann-Whitney U test, two-sided (scipy; exact where the samples are small and untied);
- Cliff's delta, the effect size: P(a > b) - P(a < b) over all pairs of runs, from -1 (every
  run of a lower, i.e. better, than every run of b) to +1; |delta| < 0.147 negligible,
  < 0.33 small, < 0.474 medium, else large (Romano et al. 2006);
- Holm's step-down correction over the study's pairs, per metric (each metric is one family of
  comparisons; family-wise error 5 %).

Beside the thesis: where variants carry the thesis's numbers (`[variant.thesis]`, Table 8.2)
the report sets its average best and ordering beside ours and says, per pair, whether the
thesis's direction is reproduced (significant, same direction), contradicted (significant,
opposite) or not resolved (not significant after correction). Where the thesis states a
finding without numbers (`thesis_finding`, Tables 8.3/8.4: no speed-up) the pairs against the
control are shown with it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

ALPHA = 0.05


def cliffs_delta(a: Sequence[float], b: Sequence[float]) -> float:
    """P(a > b) - P(a < b) over every (a_i, b_j): negative when a tends lower (better)."""
    if not a or not b:
        return math.nan
    less = sum(x < y for x in a for y in b)
    more = sum(x > y for x in a for y in b)
    return (more - less) / (len(a) * len(b))


def magnitude(delta: float) -> str:
    d = abs(delta)
    if math.isnan(d):
        return "-"
    return "negligible" if d < 0.147 else "small" if d < 0.33 else "medium" if d < 0.474 \
        else "large"


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """(U of a, two-sided p); p = 1 when either sample is too small to test."""
    if len(a) < 2 or len(b) < 2:
        return math.nan, 1.0
    from scipy.stats import mannwhitneyu

    r = mannwhitneyu(list(a), list(b), alternative="two-sided", method="auto")
    return float(r.statistic), float(r.pvalue)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values, in the order given."""
    m = len(pvalues)
    order = sorted(range(m), key=lambda i: pvalues[i])
    adjusted = [1.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def speed(history: Sequence[dict[str, Any]]) -> float:
    """The mean of the best score over a run's generations (lower = better sooner)."""
    return sum(float(g["best"]) for g in history) / len(history) if history else math.nan


def pairwise(samples: dict[str, dict[str, list[float]]], pairs: Sequence[tuple[str, str]]
             ) -> list[dict[str, Any]]:
    """Every (a, b) pair on every metric of `samples` (variant -> metric -> values), Holm
    corrected over the pairs of each metric."""
    rows = []
    for metric in next(iter(samples.values()), {}):
        family = []
        for a, b in pairs:
            xa, xb = samples[a][metric], samples[b][metric]
            u, p = mann_whitney(xa, xb)
            family.append({"a": a, "b": b, "metric": metric, "n_a": len(xa), "n_b": len(xb),
                           "u": u, "p": p, "delta": cliffs_delta(xa, xb)})
        for row, adj in zip(family, holm([r["p"] for r in family]), strict=True):
            row["p_holm"] = adj
            row["significant"] = adj < ALPHA
        rows += family
    return rows


def verdict(row: dict[str, Any], thesis_a_better: bool | None) -> str:
    if thesis_a_better is None:
        return "-"
    if not row["significant"]:
        return "not resolved"
    ours_a_better = row["delta"] < 0
    return "reproduced" if ours_a_better == thesis_a_better else "contradicted"


def comparison(variants: Sequence[dict[str, Any]], histories: dict[str, list[list[dict]]],
               thesis: dict[str, dict[str, float]], control: str | None) -> dict[str, Any]:
    """The comparison of a summarised study (`suite.summarise` rows). `thesis`: variant ->
    its thesis numbers; `control`: compare every variant with this one only (else all
    pairs)."""
    names = [v["variant"] for v in variants]
    samples = {v["variant"]: {"final best": [p["best"] for p in v["per_run"]],
                              "speed": [speed(h) for h in histories[v["variant"]]]}
               for v in variants}
    pairs = [(control, n) for n in names if n != control] if control in names else \
        list(itertools.combinations(names, 2))
    rows = pairwise(samples, pairs)
    for r in rows:
        ta, tb = thesis.get(r["a"], {}), thesis.get(r["b"], {})
        known = r["metric"] == "final best" and "avg_best" in ta and "avg_best" in tb
        r["thesis_a_better"] = (ta["avg_best"] < tb["avg_best"]) if known else None
        r["verdict"] = verdict(r, r["thesis_a_better"])
    ours = sorted(names, key=lambda n: _mean(samples[n]["final best"]))
    theirs = sorted((n for n in names if "avg_best" in thesis.get(n, {})),
                    key=lambda n: thesis[n]["avg_best"])
    return {"pairs": rows, "order": ours, "thesis_order": theirs,
            "order_reproduced": bool(theirs) and [n for n in ours if n in theirs] == theirs,
            "alpha": ALPHA}


def _mean(xs: Sequence[float]) -> float:
    return sum(xs) / len(xs) if xs else math.inf


def _p(p: float) -> str:
    return "-" if math.isnan(p) else ("< 0.001" if p < 0.001 else f"{p:.3f}")


def report_lines(c: dict[str, Any], variants: Sequence[dict[str, Any]],
                 thesis: dict[str, dict[str, float]], finding: str) -> list[str]:
    """The report's "Side by side with the thesis" section."""
    label = {v["variant"]: v["label"] for v in variants}
    lines = ["## Side by side with the thesis", ""]
    if thesis:
        lines += ["| Variant | thesis: Avg. Best (Std. Err., runs) | ours: Avg. Best (Std. Err., "
                  "runs) | thesis: Avg. Avg. | ours: Avg. Avg. |", "|---|---|---|---|---|"]
        for v in variants:
            t = thesis.get(v["variant"], {})
            b, a = v["best"], v["average"]
            truns = int(t["runs"]) if "runs" in t else "-"
            lines.append(
                f"| {v['label']} | {_num(t.get('avg_best'))} ({_num(t.get('best_std_err'))}, "
                f"{truns}) | {_num(b['mean'])} ({_num(b['std_err'])}, {v['runs']}) | "
                f"{_num(t.get('avg_avg'))} | {_num(a['mean'])} |")
        order = " < ".join(label[n] for n in c["order"])
        torder = " < ".join(label[n] for n in c["thesis_order"])
        lines += ["", f"Ordering by average best: thesis {torder}; ours {order}: **"
                  + ("reproduced" if c["order_reproduced"] else "not reproduced") + "**.", ""]
    if finding:
        lines += [f"The thesis: {finding}", ""]
    lines += [f"Pairwise tests (Mann-Whitney U, two-sided; Cliff's delta < 0: the first variant "
              f"lower = better; p Holm-corrected over the pairs of each metric, "
              f"significant below {c['alpha']:g}). *final best*: each run's final best score; "
              "*speed*: each run's best score averaged over its generations (lower = better "
              "sooner).", "",
              "| pair | metric | runs | U | p | p (Holm) | Cliff's delta | thesis | verdict |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in c["pairs"]:
        thesis_says = "-" if r["thesis_a_better"] is None else (
            f"{label[r['a']]} better" if r["thesis_a_better"] else f"{label[r['b']]} better")
        lines.append(
            f"| {label[r['a']]} vs {label[r['b']]} | {r['metric']} | {r['n_a']} + {r['n_b']} "
            f"| {_num(r['u'], 1)} | {_p(r['p'])} | {_p(r['p_holm'])} | "
            f"{_num(r['delta'])} ({magnitude(r['delta'])}) | {thesis_says} | {r['verdict']} |")
    lines += ["", "Our scores are not the thesis's: another horse model (MJCF from Table B.1), "
              "another physics engine (MuJoCo, not ODE) and this study's fitness settings "
              "(see its config), so the comparison is of orderings and effects, not of "
              "absolute values.", ""]
    return lines


def _num(x: float | None, digits: int = 2) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"
