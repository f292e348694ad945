"""Monte Carlo plots: scatter of the samples with the nominal design, PSD envelopes."""

from __future__ import annotations

import numpy as np

from ..core.excitation import AXES
from .figures import (AXIS_COLORS, log_axes, chunks, grid_figure, mark_natural_frequencies, minor_grid, new_figure,
                      top_legend)
from .montecarlo_tables import QUANTITY_DISPLAY, display_stats

__all__ = ["montecarlo_figures", "scatter_panel"]

#: at most this many samples are drawn as dots (the statistics use all)
MAX_DOTS = 2000


def _samples(mc, key, scale):
    values = (getattr(mc, "per_sample", None) or {}).get(key)
    if values is None:
        return None
    v = np.asarray(values, dtype=float)
    valid = getattr(mc, "valid", None)
    if valid is not None and len(valid) == v.shape[0]:
        v = v[np.asarray(valid, dtype=bool)]
    return v.reshape(v.shape[0], -1)[:MAX_DOTS] * scale


def scatter_panel(ax, labels, stats, samples, unit, title, seed=0):
    """Per item: sample dots (jittered), 5-95 % bar, min-max line, median tick, nominal diamond."""
    x = np.arange(len(labels))
    if samples is not None and samples.size:
        rng = np.random.default_rng(seed)  # jitter only; fixed so the plot is reproducible
        jitter = rng.uniform(-0.18, 0.18, size=samples.shape)
        ax.scatter((x[None, :] + jitter).ravel(), samples.ravel(), s=2.5, color="0.55", alpha=0.45, lw=0,
                   zorder=2, label="samples", rasterized=False)
    ax.vlines(x, stats["minimum"], stats["maximum"], color="#1f5fbf", lw=0.8, zorder=3, label="min-max")
    ax.vlines(x, stats["p5"], stats["p95"], color="#1f5fbf", lw=3.5, alpha=0.45, zorder=3, label="5-95 %")
    ax.scatter(x, stats["median"], marker="_", s=90, color="k", lw=1.1, zorder=4, label="median")
    ax.scatter(x, stats["nominal"], marker="D", s=14, color="#c8102e", zorder=5, label="nominal")
    ax.set_xticks(x, labels, rotation=0 if len(labels) <= 6 else 45, ha="center" if len(labels) <= 6 else "right")
    ax.set_xlim(-0.6, len(labels) - 0.4)
    ax.set_ylabel(f"[{unit}]")
    ax.set_title(title, loc="left")
    ax.grid(True, axis="y")
    ax.grid(False, axis="x")


def _panel(ax, mc, key, select=None, title=None):
    got = display_stats(mc, key)
    if got is None:
        return False
    labels, stats = got
    name, unit, scale = QUANTITY_DISPLAY[key]
    samples = _samples(mc, key, scale)
    if select is not None:
        labels = [labels[i] for i in select]
        stats = {k: v[select] for k, v in stats.items()}
        samples = None if samples is None else samples[:, select]
    scatter_panel(ax, labels, stats, samples, unit.replace("^2", "²"), title or name)
    return True


def _gravity_axis(mc):
    stats = (getattr(mc, "stats", None) or {}).get("static_deflection_m")
    if stats is None:
        return 1
    nominal = np.abs(np.asarray(stats.nominal, dtype=float)).reshape(-1, 3)
    return int(np.argmax(nominal.sum(axis=0)))


def montecarlo_figures(mc, width_in=6.8, max_points=None) -> list:
    """[(Figure, caption)]: frequencies and sag, responses, PSD envelopes (of the first
    ``max_points`` reported points when given)."""
    if mc is None:
        return []
    n_points = len(getattr(mc, "point_names", None) or [])
    shown = n_points if max_points is None else min(n_points, int(max_points))
    per_point = None if shown >= n_points else list(range(3 * shown))
    n = getattr(mc, "samples", "?")
    out = []
    stats = getattr(mc, "stats", None) or {}
    if "frequencies_hz" in stats:
        fig = new_figure(width_in, 2.6)
        a1, a2 = fig.subplots(1, 2, width_ratios=[1, 1.2])
        _panel(a1, mc, "frequencies_hz")
        axis = _gravity_axis(mc)
        if "static_deflection_m" in stats:
            n_iso = np.asarray(stats["static_deflection_m"].nominal).reshape(-1, 3).shape[0]
            _panel(a2, mc, "static_deflection_m", select=[3 * i + axis for i in range(n_iso)],
                   title=f"static isolator deflection along {AXES[axis]}")
        else:
            a2.set_visible(False)
        handles, labels = a1.get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside upper center", ncol=len(labels))
        out.append((fig, f"Monte Carlo, {n} samples: natural frequencies and static isolator deflection "
                         "(dots: samples; bar: 5-95 %; line: min-max; tick: median; diamond: nominal design)."))
    rows = [k for k in (("random_acceleration_grms", "random_displacement_rms_m"),
                        ("harmonic_acceleration_sum_g", "harmonic_displacement_sum_m")) if k[0] in stats]
    if rows:
        fig = new_figure(width_in, 0.5 + 2.4 * len(rows))
        axs = fig.subplots(len(rows), 2, squeeze=False)
        for r, keys in enumerate(rows):
            for c, key in enumerate(keys):
                if not _panel(axs[r, c], mc, key, select=per_point):
                    axs[r, c].set_visible(False)
        out.append((fig, f"Monte Carlo, {n} samples: response at each point and axis "
                         "(random RMS; harmonic amplitudes summed over the tones); symbols as above."))
    keys = [k for k in ("random_isolator_deflection_3sigma_m", "harmonic_isolator_deflection_sum_m") if k in stats]
    if keys:
        fig = new_figure(width_in, 2.9)
        axs = fig.subplots(1, 2, squeeze=False)[0]
        for ax, key in zip(axs, keys):
            _panel(ax, mc, key)
        for ax in axs[len(keys):]:
            ax.set_visible(False)
        out.append((fig, f"Monte Carlo, {n} samples: dynamic isolator deflection (relative motion across each "
                         "isolator, global axes: the sway space to leave free; random 3-sigma = 3 x RMS; harmonic "
                         "amplitudes summed over the tones); symbols as above."))
    env = getattr(mc, "psd_envelope", None)
    if env is not None:
        out.extend(_envelope_figures(mc, env, width_in, shown))
    return out


