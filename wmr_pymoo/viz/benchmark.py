"""Panels of the benchmark report (one panel per problem per figure), written to PNG files."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from wmr_pymoo.viz.files import save_figure

__all__ = ["benchmark_attainment_figure", "benchmark_boxplot_figure", "benchmark_convergence_figure"]


def _panel_grid(n: int, ncols: int = 5, size=(3.2, 2.6)):
    ncols = max(1, min(ncols, n))
    nrows = max(1, -(-n // ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()


def _panels(n: int, algorithms, labels: dict | None):
    """``(labels, names, colors, fig, axes)`` of a figure of ``n`` panels: the algorithm names in order
    of appearance (``algorithms`` may repeat them), one tab20 colour each, and the panel grid."""
    names = list(dict.fromkeys(algorithms))
    cmap = plt.get_cmap("tab20")
    fig, axes = _panel_grid(n)
    return labels or {}, names, {a: cmap(i % 20) for i, a in enumerate(names)}, fig, axes


def benchmark_convergence_figure(curves: dict, path, labels: dict | None = None) -> Path:
    """One panel per problem: median hypervolume against evaluations, one line per algorithm.

    ``curves``: problem -> algorithm -> (n_eval list, median HV list).
    """
    labels, names, colors, fig, axes = _panels(len(curves), (a for c in curves.values() for a in c), labels)
    for ax, (prob, per_alg) in zip(axes, curves.items()):
        for a, (x, y) in per_alg.items():
            lw = 2.2 if a == "hmode" else 1.1
            ax.plot(x, y, color=colors[a], lw=lw, label=labels.get(a, a))
        ax.set_title(prob, fontsize=9)
        ax.set_xlabel("evaluations", fontsize=8)
        ax.set_ylabel("median HV", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    handles = [plt.Line2D([], [], color=colors[a], lw=2.2 if a == "hmode" else 1.1, label=labels.get(a, a))
               for a in names]
    fig.legend(handles=handles, loc="lower center", ncol=min(7, len(names)), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, -0.02 - 0.03 * (len(names) > 7)))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return save_figure(fig, path)


def benchmark_boxplot_figure(values: dict, path, labels: dict | None = None, ylabel: str = "",
                             log: bool = False) -> Path:
    """One panel per problem: box plot of the per-seed values of each algorithm.

    ``values``: problem -> algorithm -> list of values; non-finite values (IGD+ of a run without a
    feasible point) are left out, and an algorithm with none is shown as an empty slot; with
    ``log`` values <= 0 are left out too.
    """
    labels, names, colors, fig, axes = _panels(len(values), (a for c in values.values() for a in c), labels)
    for ax, (prob, per_alg) in zip(axes, values.items()):
        algs = list(per_alg)
        data = []
        for a in algs:
            v = np.asarray([x for x in per_alg[a] if x is not None], dtype=float)
            v = v[np.isfinite(v)]
            if log:
                v = v[v > 0]
            data.append(v if len(v) else np.array([np.nan]))
        bp = ax.boxplot(data, patch_artist=True, widths=0.6, showfliers=True,
                        flierprops={"markersize": 2})
        for patch, a in zip(bp["boxes"], algs):
            patch.set_facecolor(colors[a])
            patch.set_alpha(0.8)
        ax.set_xticks(range(1, len(algs) + 1))
        ax.set_xticklabels([labels.get(a, a) for a in algs], rotation=75, fontsize=6)
        if log and any(np.isfinite(d).any() for d in data):
            ax.set_yscale("log")
        ax.set_title(prob, fontsize=9)
        ax.set_ylabel(ylabel, fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return save_figure(fig, path)


def benchmark_attainment_figure(data: dict, path, labels: dict | None = None, show=("hmode", "mode",
                                "nsga2_paper", "nsga2", "smsemoa")) -> Path:
    """One panel per problem: median empirical attainment surfaces (staircases) of some algorithms.

    ``data``: problem -> {"surfaces": algorithm -> (n, 2) points, "reference": (m, 2) or None}.
    Only the algorithms in ``show`` are drawn (all of them if none of ``show`` is present).
    """
    labels, names, colors, fig, axes = _panels(len(data), (a for d in data.values() for a in d["surfaces"]), labels)
    for ax, (prob, d) in zip(axes, data.items()):
        ref = d.get("reference")
        if ref is not None and len(ref):
            r = np.asarray(ref)
            ax.plot(r[:, 0], r[:, 1], ".", color="0.6", ms=2, label="reference front")
        surf = {a: s for a, s in d["surfaces"].items() if a in show} or d["surfaces"]
        for a, S in surf.items():
            S = np.asarray(S, dtype=float).reshape(-1, 2)
            if not len(S):
                continue
            S = S[np.argsort(S[:, 0])]
            ax.step(S[:, 0], S[:, 1], where="post", color=colors[a], lw=1.4 if a == "hmode" else 1.0,
                    label=labels.get(a, a))
        ax.set_title(prob, fontsize=9)
        ax.set_xlabel("f1", fontsize=8)
        ax.set_ylabel("f2", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    return save_figure(fig, path)
