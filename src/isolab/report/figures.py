"""Analysis plots as matplotlib figures (no pyplot, no global state): vector-ready.

Every function returns ``[(Figure, caption), ...]``; the PDF report embeds them as
vector graphics. Colours are fixed per axis throughout the report: x blue, y red,
z green.
"""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, NullLocator

from ..core.excitation import AXES
from .curves import Transmissibility
from ..core.units import MM_PER_M

__all__ = ["AXIS_COLORS", "STYLE", "transmissibility_figures", "psd_figures", "mark_natural_frequencies",
           "chunks", "new_figure", "grid_figure", "top_legend", "decade_label", "minor_grid", "log_axes"]

AXIS_COLORS = {"x": "#1f5fbf", "y": "#c8102e", "z": "#2a8c3c"}
#: matplotlib rc settings of every report figure (use with matplotlib.rc_context)
STYLE = {
    "font.size": 7.5,
    "axes.titlesize": 8,
    "axes.labelsize": 7.5,
    "legend.fontsize": 6.5,
    "xtick.labelsize": 6.5,
    "ytick.labelsize": 6.5,
    "axes.linewidth": 0.6,
    "lines.linewidth": 1.0,
    "grid.linewidth": 0.4,
    "grid.color": "0.85",
    "pdf.fonttype": 42,  # embedded TrueType: text in figures stays searchable
    "svg.fonttype": "none",
    "axes.grid": True,
    "axes.grid.which": "both",
    "axes.formatter.use_mathtext": False,
    "legend.frameon": False,
}



def new_figure(width_in, height_in) -> Figure:
    return Figure(figsize=(width_in, height_in), layout="constrained")


def grid_figure(width_in, nrows, ncols, panel_height_in, *, legend=False, left=0.62, right=0.14, bottom=0.42,
                top=0.27, wgap=0.5, hgap=0.66):
    """A figure with a grid of axes placed by fixed margins [in], no layout engine.

    Constrained layout measures every tick label in an extra draw, which doubles the
    cost of log-log grids; their labels are short and known, so fixed margins do.
    ``legend`` reserves a row at the top for a figure legend (:func:`top_legend`).
    """
    top = top + (0.24 if legend else 0.0)
    height = top + bottom + nrows * panel_height_in + (nrows - 1) * hgap
    fig = Figure(figsize=(width_in, height))
    panel_w = (width_in - left - right - (ncols - 1) * wgap) / ncols
    axs = fig.subplots(nrows, ncols, squeeze=False, gridspec_kw=dict(
        left=left / width_in, right=1 - right / width_in, bottom=bottom / height, top=1 - top / height,
        wspace=wgap / panel_w, hspace=hgap / panel_height_in))
    return fig, axs


def top_legend(fig, handles, labels):
    h = fig.get_size_inches()[1]
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1 - 0.03 / h), ncol=len(labels))


def chunks(n, size):
    """Ranges of at most ``size`` items covering ``range(n)``."""
    return [range(i, min(i + size, n)) for i in range(0, n, size)]


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def decade_label(value, _pos=None) -> str:
    """Plain text for a power of ten (1, 10, 0.01, 10⁻⁵): no mathtext, fast and searchable."""
    if value <= 0:
        return ""
    e = int(round(np.log10(value)))
    if abs(np.log10(value) - e) > 1e-6:
        return ""
    if -2 <= e <= 4:
        return f"{10.0 ** e:g}"
    return "10" + str(e).translate(_SUPERSCRIPT)


def log_axes(ax):
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10, numticks=12))
        axis.set_major_formatter(FuncFormatter(decade_label))
        axis.set_minor_formatter(NullFormatter())
    # minor ticks are most of matplotlib's drawing time: none; minor_grid() draws
    # the 2..9 lines of the frequency axis as one collection instead
    ax.xaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_minor_locator(NullLocator())
    ax.grid(True, which="major", color="0.8")


