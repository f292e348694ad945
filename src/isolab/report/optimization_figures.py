"""Optimization plots: convergence history and the design before and after."""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

from ..core.excitation import AXES
from ..core.units import MM_PER_M
from .figures import AXIS_COLORS, new_figure
from .optimization_tables import objective_before

__all__ = ["optimization_figures", "pareto_figure"]


def _convergence(opt, width_in):
    history = list(opt.history)
    if not history:
        return None
    unit = opt.objective_unit
    ev = np.array([h["evaluations"] for h in history], dtype=float)
    obj = np.array([h["best_objective"] for h in history], dtype=float)
    violated = np.array([h["violated"] for h in history], dtype=float)
    phases = [h["phase"] for h in history]
    fig = new_figure(width_in, 2.5)
    ax = fig.subplots()
    # the objective of the best design so far (the penalised score that ranks designs in the
    # global phase is an internal number: not drawn)
    ax.step(ev, obj, where="post", color="#1f5fbf", lw=1.1, label="objective of the best design so far")
    ax.plot(ev, obj, ls="", marker="o", ms=2, color="#1f5fbf")
    change = [i for i in range(1, len(phases)) if phases[i] != phases[i - 1]]
    for i in change:
        ax.axvline(ev[i], color="0.5", ls=":", lw=0.8)
        ax.text(ev[i], 0.98, f" {phases[i]}", transform=ax.get_xaxis_transform(), va="top", fontsize=6, color="0.3")
    ax.set_xlabel("designs evaluated")
    ax.set_ylabel(f"objective [{unit}]")
    ax.set_title(f"convergence ({phases[0] if phases else ''} search first)", loc="left")
    if np.any(violated > 0):
        ax2 = ax.twinx()
        ax2.step(ev, violated, where="post", color="#c8102e", lw=0.8, ls="--", label="limits violated by it")
        ax2.set_ylabel("violated limits", color="#c8102e")
        ax2.set_ylim(-0.2, max(violated.max(), 1) + 0.5)
        ax2.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax2.grid(False)
        h2, l2 = ax2.get_legend_handles_labels()
    else:
        h2, l2 = [], []
    h1, l1 = ax.get_legend_handles_labels()
    fig.legend(h1 + h2, l1 + l2, loc="outside upper center", ncol=2)
    return fig, ("Optimization convergence: best design so far against the number of designs evaluated "
                 "(dotted lines: phase changes).")


def _before_after(project, result, opt, width_in):
    after = opt.analysis
    problem = opt.problem
    if after is None:
        return None
    fig = new_figure(width_in, 2.6)
    a1, a2 = fig.subplots(1, 2, width_ratios=[1, 1.6])
    modes = np.arange(1, 7)
    a1.plot(modes - 0.08, result.modal.frequencies_hz, "o", color="0.5", ms=4, label="before")
    a1.plot(modes + 0.08, after.modal.frequencies_hz, "s", color="#1f5fbf", ms=4, label="after")
    a1.set_xticks(modes)
    a1.set_xlabel("mode")
    a1.set_ylabel("natural frequency [Hz]")
    a1.set_title("natural frequencies", loc="left")
    a1.legend(loc="upper left")
    excitation = problem.excitation
    quantity = problem.quantity
    pick = None
    if excitation == "random" and result.random is not None and after.random is not None:
        if quantity == "acceleration":
            pick = (result.random.acceleration_grms, after.random.acceleration_grms, "random RMS acceleration", "g-rms")
        else:
            pick = (result.random.displacement_rms_m * MM_PER_M, after.random.displacement_rms_m * MM_PER_M,
                    "random RMS displacement", "mm-rms")
    elif result.harmonic is not None and after.harmonic is not None:
        if quantity == "acceleration":
            pick = (result.harmonic.acceleration_sum_g, after.harmonic.acceleration_sum_g,
                    "harmonic acceleration, sum over tones", "g")
        else:
            pick = (result.harmonic.displacement_sum_m * MM_PER_M, after.harmonic.displacement_sum_m * MM_PER_M,
                    "harmonic displacement, sum over tones", "mm")
    if pick is None:
        a2.set_visible(False)
    else:
        before_v, after_v, title, unit = pick
        names = list(result.point_names)
        x = np.arange(len(names))
        w = 0.13
        for i, a in enumerate(AXES):
            off = (i - 1) * 2.2 * w
            a2.bar(x + off - w / 2, before_v[:, i], w, color=AXIS_COLORS[a], alpha=0.35, edgecolor=AXIS_COLORS[a],
                   lw=0.5, label=f"{a} before")
            a2.bar(x + off + w / 2, after_v[:, i], w, color=AXIS_COLORS[a], label=f"{a} after")
        a2.set_xticks(x, names)
        a2.set_ylabel(f"[{unit}]")
        a2.set_title(title + " (objective quantity)", loc="left")
        a2.grid(False, axis="x")
        a2.legend(ncol=3, loc="upper right", fontsize=6)
        top = max(float(np.max(before_v)), float(np.max(after_v)))
        a2.set_ylim(0, top * 1.45)
    b = objective_before(opt, result)
    a = opt.objective
    unit = opt.objective_unit
    text = "Design before (pale) and after (solid) the optimization"
    text += f"; objective {b:.4g} -> {a:.4g} {unit}"
    return fig, text + "."


def pareto_figure(front, width_in=6.8, selected=None):
    """The trade-off front: objective against the second quantity, dropped points grey."""
    fig = new_figure(width_in, 2.6)
    ax = fig.subplots()
    q = [p.second for p in front.points]
    f = [p.objective for p in front.points]
    ax.plot(q, f, color="#1f5fbf", lw=1.1, marker="o", ms=4, label="non-dominated (re-optimised, checked)")
    for i, (a, b) in enumerate(zip(q, f)):
        ax.annotate(f"{i + 1}", (a, b), textcoords="offset points", xytext=(4, 4), fontsize=6, color="0.25")
    drop = [(p.second, p.objective) for p, _ in front.dropped if np.isfinite(p.objective) and np.isfinite(p.second)]
    if drop:
        ax.plot(*zip(*drop), ls="", marker="x", ms=4, color="0.55", label="dropped (dominated or infeasible)")
    if selected is not None and 0 <= selected < len(q):
        ax.plot([q[selected]], [f[selected]], ls="", marker="o", ms=9, mfc="none", mec="#c8102e", mew=1.5)
    ax.set_xlabel(f"{front.second_label} [{front.second_unit}]")
    ax.set_ylabel(f"objective [{front.objective_unit}]")
    ax.set_title("trade-off front", loc="left")
    ax.legend(loc="upper right", fontsize=6)
    return fig


def optimization_figures(project, result, opt, width_in=6.8) -> list:
    if opt is None:
        return []
    out = []
    if opt.get("pareto") is not None and opt.pareto.points:
        front = opt.pareto
        out.append((pareto_figure(front, width_in), f"Trade-off front: the objective against {front.second_label}, "
                    "each point the optimum under a bound on it (numbers: the rows of the front's table)."))
    for item in (_convergence(opt, width_in), _before_after(project, result, opt, width_in)):
        if item is not None:
            out.append(item)
    return out
