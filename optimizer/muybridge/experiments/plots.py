"""Fitness plots of optimisations (thesis Figs. 8.3, 8.7, 8.8: best and average fitness per
generation, averaged over runs, best on top, average below) and traversal plots (§8.4)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..plots import pyplot, save_png


def _series(history: Sequence[Any], key: str) -> tuple[np.ndarray, np.ndarray]:
    gens = np.array([s.generation if hasattr(s, "generation") else s["generation"]
                     for s in history])
    vals = np.array([getattr(s, key) if hasattr(s, key) else s[key] for s in history],
                    dtype=float)
    return gens, vals


def mean_curves(histories: Sequence[Sequence[Any]], key: str
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Generation, mean and standard error over runs of one statistic (runs of equal
    length; shorter ones end the curve)."""
    n = min(len(h) for h in histories)
    data = np.array([_series(h[:n], key)[1] for h in histories])
    gens = _series(histories[0][:n], key)[0]
    mean = data.mean(axis=0)
    err = data.std(axis=0, ddof=1) / np.sqrt(len(data)) if len(data) > 1 else np.zeros(n)
    return gens, mean, err


def fitness_png(path: str | Path, groups: Sequence[tuple[str, Any]], *, title: str = "",
                note: str = "", worst: float | None = None) -> Path:
    """Best (top) and average (bottom) fitness per generation for each group; a group is one
    run's history or a list of histories (then the mean over runs, shaded +- 1 std err)."""
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8.5, 7.5), sharex=True)
    for k, (label, runs) in enumerate(groups):
        histories = runs if runs and isinstance(runs[0], list | tuple) else [runs]
        for ax, key in ((top, "best"), (bottom, "average")):
            g, m, e = mean_curves(histories, key)
            color = f"C{k}"
            n = len(histories)
            ax.plot(g, m, color=color, lw=1.8,
                    label=f"{label} ({n} run{'s' if n != 1 else ''})" if n > 1 else label)
            if n > 1:
                ax.fill_between(g, m - e, m + e, color=color, alpha=0.18, lw=0)
    top.set_ylabel("best fitness (lower is better)")
    bottom.set_ylabel("average fitness")
    bottom.set_xlabel("generation")
    for ax in (top, bottom):
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        if worst is not None:
            ax.axhline(worst, color="#999999", lw=0.8, ls=":")
    top.legend(fontsize=8)
    top.set_title(title or "fitness")
    if note:
        fig.text(0.01, 0.005, note, fontsize=7, color="#555555", ha="left", va="bottom")
    fig.tight_layout(rect=(0, 0.02 if note else 0, 1, 1))
    return save_png(fig, path)


def traversal_png(path: str | Path, traces: Sequence[tuple[str, np.ndarray, np.ndarray]],
                  terrain: Any, finish_x: float, title: str = "") -> Path:
    """Trunk x over time per motion (§8.4, Fig. 8.9 as a graph) with the terrain profile."""
    plt = pyplot()
    fig, (ax, prof) = plt.subplots(2, 1, figsize=(8.5, 6), gridspec_kw={"height_ratios":
                                                                        [3, 1]})
    for k, (label, t, x) in enumerate(traces):
        ax.plot(t, x, color=f"C{k}", lw=1.8, label=label)
    ax.axhline(finish_x, color="#444444", ls="--", lw=0.9, label=f"finish x = {finish_x:g} m")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("thoracic centre x (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "terrain traversal")
    xs = np.linspace(-1.0, finish_x + 1.0, 600)
    prof.fill_between(xs, 0, terrain.height(xs), color="#8d6e63", alpha=0.7)
    prof.axvline(finish_x, color="#444444", ls="--", lw=0.9)
    prof.set_xlabel("x (m)")
    prof.set_ylabel("ground (m)")
    prof.set_ylim(0, max(0.2, float(np.max(terrain.height(xs))) * 1.5))
    prof.grid(True, alpha=0.3)
    fig.tight_layout()
    return save_png(fig, path)