def minor_grid(ax):
    """Frequency axis finish: light lines at 2..9 x each decade (one artist); on a range of
    less than two decades also labels at 2, 3 and 5 x each decade."""
    lo, hi = sorted(ax.get_xlim())
    decades = np.arange(np.floor(np.log10(lo)), np.ceil(np.log10(hi)) + 1)
    xs = (10.0 ** decades[:, None] * np.arange(2, 10)[None, :]).ravel()
    xs = xs[(xs > lo) & (xs < hi)]
    segments = [((x, 0.0), (x, 1.0)) for x in xs]
    ax.add_collection(LineCollection(segments, transform=ax.get_xaxis_transform(), colors="0.93", linewidths=0.4,
                                     zorder=0.5))
    ticks = [((x, 0.0), (x, 0.012)) for x in xs]
    ax.add_collection(LineCollection(ticks, transform=ax.get_xaxis_transform(), colors="0.3", linewidths=0.4,
                                     zorder=2.5))
    if hi / lo < 100:
        ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 3.0, 5.0), numticks=12))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos=None: f"{v:g}"))


def mark_natural_frequencies(ax, natural_hz, f_lo, f_hi, label=True):
    """Dotted lines at the natural frequencies; numbered at the top (close ones share a label)."""
    groups = []
    for k, fn in enumerate(natural_hz):
        if not (f_lo <= fn <= f_hi) or fn <= 0:
            continue
        ax.axvline(fn, color="0.45", lw=0.6, ls=":", zorder=1)
        if groups and np.log(fn / groups[-1][1][0]) < 0.08 * np.log(f_hi / f_lo):
            groups[-1][0].append(k + 1)
            groups[-1][1].append(fn)
        else:
            groups.append(([k + 1], [fn]))
    if label:
        tr = ax.get_xaxis_transform()
        for modes, freqs in groups:
            text = ",".join(map(str, modes)) if len(modes) < 3 else f"{modes[0]}-{modes[-1]}"
            ax.text(np.sqrt(freqs[0] * freqs[-1]), 0.985, text, transform=tr, ha="center", va="top", fontsize=5.5,
                    color="0.25", zorder=6, bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))


def _positive_floor(values, top, decades):
    v = np.asarray(values)
    v = v[np.isfinite(v) & (v > 0)]
    floor = top * 10.0 ** (-decades)
    return max(floor, float(v.min()) if v.size else floor)


def transmissibility_figures(trans: Transmissibility, natural_hz, input_axes, tones_hz=(), width_in=6.8,
                             max_rows=3, points=None) -> list:
    """|T_ij| per point and excited input axis, natural frequencies marked.

    Three or two input axes: one row per point, one column per input; a single input
    axis: the points side by side, two per row. ``points``: indices of the points to
    draw (default all).
    """
    f = trans.frequencies_hz
    chosen = list(range(len(trans.point_names)) if points is None else points)
    n_points = len(chosen)
    panels = [(p, j) for p in chosen for j in input_axes]
    ncols = len(input_axes) if len(input_axes) > 1 else min(2, n_points)
    out = []
    for rows in chunks(int(np.ceil(len(panels) / ncols)), max_rows):
        chunk = panels[rows.start * ncols: rows.stop * ncols]
        nrows = len(rows)
        fig, axs = grid_figure(width_in, nrows, ncols, 1.55 if ncols > 2 else 1.8, legend=True)
        for k, (p, j) in enumerate(chunk):
            r, c = divmod(k, ncols)
            ax = axs[r, c]
            log_axes(ax)
            mag = trans.magnitude[:, p, :, j]
            top = 2.0 * float(np.nanmax(trans.magnitude[:, p]))
            direct_min = _positive_floor(mag[:, j], top, 5)
            bottom = max(top * 1e-5, min(0.5 * direct_min, top * 1e-3))
            for i, a in enumerate(AXES):
                direct = i == j
                ax.plot(f, mag[:, i], color=AXIS_COLORS[a], lw=1.2 if direct else 0.8,
                        ls="-" if direct else "--", label=f"output {a}")
            ax.set_xlim(f[0], f[-1])
            ax.set_ylim(bottom, top)
            minor_grid(ax)
            mark_natural_frequencies(ax, natural_hz, f[0], f[-1])
            tones = [t for t in tones_hz if f[0] <= t <= f[-1]]
            if tones:
                ax.scatter(tones, np.zeros(len(tones)), transform=ax.get_xaxis_transform(), marker="^", s=14,
                           color="k", zorder=5, clip_on=False, label="tones")
            ax.set_title(f"{trans.point_names[p]}: input {AXES[j]}", loc="left")
            ax.set_xlabel("frequency [Hz]")
            if c == 0:
                ax.set_ylabel("|T| [-]")
        for k in range(len(chunk), nrows * ncols):
            axs.flat[k].set_visible(False)
        top_legend(fig, *axs[0, 0].get_legend_handles_labels())
        names = ", ".join(dict.fromkeys(trans.point_names[p] for p, _ in chunk))
        out.append((fig, f"Transmissibility magnitude at {names} (solid: direct term, dashed: cross terms; "
                         "dotted lines: natural frequencies, numbered by mode"
                         + ("; triangles: harmonic tones" if len(tones_hz) else "") + ")."))
    return out