def _resample_loglog(f_from, s_from, f_to):
    """The input PSD on another grid: log-log interpolation, exact because the nominal
    grid holds every breakpoint of the (power-law) PSD; zero outside its range."""
    f_from, s_from, f_to = (np.asarray(a, dtype=float) for a in (f_from, s_from, f_to))
    positive = s_from > 0
    if positive.sum() < 2:
        return None
    fp, sp = f_from[positive], s_from[positive]
    out = np.exp(np.interp(np.log(f_to), np.log(fp), np.log(sp)))
    out[(f_to < fp[0]) | (f_to > fp[-1])] = 0.0
    return out


def _envelope_figures(mc, env, width_in, shown=None):
    f = np.asarray(env.frequencies_hz, dtype=float)
    lo = np.asarray(env.acceleration_min_g2_per_hz)
    med = np.asarray(env.acceleration_median_g2_per_hz)
    hi = np.asarray(env.acceleration_max_g2_per_hz)
    nom = np.asarray(env.nominal_acceleration_g2_per_hz)
    names = list(getattr(mc, "point_names", [])) or [f"point {i + 1}" for i in range(lo.shape[1])]
    nominal = getattr(mc, "nominal", None)
    natural = nominal.modal.frequencies_hz if nominal is not None else ()
    input_psd = None
    if nominal is not None and nominal.random is not None:
        input_psd = _resample_loglog(nominal.random.frequencies_hz, nominal.random.input_psd_g2_per_hz, f)
    out = []
    for rows in chunks(len(names) if shown is None else min(shown, len(names)), 3):
        fig, axs = grid_figure(width_in, len(rows), 3, 1.5, legend=True)
        for r, p in enumerate(rows):
            for i, a in enumerate(AXES):
                ax = axs[r, i]
                log_axes(ax)
                ax.fill_between(f, np.maximum(lo[:, p, i], 1e-300), hi[:, p, i], color=AXIS_COLORS[a], alpha=0.22,
                                lw=0, label="min-max")
                ax.plot(f, med[:, p, i], color=AXIS_COLORS[a], lw=0.8, ls="--", label="median")
                ax.plot(f, nom[:, p, i], color="k", lw=0.8, label="nominal")
                top = 3.0 * float(np.nanmax(hi[:, p, :]))
                if input_psd is not None:
                    ax.plot(f, input_psd, color="0.4", lw=0.7, ls=":", label="input")
                    top = max(top, 3.0 * float(np.nanmax(input_psd)))
                floor = top * 1e-7
                ax.set_ylim(max(floor, 0.5 * float(np.nanmin(np.where(lo[:, p, i] > 0, lo[:, p, i], np.inf)))), top)
                ax.set_xlim(f[0], f[-1])
                minor_grid(ax)
                mark_natural_frequencies(ax, natural, f[0], f[-1], label=False)
                ax.set_title(f"{names[p]}: {a}", loc="left")
                if i == 0:
                    ax.set_ylabel("PSD [g²/Hz]")
                ax.set_xlabel("frequency [Hz]")
        top_legend(fig, *axs[0, 0].get_legend_handles_labels())
        out.append((fig, "Monte Carlo response acceleration PSD envelopes at "
                         + ", ".join(names[p] for p in rows)
                         + f" (band: min-max over all samples; dashed: median over {getattr(env, 'median_samples', '?')} "
                           "samples; black: nominal design; dotted: input)."))
    return out
