"""Layout views: third-angle orthographic projections of body, isolators and points.

Top view above the front view, right-side view beside it, all to the same scale:

- front view, plane x-y, seen from +z (x right, y up);
- top view, plane x-z, seen from +y (x right, z towards the front view);
- side view, plane z-y, seen from +x (z towards the front view, y up).

The body outline is the box ``body.dimensions_mm`` centred at ``body.box_center_mm``
(the CG when not given), or, without dimensions, the dashed extent of the isolators
and points. Each isolator shows its own p, q, r axes in the colours of x, y, z.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from ..core.assembly import rotation_matrix
from .figures import AXIS_COLORS
from ..core.units import MM_PER_M

__all__ = ["body_box_mm", "design_space_mm", "layout_figure"]

#: view name -> (horizontal axis, vertical axis, invert horizontal, invert vertical, title)
VIEWS = {
    "top": (0, 2, False, True, "top view, x-z (from +y)"),
    "front": (0, 1, False, False, "front view, x-y (from +z)"),
    "side": (2, 1, True, False, "side view, z-y (from +x)"),
}


def body_box_mm(project, result):
    """(lower corner (3,), upper corner (3,), from_dimensions) of the body outline [mm]."""
    body = project.model.body
    if body.dimensions_mm is not None:
        centre = np.array(body.box_center_mm if body.box_center_mm is not None else [0.0, 0.0, 0.0])
        half = np.array(body.dimensions_mm) / 2
        return centre - half, centre + half, True
    pts = np.vstack([np.array([iso.position_mm for iso in project.model.isolators]),
                     np.asarray(result.point_positions_m) * MM_PER_M])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = np.maximum(0.05 * (hi - lo).max(), 1.0)
    return lo - pad, hi + pad, False


def design_space_mm(project):
    """(boxes [(lo (3,), hi (3,))], candidates (K, 3)) of a location optimization [mm], or empty."""
    opt = project.model.optimization
    loc = None if opt is None else opt.variables.location
    if loc is None:
        return [], np.zeros((0, 3))
    boxes = [(np.array([r.x_mm[0], r.y_mm[0], r.z_mm[0]]), np.array([r.x_mm[1], r.y_mm[1], r.z_mm[1]]))
             for r in loc.regions] if loc.kind in ("continuous", "discrete") else []
    candidates = np.array(loc.candidates_mm, dtype=float).reshape(-1, 3) if loc.kind == "candidates" \
        else np.zeros((0, 3))
    return boxes, candidates


def _group_labels(items, tol):
    """[(xy, "name, name")] merging names whose projections coincide."""
    groups = []
    for xy, name in items:
        for g in groups:
            if np.hypot(*(g[0] - xy)) <= tol:
                g[1].append(name)
                break
        else:
            groups.append([np.asarray(xy, dtype=float), [name]])
    return [(g[0], ", ".join(g[1])) for g in groups]


def layout_figure(project, result, width_in=6.8, max_height_in=7.0):
    """[(Figure, caption)] with the three views and a legend."""
    iso_pos = np.array([iso.position_mm for iso in project.model.isolators], dtype=float)
    rot = rotation_matrix(np.radians(np.array([iso.orientation_deg for iso in project.model.isolators], dtype=float)))
    pts = np.asarray(result.point_positions_m) * MM_PER_M
    names = list(result.point_names)
    lo, hi, from_dims = body_box_mm(project, result)
    size = float((hi - lo).max())
    arrow = 0.14 * size
    tips = (iso_pos[:, None, :] + arrow * rot).reshape(-1, 3)  # rows of R = own axes in global
    regions, candidates = design_space_mm(project)
    every = np.vstack([lo, hi, iso_pos, tips, pts, candidates] + [np.vstack(b) for b in regions])
    span_lo, span_hi = every.min(axis=0), every.max(axis=0)
    pad = 0.1 * (span_hi - span_lo).max()
    span_lo, span_hi = span_lo - pad, span_hi + pad
    rng = span_hi - span_lo
    # one scale for all views, axes placed by hand (no layout engine: it would measure
    # every label in an extra draw): columns x | z, rows z (top view) | y (front view)
    left, gap_x, right, top, gap_y, bottom = 0.62, 0.75, 0.12, 0.25, 0.62, 0.45
    scale = (width_in - left - gap_x - right) / (rng[0] + rng[2])  # [in/mm]
    scale = min(scale, (max_height_in - top - gap_y - bottom) / (rng[2] + rng[1]))
    height = top + gap_y + bottom + scale * (rng[2] + rng[1])
    fig = Figure(figsize=(width_in, height))
    w_x, w_z, h_z, h_y = (scale * rng[k] for k in (0, 2, 2, 1))

    def place(x0, y0, w, h):
        return fig.add_axes((x0 / width_in, y0 / height, w / width_in, h / height))

    axes = {
        "top": place(left, bottom + h_y + gap_y, w_x, h_z),
        "front": place(left, bottom, w_x, h_y),
        "side": place(left + w_x + gap_x, bottom, w_z, h_y),
    }
    legend_box = (left + w_x + gap_x, bottom + h_y + gap_y, max(w_z, 1.6), h_z)
    tol = 0.015 * size
    for key, ax in axes.items():
        h, v, inv_h, inv_v, title = VIEWS[key]
        ax.set_xlim(span_lo[h], span_hi[h])
        ax.set_ylim(span_lo[v], span_hi[v])
        if inv_h:
            ax.invert_xaxis()
        if inv_v:
            ax.invert_yaxis()
        ax.grid(True, color="0.92", lw=0.4)
        ax.add_patch(Rectangle((lo[h], lo[v]), hi[h] - lo[h], hi[v] - lo[v], fill=True, facecolor="0.95",
                               edgecolor="0.35", lw=0.9, ls="-" if from_dims else "--", zorder=1))
        for r_lo, r_hi in regions:
            w, hgt = r_hi[h] - r_lo[h], r_hi[v] - r_lo[v]
            pad_r = 0.004 * size  # a zero-width side (a plane) still shows as a thin box
            ax.add_patch(Rectangle((r_lo[h] - pad_r * (w == 0), r_lo[v] - pad_r * (hgt == 0)),
                                   max(w, 2 * pad_r), max(hgt, 2 * pad_r), fill=False, edgecolor="#e07b00",
                                   lw=0.9, ls="--", zorder=2))
        if candidates.size:
            ax.scatter(candidates[:, h], candidates[:, v], marker="x", s=16, color="#e07b00", lw=0.8, zorder=3)
        for k, a in enumerate("xyz"):
            d = rot[:, k, :] * arrow  # own axis k of every isolator
            shown = np.hypot(d[:, h], d[:, v]) >= 0.15 * arrow  # not pointing into the view
            if np.any(shown):
                ax.quiver(iso_pos[shown, h], iso_pos[shown, v], d[shown, h], d[shown, v], angles="xy",
                          scale_units="xy", scale=1.0, color=AXIS_COLORS[a], units="inches", width=0.011,
                          headwidth=4.5, headlength=5.5, headaxislength=5, zorder=3)
        ax.scatter(iso_pos[:, h], iso_pos[:, v], marker="s", s=22, color="0.2", zorder=4)
        for xy, label in _group_labels([((p[h], p[v]), iso.name) for p, iso in zip(iso_pos, project.model.isolators)], tol):
            ax.annotate(label, xy, xytext=(-3, -3), textcoords="offset points", ha="right", va="top",
                        fontsize=6, color="0.15", zorder=6)
        others = [(pts[i], names[i]) for i in range(1, len(names))]  # names[0] is the CG
        ax.scatter([0], [0], marker="+", s=60, color="k", lw=1.0, zorder=5)
        if others:
            xy = np.array([p for p, _ in others])
            ax.scatter(xy[:, h], xy[:, v], marker="o", s=18, facecolor="white", edgecolor="k", lw=0.9, zorder=5)
        for xy, label in _group_labels([((0.0, 0.0), names[0])] + [((p[h], p[v]), nm) for p, nm in others], tol):
            ax.annotate(label, xy, xytext=(3, 3), textcoords="offset points", ha="left", va="bottom",
                        fontsize=6, color="k", zorder=6)
        ax.set_title(title, loc="left")
        ax.set_xlabel(f"{'xyz'[h]} [mm]")
        ax.set_ylabel(f"{'xyz'[v]} [mm]")
    legend_ax = fig.add_axes((legend_box[0] / width_in, legend_box[1] / height, legend_box[2] / width_in,
                              legend_box[3] / height))
    legend_ax.axis("off")
    handles = [
        Line2D([], [], marker="s", ls="", color="0.2", label="isolator"),
        Line2D([], [], color=AXIS_COLORS["x"], label="isolator axis p"),
        Line2D([], [], color=AXIS_COLORS["y"], label="isolator axis q"),
        Line2D([], [], color=AXIS_COLORS["z"], label="isolator axis r"),
        Line2D([], [], marker="+", ls="", color="k", markersize=8, label="CG (origin)"),
        Line2D([], [], marker="o", ls="", markerfacecolor="white", color="k", label="point of interest"),
        Rectangle((0, 0), 1, 1, facecolor="0.95", edgecolor="0.35", ls="-" if from_dims else "--",
                  label="body box" if from_dims else "extent of isolators and points"),
    ]
    if regions:
        handles.append(Rectangle((0, 0), 1, 1, fill=False, edgecolor="#e07b00", ls="--",
                                 label="location optimization region"))
    if candidates.size:
        handles.append(Line2D([], [], marker="x", ls="", color="#e07b00", label="candidate location"))
    legend_ax.legend(handles=handles, loc="upper left", fontsize=6.5)
    g = project.model.gravity_ms2
    legend_ax.text(0.0, 0.02, f"gravity [{', '.join(f'{v:g}' for v in g)}] m/s²", transform=legend_ax.transAxes,
                   fontsize=6.5, va="bottom")
    caption = ("Layout, third-angle projection to one scale: top view above the front view, right-side view "
               "beside it. " + ("Body box from body.dimensions_mm." if from_dims else
                                "The body has no dimensions in the project; the dashed box is the extent of the "
                                "isolators and points."))
    return [(fig, caption)]