def psd_figures(result, width_in=6.8, max_rows=1, envelope=None, points=None) -> list:
    """Response acceleration and displacement PSDs per point, with the input PSD.

    ``envelope`` (an AccelerationPsd, the limit of thesis Eq. 73) is drawn on the
    acceleration PSDs when given; ``points``: indices of the points to draw (default all).
    """
    r = result.random
    if r is None:
        return []
    f = r.frequencies_hz
    natural = result.modal.frequencies_hz
    chosen = list(range(len(result.point_names)) if points is None else points)
    out = []
    for part in chunks(len(chosen), max_rows):
        rows = [chosen[i] for i in part]
        fig, axs = grid_figure(width_in, len(rows), 2, 1.6, wgap=0.7, legend=True, bottom=0.56, hgap=0.8)
        for k, p in enumerate(rows):
            name = result.point_names[p]
            acc = r.acceleration_psd_g2_per_hz[:, p, :]
            disp = r.displacement_psd_m2_per_hz[:, p, :] * MM_PER_M**2
            for col, data, unit, rms, rms_unit in (
                (0, acc, "g²/Hz", r.acceleration_grms[p], "g-rms"),
                (1, disp, "mm²/Hz", r.displacement_rms_m[p] * MM_PER_M, "mm-rms"),
            ):
                ax = axs[k, col]
                log_axes(ax)
                for i, a in enumerate(AXES):
                    ax.plot(f, data[:, i], color=AXIS_COLORS[a], label=f"response {a}")
                peak = float(np.nanmax(data))
                if col == 0:
                    ax.plot(f, r.input_psd_g2_per_hz, color="k", ls="--", lw=0.9,
                            label=f"input ({r.input_grms:.4g} g-rms per excited axis)")
                    peak = max(peak, float(np.nanmax(r.input_psd_g2_per_hz)))
                    if envelope is not None:
                        fe = np.unique(np.concatenate([envelope.frequencies_hz, f]))
                        fe = fe[(fe >= max(envelope.f_min, f[0])) & (fe <= min(envelope.f_max, f[-1]))]
                        ax.plot(fe, envelope(fe), color="#e07b00", ls="-.", lw=1.0, label="limit envelope")
                top = 3.0 * peak
                ax.set_ylim(0.5 * _positive_floor(data, top, 7 if col == 0 else 8), top)
                ax.set_xlim(f[0], f[-1])
                minor_grid(ax)
                mark_natural_frequencies(ax, natural, f[0], f[-1], label=(k == 0))
                kind = "acceleration" if col == 0 else "displacement"
                ax.set_title(f"{name}: {kind} PSD", loc="left")
                ax.set_ylabel(f"PSD [{unit}]")
                ax.set_xlabel("frequency [Hz]\nRMS: " + ", ".join(f"{a} {v:.4g}" for a, v in zip(AXES, rms))
                              + f" {rms_unit}", linespacing=1.5)
        top_legend(fig, *axs[0, 0].get_legend_handles_labels())
        names = ", ".join(result.point_names[p] for p in rows)
        out.append((fig, f"Response PSDs at {names} with the input PSD (dashed, per excited axis)"
                         + ("; dash-dot: the response PSD limit envelope" if envelope is not None else "")
                         + "; RMS values under each plot; dotted lines: natural frequencies."))
    return out
