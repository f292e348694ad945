"""Shock pulses: base-acceleration shapes, their exact piecewise form, load cases, presets.

A pulse of peak ``P`` [g] and duration ``T`` [s] is one of

.. math::

    a(t) = \\begin{cases}
    P \\sin(\\pi t / T)                 & \\text{half\\_sine} \\\\
    P\\, t / T                          & \\text{terminal\\_peak\\_sawtooth (drops to 0 at } T) \\\\
    P\\, (1 - t / T)                    & \\text{initial\\_peak\\_sawtooth (jumps to } P \\text{ at } 0) \\\\
    P \\min(1, t / t_r, (T - t) / t_f)  & \\text{trapezoid} \\\\
    \\text{linear through } (t_i, a_i)  & \\text{table}
    \\end{cases}
    \\qquad 0 \\le t \\le T,

and zero outside. A table is zero before its first and after its last row (its end
values may jump); ``peak_g``, when given for a table, scales it to that peak.

:meth:`ShockPulse.segments` gives the exact piecewise form the response integrator
works on: on every segment ``[t_k, t_k+1]`` the shape is
``a0_k + a1_k (t - t_k) + A_k sin(Ω t)`` (``A_k`` non-zero only for the half-sine),
with every breakpoint (kink or jump) a node; jumps sit at nodes, the value at a
node is the right limit.

The presets (:data:`SHOCK_PRESETS`) are **typical** values in the style of
MIL-STD-810 functional and crash-hazard shocks; they are not quoted from the standard.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import ModelError
from .units import MS_PER_S, STANDARD_GRAVITY

__all__ = [
    "PULSE_KINDS",
    "POLARITIES",
    "ShockPulse",
    "PulseSegments",
    "ShockCase",
    "shock_cases",
    "ShockPreset",
    "SHOCK_PRESETS",
    "preset_pulse",
]

PULSE_KINDS = ("half_sine", "terminal_peak_sawtooth", "initial_peak_sawtooth", "trapezoid", "table")
POLARITIES = ("both", "positive", "negative")
_AXES = ("x", "y", "z")


def _ms(value_s: float) -> str:
    return f"{value_s * MS_PER_S:g} ms"


#: the most time steps of one pulse's exact piecewise form (memory: a few arrays of this length)
MAX_PULSE_STEPS = 5e6


def _finite(value, where: str, what: str = "a number") -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected {what}, got {value!r}") from None
    if not math.isfinite(x):
        raise ModelError(f"{where}: expected a finite number, got {value!r}")
    return x


@dataclass(frozen=True)
class PulseSegments:
    """Exact piecewise form of a pulse on nodes ``0 = t_0 < ... < t_K = T``.

    On segment k the acceleration is ``start_g[k] + slope_g_per_s[k] (t - t_k)
    + sine_g[k] sin(sine_rad_per_s t)`` [g].

    Attributes
    ----------
    nodes_s : (K+1,) node times [s], including every breakpoint of the shape
    start_g : (K,) value at the start of each segment (right limit) [g]
    slope_g_per_s : (K,) slope of the linear part [g/s]
    sine_g : (K,) amplitude of the sine part [g]
    sine_rad_per_s : float — angular frequency Ω of the sine part [rad/s]
    """

    nodes_s: np.ndarray
    start_g: np.ndarray
    slope_g_per_s: np.ndarray
    sine_g: np.ndarray
    sine_rad_per_s: float

    @property
    def duration_s(self) -> float:
        return float(self.nodes_s[-1])

    @property
    def has_sine(self) -> bool:
        return bool(np.any(self.sine_g != 0))

    def acceleration_g(self, t_s) -> np.ndarray:
        """The shape at times ``t_s`` [s] (any shape), zero outside ``[0, T)``, right-continuous."""
        t = np.asarray(t_s, dtype=float)
        k = np.clip(np.searchsorted(self.nodes_s, t, side="right") - 1, 0, len(self.start_g) - 1)
        tau = t - self.nodes_s[k]
        a = self.start_g[k] + self.slope_g_per_s[k] * tau + self.sine_g[k] * np.sin(self.sine_rad_per_s * t)
        return np.where((t >= 0) & (t < self.nodes_s[-1]), a, 0.0)


@dataclass(frozen=True, eq=False)
class ShockPulse:
    """One shock pulse of base acceleration (shape, peak, duration).

    Parameters
    ----------
    name : str — e.g. ``"FS-20g"``; load cases are named after it
    kind : one of :data:`PULSE_KINDS`
    peak_g : float — peak acceleration [g]; for a table optional (scales the table)
    duration_s : float — pulse duration [s]; for a table derived from its last row
    rise_s, fall_s : float — rise and fall times of a trapezoid [s] (0 gives a jump)
    time_history : (M, 2) — ``[[t_s, a_g], ...]`` rows of a table, t increasing from t_0 >= 0
    where : str — key path used in error messages, e.g. ``"excitation.shock[2]"``
    """

    name: str
    kind: str
    # None only as input: __post_init__ derives them for a table and requires them otherwise
    peak_g: float = None  # type: ignore[assignment]
    duration_s: float = None  # type: ignore[assignment]
    rise_s: float | None = None
    fall_s: float | None = None
    time_history: np.ndarray | None = None
    where: str = field(default="shock pulse", compare=False, repr=False)

    def __post_init__(self):
        w = self.where
        if not isinstance(self.name, str) or not self.name.strip():
            raise ModelError(f"{w}.name: expected a non-empty name, got {self.name!r}")
        if self.kind not in PULSE_KINDS:
            raise ModelError(f"{w}.pulse: expected one of {', '.join(PULSE_KINDS)}, got {self.kind!r}")
        if self.kind == "table":
            self._check_table()
        else:
            self._check_analytic()

    def _check_analytic(self):
        w = self.where
        if self.time_history is not None:
            raise ModelError(f"{w}.time_history: only a 'table' pulse has a time history; "
                             f"a {self.kind} is given by peak_g and duration_ms")
        if self.peak_g is None:
            raise ModelError(f"{w}.peak_g: a {self.kind} pulse needs its peak acceleration [g]")
        peak = _finite(self.peak_g, f"{w}.peak_g")
        if peak <= 0:
            raise ModelError(f"{w}.peak_g: expected a positive peak acceleration, got {peak:g} g")
        if self.duration_s is None:
            raise ModelError(f"{w}.duration_ms: a {self.kind} pulse needs its duration")
        duration = _finite(self.duration_s, f"{w}.duration_ms")
        if duration <= 0:
            raise ModelError(f"{w}.duration_ms: expected a positive duration, got {_ms(duration)}")
        object.__setattr__(self, "peak_g", peak)
        object.__setattr__(self, "duration_s", duration)
        if self.kind != "trapezoid":
            for key in ("rise_s", "fall_s"):
                if getattr(self, key) is not None:
                    raise ModelError(f"{w}.{key[:-2]}_ms: only a trapezoid pulse has a {key[:-2]} time, "
                                     f"not a {self.kind}")
            return
        for key in ("rise_s", "fall_s"):
            label = f"{w}.{key[:-2]}_ms"
            if getattr(self, key) is None:
                raise ModelError(f"{label}: a trapezoid pulse needs its {key[:-2]} time")
            value = _finite(getattr(self, key), label)
            if value < 0:
                raise ModelError(f"{label}: expected a non-negative time, got {_ms(value)}")
            object.__setattr__(self, key, value)
        if self.rise_s + self.fall_s > duration * (1 + 1e-12):
            raise ModelError(
                f"{w}.rise_ms: rise + fall ({_ms(self.rise_s)} + {_ms(self.fall_s)}) exceeds the "
                f"duration {_ms(duration)}; expected rise + fall <= duration"
            )

    def _check_table(self):
        w = self.where
        for key in ("rise_s", "fall_s"):
            if getattr(self, key) is not None:
                raise ModelError(f"{w}.{key[:-2]}_ms: only a trapezoid pulse has a {key[:-2]} time, not a table")
        if self.time_history is None:
            raise ModelError(f"{w}.time_history: a table pulse needs rows [[t_s, a_g], ...]")
        rows = _table_rows(self.time_history, f"{w}.time_history")
        span = float(rows[-1, 0])
        if self.duration_s is not None:
            duration = _finite(self.duration_s, f"{w}.duration_ms")
            if abs(duration - span) > 1e-9 * max(span, 1e-300):
                raise ModelError(f"{w}.duration_ms: a table pulse lasts as long as its time history "
                                 f"({_ms(span)}); leave duration_ms out or give {_ms(span)}, got {_ms(duration)}")
        peak_table = float(np.max(np.abs(rows[:, 1])))
        if self.peak_g is not None:
            peak = _finite(self.peak_g, f"{w}.peak_g")
            if peak < 0:
                raise ModelError(f"{w}.peak_g: expected a non-negative peak acceleration, got {peak:g} g")
            if peak > 0 and peak_table == 0:
                raise ModelError(f"{w}.peak_g: the time history is all zero and cannot be scaled to {peak:g} g")
            if peak_table > 0:
                rows = rows.copy()
                rows[:, 1] *= peak / peak_table
        rows.setflags(write=False)
        object.__setattr__(self, "time_history", rows)
        object.__setattr__(self, "peak_g", float(np.max(np.abs(rows[:, 1]))))
        object.__setattr__(self, "duration_s", span)

    def _key(self):
        table = None if self.time_history is None else self.time_history.tobytes()
        return (self.name, self.kind, self.peak_g, self.duration_s, self.rise_s, self.fall_s, table)

    def __eq__(self, other):
        return isinstance(other, ShockPulse) and self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    # ------------------------------------------------------------------ shape

    @property
    def label(self) -> str:
        """Short description, e.g. ``"20 g 11 ms terminal-peak sawtooth"``."""
        if self.time_history is not None:
            return f"table, {len(self.time_history)} rows, peak {self.peak_g:g} g, {_ms(self.duration_s)}"
        text = f"{self.peak_g:g} g {_ms(self.duration_s)} {self.kind.replace('_', ' ').replace('peak ', 'peak-')}"
        if self.rise_s is not None and self.fall_s is not None:
            text += f" (rise {_ms(self.rise_s)}, fall {_ms(self.fall_s)})"
        return text

    def _pieces(self):
        """Breakpoint pieces (t0, t1, a0, a1, sine amplitude) of the shape, sine frequency [rad/s]."""
        p, d = self.peak_g, self.duration_s
        if self.kind == "half_sine":
            return [(0.0, d, 0.0, 0.0, p)], math.pi / d
        if self.kind == "terminal_peak_sawtooth":
            return [(0.0, d, 0.0, p, 0.0)], 0.0
        if self.kind == "initial_peak_sawtooth":
            return [(0.0, d, p, 0.0, 0.0)], 0.0
        if self.kind == "trapezoid":
            r, f = self.rise_s, self.fall_s
            pieces = [(0.0, r, 0.0, p, 0.0), (r, d - f, p, p, 0.0), (d - f, d, p, 0.0, 0.0)]
            return [q for q in pieces if q[1] - q[0] > 1e-15 * d], 0.0
        rows = self.time_history
        pieces = [(0.0, rows[0, 0], 0.0, 0.0, 0.0)] if rows[0, 0] > 0 else []
        pieces += [(rows[i, 0], rows[i + 1, 0], rows[i, 1], rows[i + 1, 1], 0.0) for i in range(len(rows) - 1)]
        return pieces, 0.0

    def breakpoints_s(self) -> np.ndarray:
        """Times where the shape has a kink or a jump [s] (including 0 and the duration)."""
        pieces, _ = self._pieces()
        return np.array([pieces[0][0]] + [q[1] for q in pieces])

    def segments(self, max_step_s: float) -> PulseSegments:
        """The exact piecewise form with every segment at most ``max_step_s`` [s] long."""
        if not (max_step_s > 0 and math.isfinite(max_step_s)):
            raise ModelError(f"time step: expected a positive number of seconds, got {max_step_s!r}")
        pieces, omega = self._pieces()
        t0, t1, a0, a1, amp = (np.array(c, dtype=float) for c in zip(*pieces))
        length = t1 - t0
        steps = np.maximum(1.0, np.ceil(length / max_step_s * (1 - 1e-12)))
        if not float(steps.sum()) <= MAX_PULSE_STEPS:
            raise ModelError(
                f"{self.where}: the pulse needs {float(steps.sum()):.3g} time steps of {max_step_s * 1e3:.3g} ms "
                f"(its length {float(t1[-1] - t0[0]) * 1e3:.6g} ms against the step the natural frequencies "
                f"need); at most {MAX_PULSE_STEPS:.0e}: check the duration and its unit (ms)")
        count = steps.astype(int)
        piece = np.repeat(np.arange(len(t0)), count)
        first = np.cumsum(count) - count
        local = np.arange(piece.size) - first[piece]  # index of the segment inside its piece
        starts = t0[piece] + length[piece] * local / count[piece]
        nodes = np.append(starts, t1[-1])
        slope = (a1 - a0) / length
        start_g = a0[piece] + slope[piece] * (starts - t0[piece])
        return PulseSegments(
            nodes_s=nodes,
            start_g=start_g,
            slope_g_per_s=slope[piece],
            sine_g=amp[piece],
            sine_rad_per_s=float(omega),
        )

    def acceleration_g(self, t_s) -> np.ndarray:
        """The pulse at times ``t_s`` [s] [g]: zero before 0 and from the duration on."""
        return self.segments(self.duration_s).acceleration_g(t_s)

    @property
    def velocity_change_m_per_s(self) -> float:
        """Velocity change ∫ a dt [m/s] (the low-frequency asymptote of the undamped SRS is ω ΔV)."""
        pieces, omega = self._pieces()
        total = 0.0
        for t0, t1, a0, a1, amp in pieces:
            total += 0.5 * (a0 + a1) * (t1 - t0)
            if amp:
                total += amp * (math.cos(omega * t0) - math.cos(omega * t1)) / omega
        return total * STANDARD_GRAVITY


def _table_rows(value, where: str) -> np.ndarray:
    try:
        rows = [list(r) for r in value]
    except TypeError:
        raise ModelError(f"{where}: expected rows [[t_s, a_g], ...], got {value!r}") from None
    if len(rows) < 2:
        raise ModelError(f"{where}: expected at least 2 rows [t_s, a_g], got {len(rows)}")
    out = np.empty((len(rows), 2))
    for i, r in enumerate(rows):
        if len(r) != 2:
            raise ModelError(f"{where}[{i}]: expected a row [t_s, a_g] of 2 numbers, got {len(r)}")
        out[i, 0] = _finite(r[0], f"{where}[{i}][0]", "a time [s]")
        out[i, 1] = _finite(r[1], f"{where}[{i}][1]", "an acceleration [g]")
    if out[0, 0] < 0:
        raise ModelError(f"{where}[0][0]: expected a time >= 0 s, got {out[0, 0]:g} s")
    for i in range(1, len(out)):
        if out[i, 0] <= out[i - 1, 0]:
            raise ModelError(f"{where}[{i}][0]: times must increase, got {out[i, 0]:g} s after {out[i - 1, 0]:g} s")
    return out


# --------------------------------------------------------------------------- load cases


@dataclass(frozen=True)
class ShockCase:
    """A pulse applied along one base axis with a polarity.

    Parameters
    ----------
    name : str — e.g. ``"FS-20g x+"``
    pulse : ShockPulse
    axis : int — 0, 1, 2 for x, y, z
    polarity : +1 or -1
    """

    name: str
    pulse: ShockPulse
    axis: int
    polarity: int = 1

    def __post_init__(self):
        if not isinstance(self.pulse, ShockPulse):
            raise ModelError(f"shock case {self.name!r}: expected a ShockPulse")
        axis = self.axis
        if isinstance(axis, str):
            if axis.lower() not in _AXES:
                raise ModelError(f"shock case {self.name!r}: axis must be x, y or z, got {axis!r}")
            axis = _AXES.index(axis.lower())
        if axis not in (0, 1, 2):
            raise ModelError(f"shock case {self.name!r}: axis must be 0, 1 or 2, got {axis!r}")
        if self.polarity not in (1, -1):
            raise ModelError(f"shock case {self.name!r}: polarity must be +1 or -1, got {self.polarity!r}")
        object.__setattr__(self, "axis", int(axis))
        object.__setattr__(self, "polarity", int(self.polarity))

    @property
    def axis_name(self) -> str:
        return _AXES[self.axis]


def shock_cases(pulse: ShockPulse, axes=_AXES, polarity: str = "both") -> tuple:
    """Load cases of one pulse: each axis and polarity, named ``"<pulse> x+"``, ``"<pulse> x-"``, ...

    Parameters
    ----------
    pulse : ShockPulse — its ``where`` names the entry in messages
    axes : sequence of "x", "y", "z"
    polarity : "both", "positive" or "negative"
    """
    w = pulse.where
    if isinstance(axes, str):
        axes = [axes]
    try:
        items = [str(a).strip().lower() for a in axes]
    except TypeError:
        raise ModelError(f"{w}.axes: expected a list of axes from x, y, z") from None
    if not items:
        raise ModelError(f"{w}.axes: expected at least one of x, y, z")
    for i, a in enumerate(items):
        if a not in _AXES:
            raise ModelError(f"{w}.axes[{i}]: expected one of x, y, z, got {axes[i]!r}")
        if items.index(a) != i:
            raise ModelError(f"{w}.axes[{i}]: axis {a} is listed twice")
    if polarity not in POLARITIES:
        raise ModelError(f"{w}.polarity: expected one of {', '.join(POLARITIES)}, got {polarity!r}")
    signs = {"both": (1, -1), "positive": (1,), "negative": (-1,)}[polarity]
    return tuple(
        ShockCase(f"{pulse.name} {a}{'+' if s > 0 else '-'}", pulse, _AXES.index(a), s)
        for a in items for s in signs
    )


# --------------------------------------------------------------------------- presets


@dataclass(frozen=True)
class ShockPreset:
    """A typical pulse (not quoted from MIL-STD-810): what a test plan often asks for."""

    key: str
    title: str
    kind: str
    peak_g: float
    duration_s: float
    rise_s: float | None = None
    fall_s: float | None = None

    def pulse(self, name: str | None = None, where: str = "shock pulse") -> ShockPulse:
        return ShockPulse(name or self.title, self.kind, self.peak_g, self.duration_s, self.rise_s, self.fall_s,
                          where=where)


#: typical pulses in the style of MIL-STD-810 functional and crash-hazard shocks (labelled typical)
SHOCK_PRESETS = {
    p.key: p
    for p in (
        ShockPreset("functional_20g_11ms_sawtooth", "Functional shock 20 g 11 ms sawtooth (typical)",
                    "terminal_peak_sawtooth", 20.0, 0.011),
        ShockPreset("crash_hazard_40g_11ms_sawtooth", "Crash hazard 40 g 11 ms sawtooth (typical)",
                    "terminal_peak_sawtooth", 40.0, 0.011),
        ShockPreset("half_sine_15g_11ms", "Half-sine 15 g 11 ms (typical)", "half_sine", 15.0, 0.011),
        ShockPreset("trapezoid_30g_11ms", "Trapezoid 30 g 11 ms, 1 ms rise/fall (typical)", "trapezoid",
                    30.0, 0.011, 0.001, 0.001),
    )
}


def preset_pulse(key: str, name: str | None = None) -> ShockPulse:
    """The pulse of a preset in :data:`SHOCK_PRESETS` (named after the preset unless ``name``)."""
    if key not in SHOCK_PRESETS:
        raise ModelError(f"shock preset: expected one of {', '.join(SHOCK_PRESETS)}, got {key!r}")
    return SHOCK_PRESETS[key].pulse(name)
