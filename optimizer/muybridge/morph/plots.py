"""Figures of the spring-damper study (thesis Fig. 9.6-9.8) and the retargeting series.

Scores are plotted on a log axis: the graded worst classes (10000-20000) and valid scores of a
few hundred would otherwise flatten each other.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..plots import pyplot, save_png

_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


def _series(history: Sequence[Mapping[str, Any]], key: str) -> np.ndarray:
    return np.array([np.nan if h.get(key) is None else float(h[key]) for h in history])


def _stack(histories: Sequence[Sequence[Mapping[str, Any]]], key: str) -> np.ndarray:
    n = min(len(h) for h in histories)
    return np.array([_series(h[:n], key) for h in histories])


def runs_figure(path: Path, models: Mapping[str, Sequence[Sequence[Mapping[str, Any]]]],
                title: str) -> Path:
    """Fig. 9.6: best and average fitness per generation of every run, per model."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for (label, runs), colour in zip(models.items(), _COLOURS, strict=False):
        for k, history in enumerate(runs):
            g = _series(history, "generation")
            axes[0].plot(g, _series(history, "best"), color=colour, alpha=0.55, lw=1,
                         label=label if k == 0 else None)
            axes[1].plot(g, _series(history, "average"), color=colour, alpha=0.55, lw=1,
                         label=label if k == 0 else None)
    for ax, what in zip(axes, ("best", "average"), strict=True):
        ax.set_yscale("log")
        ax.set_xlabel("generation")
        ax.set_title(f"{what} fitness, every run")
        ax.grid(alpha=0.3, which="both")
        ax.legend()
    axes[0].set_ylabel("fitness (lower is better)")
    fig.suptitle(title)
    return save_png(fig, path)


def mean_figure(path: Path, models: Mapping[str, Sequence[Sequence[Mapping[str, Any]]]],
                title: str, markers: Mapping[str, float] | None = None,
                marker_label: str = "averaged coefficients") -> Path:
    """Fig. 9.7: best and average fitness averaged over the runs, the runs' range shaded;
    `markers` (per model) a horizontal line, e.g. the averaged coefficients' score."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for (label, runs), colour in zip(models.items(), _COLOURS, strict=False):
        for ax, key in zip(axes, ("best", "average"), strict=True):
            data = _stack(runs, key)
            g = np.arange(data.shape[1])
            mean = np.nanmean(data, axis=0)
            ax.plot(g, mean, color=colour, lw=1.6, label=f"{label} (mean of {len(runs)})")
            # the runs' range, not +- sd: mean - sd goes below zero on a log axis
            ax.fill_between(g, np.nanmin(data, axis=0), np.nanmax(data, axis=0),
                            color=colour, alpha=0.15)
            if markers and label in markers and key == "best":
                ax.axhline(markers[label], color=colour, ls="--", lw=1,
                           label=f"{label}: {marker_label}")
    for ax, what in zip(axes, ("best", "average"), strict=True):
        ax.set_yscale("log")
        ax.set_xlabel("generation")
        ax.set_title(f"{what} fitness, mean over runs (range shaded)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("fitness (lower is better)")
    fig.suptitle(title)
    return save_png(fig, path)


def comparison_figure(path: Path, curves: Mapping[str, Sequence[Sequence[Mapping[str, Any]]]],
                      title: str) -> Path:
    """Fig. 9.8: mean best and average per generation of several approaches (e.g.
    "model I sequential", "model I parallel"), one line style per approach."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for i, (label, runs) in enumerate(curves.items()):
        colour = _COLOURS[(i // 2) % len(_COLOURS)]
        style = "-" if i % 2 == 0 else "--"
        for ax, key in zip(axes, ("best", "average"), strict=True):
            data = _stack(runs, key)
            ax.plot(np.arange(data.shape[1]), np.nanmean(data, axis=0), color=colour,
                    ls=style, lw=1.6, label=label)
    for ax, what in zip(axes, ("best", "average"), strict=True):
        ax.set_yscale("log")
        ax.set_xlabel("generation of the motion optimisation")
        ax.set_title(f"{what} fitness, averaged over runs")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("fitness (lower is better)")
    fig.suptitle(title)
    return save_png(fig, path)


def retarget_figure(path: Path, rows: Sequence[Mapping[str, Any]], title: str) -> Path:
    """Per hybrid: fitness, duty factor and stride errors of the retargeted motion."""
    plt = pyplot()
    t = [r["t"] for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    axes[0].plot(t, [r["fitness"] for r in rows], "o-")
    axes[0].set_yscale("log")
    axes[0].set_title("best fitness")
    for key, style in (("duty_fore_error", "o-"), ("duty_hind_error", "s--")):
        axes[1].plot(t, [100 * r[key] if r.get(key) is not None else np.nan for r in rows],
                     style, label=key.replace("_error", ""))
    for key, style in (("stride_fore_error", "o-"), ("stride_hind_error", "s--")):
        axes[2].plot(t, [100 * r[key] if r.get(key) is not None else np.nan for r in rows],
                     style, label=key.replace("_error", ""))
    axes[1].set_title("duty factor error (%)")
    axes[2].set_title("stride length error (%)")
    for ax in axes:
        ax.set_xlabel("hybrid (0 horse, 1 dog)")
        ax.grid(alpha=0.3)
    for ax in axes[1:]:
        ax.legend(fontsize=8)
        ax.axhline(0, color="black", lw=0.8)
    for r, x in zip(rows, t, strict=True):
        if not r.get("valid"):
            axes[0].annotate("invalid", (x, r["fitness"]), fontsize=7, color="red")
    fig.suptitle(title)
    return save_png(fig, path)
