"""Vibration profiles: sine-tone lists, PSD tables, sine on random, parametric generators.

A *profile* is what the platform does to the equipment's mounting points: a list of
sine tones (:class:`~isolab.core.excitation.Tone`), a base-acceleration PSD
(:class:`~isolab.core.psd.AccelerationPsd`, log-log between breakpoints, exact
overall grms), or both at once (:class:`SineOnRandom`).

The generators build profiles in the style of the MIL-STD-810 operational profiles
for installed equipment from a few physical parameters, every one of them explicit
and editable:

- :class:`HelicopterProfile` — tones at 1P, nP, 2nP, 3nP of the main and the tail
  rotor (rotor speed P [Hz], n blades), one amplitude per tone, optional broadband;
- :class:`PropellerProfile` — a broadband level plus log-log triangular peaks at the
  blade-passage frequency ``f0 = blades · rpm / 60`` and its harmonics;
- :class:`JetProfile` — a broadband PSD given by editable breakpoints.

The standard's own tables were not available: every built-in default is a
**typical** value (several are the values the thesis uses), never a quotation of
the standard; override them for a real specification.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import ModelError
from .excitation import AXES, HarmonicExcitation, RandomExcitation, Tone, displacement_m_from_acceleration
from .psd import AccelerationPsd

__all__ = [
    "SineOnRandom",
    "HelicopterProfile",
    "PropellerProfile",
    "JetProfile",
    "tones_from_acceleration",
    "tones_from_displacement",
    "tone_table",
    "psd_from_db_per_octave",
    "TYPICAL_NOTE",
]

#: the label every built-in default carries
TYPICAL_NOTE = "typical values (not quoted from MIL-STD-810); override them for a real specification"


# --------------------------------------------------------------------------- tones


def _frequencies(values, where):
    try:
        f = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected frequencies [Hz] as numbers") from None
    bad = ~np.isfinite(f) | (f <= 0)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ModelError(f"{where}[{i}]: expected a positive frequency [Hz], got {f[i]!r}")
    return f


def _amplitudes(values, n, where, unit):
    try:
        a = np.broadcast_to(np.asarray(values, dtype=float), (n,)).astype(float)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected {n} amplitudes [{unit}]") from None
    bad = ~np.isfinite(a) | (a < 0)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ModelError(f"{where}[{i}]: expected a non-negative amplitude [{unit}], got {a[i]!r}")
    return a


def tones_from_acceleration(frequencies_hz, acceleration_g) -> tuple:
    """Tones from frequencies [Hz] and acceleration amplitudes [g] (a scalar applies to all)."""
    f = _frequencies(frequencies_hz, "tones.frequency_hz")
    a = _amplitudes(acceleration_g, f.size, "tones.acceleration_g", "g")
    return tuple(Tone(float(fi), float(ai)) for fi, ai in zip(f, a))


def tones_from_displacement(frequencies_hz, displacement_m) -> tuple:
    """Tones from frequencies [Hz] and displacement amplitudes [m] (a scalar applies to all).

    The acceleration amplitude is ``a = d (2 pi f)^2 / g0`` [g].
    """
    f = _frequencies(frequencies_hz, "tones.frequency_hz")
    d = _amplitudes(displacement_m, f.size, "tones.displacement_m", "m")
    return tuple(Tone.from_displacement(float(fi), float(di)) for fi, di in zip(f, d))


def tone_table(tones) -> dict:
    """Columns of a tone list: ``frequency_hz``, ``acceleration_g``, ``displacement_m`` (T,) arrays."""
    f = np.array([t.frequency_hz for t in tones], dtype=float)
    a = np.array([t.acceleration_g for t in tones], dtype=float)
    return {
        "frequency_hz": f,
        "acceleration_g": a,
        "displacement_m": np.asarray(displacement_m_from_acceleration(a, f), dtype=float) if f.size else f,
    }


# --------------------------------------------------------------------------- sine on random


@dataclass(frozen=True)
class SineOnRandom:
    """A vibration profile: sine tones, a broadband PSD, or both.

    Parameters
    ----------
    tones : sequence of Tone — sine tones (may be empty)
    psd : AccelerationPsd or None — broadband base acceleration [g²/Hz]
    labels : sequence of str — one label per tone ("main rotor 1P"); optional
    name : str — what the profile describes
    note : str — where the values come from (built-ins say "typical")
    """

    tones: tuple = ()
    psd: AccelerationPsd | None = None
    labels: tuple = ()
    name: str = ""
    note: str = ""

    def __post_init__(self):
        tones = tuple(self.tones)
        for i, t in enumerate(tones):
            if not isinstance(t, Tone):
                raise ModelError(f"profile.tones[{i}]: expected a Tone")
            if not (np.isfinite(t.frequency_hz) and t.frequency_hz > 0):
                raise ModelError(f"profile.tones[{i}].frequency_hz: expected a positive number, got {t.frequency_hz!r}")
            if not (np.isfinite(t.acceleration_g) and t.acceleration_g >= 0):
                raise ModelError(f"profile.tones[{i}]: expected a non-negative amplitude, got {t.acceleration_g!r}")
        labels = tuple(str(x) for x in self.labels) if self.labels else ("",) * len(tones)
        if len(labels) != len(tones):
            raise ModelError(f"profile.labels: expected one label per tone ({len(tones)}), got {len(labels)}")
        if self.psd is not None and not isinstance(self.psd, AccelerationPsd):
            raise ModelError("profile.psd: expected an AccelerationPsd")
        if not tones and self.psd is None:
            raise ModelError("profile: expected sine tones, a PSD, or both; got neither")
        object.__setattr__(self, "tones", tones)
        object.__setattr__(self, "labels", labels)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """(T,) tone frequencies [Hz]."""
        return np.array([t.frequency_hz for t in self.tones], dtype=float)

    @property
    def amplitudes_g(self) -> np.ndarray:
        """(T,) tone acceleration amplitudes [g]."""
        return np.array([t.acceleration_g for t in self.tones], dtype=float)

    @property
    def displacements_m(self) -> np.ndarray:
        """(T,) tone displacement amplitudes [m]."""
        return np.array([t.displacement_m for t in self.tones], dtype=float)

    def grms(self) -> float:
        """Overall RMS of the broadband part [g-rms] (0 without a PSD)."""
        return 0.0 if self.psd is None else self.psd.grms()

    def sine_rms_g(self) -> float:
        """RMS of the tones together [g-rms]: ``sqrt(sum a_i² / 2)`` (distinct frequencies)."""
        return float(np.sqrt(0.5 * np.sum(self.amplitudes_g**2)))

    def harmonic(self, axes=AXES) -> HarmonicExcitation | None:
        """The tones as a harmonic excitation on ``axes`` (all in phase), or None."""
        return HarmonicExcitation(self.tones, tuple(axes)) if self.tones else None

    def random(self, axes=AXES, correlation="uncorrelated") -> RandomExcitation | None:
        """The broadband part as a random excitation on ``axes``, or None."""
        return RandomExcitation(self.psd, tuple(axes), correlation) if self.psd is not None else None


def psd_from_db_per_octave(f_start_hz, level_g2_per_hz, segments, where="psd") -> AccelerationPsd:
    """A PSD from a start level and segments of constant slope.

    Parameters
    ----------
    f_start_hz : float — first breakpoint [Hz]
    level_g2_per_hz : float — level at the first breakpoint [g²/Hz]
    segments : sequence of (f_end_hz, slope_db_per_octave) — each segment runs from
        the previous breakpoint to ``f_end_hz`` with the given slope [dB/octave]
        (0 = flat, +3 doubles the level per octave)

    The level at the end of a segment is ``S1 (f2/f1)^(slope / (10 log10 2))``.
    """
    f = [float(f_start_hz)]
    s = [float(level_g2_per_hz)]
    for i, seg in enumerate(segments):
        try:
            f_end, slope = (float(x) for x in seg)
        except (TypeError, ValueError):
            raise ModelError(f"{where}.segments[{i}]: expected (f_end_hz, slope_db_per_octave)") from None
        if not (math.isfinite(f_end) and math.isfinite(slope)):
            raise ModelError(f"{where}.segments[{i}]: expected finite numbers")
        if f_end <= f[-1]:
            raise ModelError(f"{where}.segments[{i}]: f_end_hz must exceed {f[-1]:g} Hz, got {f_end:g} Hz")
        s.append(s[-1] * (f_end / f[-1]) ** (slope / (10 * math.log10(2))))
        f.append(f_end)
    return AccelerationPsd(np.array(f), np.array(s), where)


# --------------------------------------------------------------------------- helicopter


def _positive(value, where):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected a positive number, got {value!r}") from None
    if not (math.isfinite(x) and x > 0):
        raise ModelError(f"{where}: expected a positive number, got {value!r}")
    return x


def _count(value, where):
    try:
        whole = not isinstance(value, bool) and float(value).is_integer() and int(value) >= 1
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole:
        raise ModelError(f"{where}: expected a whole number >= 1, got {value!r}")
    return int(value)


def _four(values, where):
    try:
        a = np.asarray(values, dtype=float).reshape(-1) if values is not None else np.zeros(0)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected 4 amplitudes [g] (1P, nP, 2nP, 3nP), got {values!r}") from None
    if a.size != 4:
        raise ModelError(f"{where}: expected 4 amplitudes [g] (1P, nP, 2nP, 3nP), got {a.size}")
    bad = ~np.isfinite(a) | (a < 0)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ModelError(f"{where}[{i}]: expected a non-negative amplitude [g], got {a[i]!r}")
    return tuple(float(x) for x in a)


#: harmonic orders of a rotor with n blades, as multiples of the rotor speed P
def _orders(blades):
    return (1, blades, 2 * blades, 3 * blades)


@dataclass(frozen=True)
class HelicopterProfile:
    """Helicopter sine-on-random: tones at 1P, nP, 2nP, 3nP of the main and tail rotors.

    Parameters
    ----------
    main_rotor_hz : float — main rotor speed P [Hz]
    main_rotor_blades : int — number of main rotor blades n
    tail_rotor_hz : float or None — tail rotor speed [Hz]; None for no tail rotor
    tail_rotor_blades : int — number of tail rotor blades
    main_amplitudes_g : 4 floats — acceleration amplitudes [g] at 1P, nP, 2nP, 3nP
    tail_amplitudes_g : 4 floats — the same for the tail rotor
    broadband : AccelerationPsd or None — broadband random part [g²/Hz]
    note : str — source of the values

    The defaults are the OH-6A of the thesis' Table 5.2 (main rotor 8.1 Hz x 4
    blades, tail rotor 51.8 Hz x 2 blades) with the amplitudes used there — typical
    values, to be replaced by those of a real specification.
    """

    main_rotor_hz: float = 8.1
    main_rotor_blades: int = 4
    tail_rotor_hz: float | None = 51.8
    tail_rotor_blades: int = 2
    main_amplitudes_g: tuple = (0.27, 1.75, 1.05, 1.05)
    tail_amplitudes_g: tuple = (1.05, 1.05, 1.05, 1.05)
    broadband: AccelerationPsd | None = None
    note: str = TYPICAL_NOTE

    def __post_init__(self):
        object.__setattr__(self, "main_rotor_hz", _positive(self.main_rotor_hz, "profile.main_rotor_hz"))
        object.__setattr__(self, "main_rotor_blades", _count(self.main_rotor_blades, "profile.main_rotor_blades"))
        object.__setattr__(self, "main_amplitudes_g", _four(self.main_amplitudes_g, "profile.main_amplitudes_g"))
        if self.tail_rotor_hz is not None:
            object.__setattr__(self, "tail_rotor_hz", _positive(self.tail_rotor_hz, "profile.tail_rotor_hz"))
            object.__setattr__(self, "tail_rotor_blades", _count(self.tail_rotor_blades, "profile.tail_rotor_blades"))
            object.__setattr__(self, "tail_amplitudes_g", _four(self.tail_amplitudes_g, "profile.tail_amplitudes_g"))
        if self.broadband is not None and not isinstance(self.broadband, AccelerationPsd):
            raise ModelError("profile.broadband_psd_g2_per_hz: expected a PSD table")

    def tone_rows(self) -> list:
        """(frequency_hz, acceleration_g, label) of every tone, main rotor first, unsorted."""
        rows = []
        rotors = [("main rotor", self.main_rotor_hz, self.main_rotor_blades, self.main_amplitudes_g)]
        if self.tail_rotor_hz is not None:
            rotors.append(("tail rotor", self.tail_rotor_hz, self.tail_rotor_blades, self.tail_amplitudes_g))
        for name, p, blades, amps in rotors:
            for order, amp in zip(_orders(blades), amps):
                # round to 12 significant digits so that 3 x 4 x 8.1 is exactly 97.2, not 97.19999999999999
                rows.append((float(f"{order * p:.12g}"), amp, f"{name} {order}P"))
        return rows

    def generate(self) -> SineOnRandom:
        """The profile: tones sorted by frequency, with their rotor labels, and the broadband part."""
        rows = sorted(self.tone_rows(), key=lambda r: r[0])
        return SineOnRandom(
            tones=tuple(Tone(f, a) for f, a, _ in rows),
            psd=self.broadband,
            labels=tuple(lab for _, _, lab in rows),
            name="helicopter",
            note=self.note,
        )


# --------------------------------------------------------------------------- propeller


@dataclass(frozen=True)
class PropellerProfile:
    """Propeller aircraft: broadband level plus narrow peaks at the blade-passage harmonics.

    Parameters
    ----------
    blades : int — propeller blades
    shaft_rpm : float — propeller speed [rev/min]; ``f0 = blades · rpm / 60`` [Hz]
    broadband_g2_per_hz : float — broadband level [g²/Hz]
    range_hz : (2,) — f_min, f_max of the broadband [Hz]
    peak_levels_g2_per_hz : sequence — peak level at f0, 2 f0, 3 f0, ... [g²/Hz]
    peak_halfwidth_pct : float — each peak rises log-log from the broadband at
        ``f (1 − w)`` to its level at ``f`` and falls back at ``f (1 + w)``, w in %
    note : str

    The defaults are the C-130B reconstruction of SPEC §3 (4 blades x 1020 rpm,
    f0 = 68 Hz; 0.003 g²/Hz from 15 to 2000 Hz; peaks of ±5 % at 68, 136, 204, 272 Hz
    of 0.30, 0.15, 0.075, 0.0375 g²/Hz), which gives the thesis' overall 2.744 g-rms.
    """

    blades: int = 4
    shaft_rpm: float = 1020.0
    broadband_g2_per_hz: float = 0.003
    range_hz: tuple = (15.0, 2000.0)
    peak_levels_g2_per_hz: tuple = (0.30, 0.15, 0.075, 0.0375)
    peak_halfwidth_pct: float = 5.0
    note: str = TYPICAL_NOTE

    def __post_init__(self):
        object.__setattr__(self, "blades", _count(self.blades, "profile.blades"))
        object.__setattr__(self, "shaft_rpm", _positive(self.shaft_rpm, "profile.shaft_rpm"))
        object.__setattr__(
            self, "broadband_g2_per_hz", _positive(self.broadband_g2_per_hz, "profile.broadband_g2_per_hz")
        )
        try:
            r = tuple(float(x) for x in self.range_hz)
        except (TypeError, ValueError):
            raise ModelError(f"profile.range_hz: expected [f_min, f_max] [Hz], got {self.range_hz!r}") from None
        if len(r) != 2 or not (0 < r[0] < r[1]) or not all(math.isfinite(x) for x in r):
            raise ModelError(f"profile.range_hz: expected [f_min, f_max] with 0 < f_min < f_max, got {list(r)}")
        object.__setattr__(self, "range_hz", r)
        try:
            levels = tuple(float(x) for x in self.peak_levels_g2_per_hz)
        except (TypeError, ValueError):
            raise ModelError(f"profile.peak_levels_g2_per_hz: expected levels [g²/Hz], "
                             f"got {self.peak_levels_g2_per_hz!r}") from None
        for i, s in enumerate(levels):
            if not (math.isfinite(s) and s > 0):
                raise ModelError(f"profile.peak_levels_g2_per_hz[{i}]: expected a positive level [g²/Hz], got {s!r}")
        object.__setattr__(self, "peak_levels_g2_per_hz", levels)
        w = _positive(self.peak_halfwidth_pct, "profile.peak_halfwidth_pct")
        if w >= 100:
            raise ModelError(f"profile.peak_halfwidth_pct: expected a number between 0 and 100, got {w!r}")
        object.__setattr__(self, "peak_halfwidth_pct", w)
        self._breakpoints()  # validates that the peaks fit

    @property
    def blade_passage_hz(self) -> float:
        """f0 = blades · rpm / 60 [Hz]."""
        return float(f"{self.blades * self.shaft_rpm / 60.0:.12g}")

    @property
    def peak_frequencies_hz(self) -> np.ndarray:
        """(K,) f0, 2 f0, ... [Hz], one per peak level."""
        f0 = self.blade_passage_hz
        return np.array([float(f"{(k + 1) * f0:.12g}") for k in range(len(self.peak_levels_g2_per_hz))])

    def _breakpoints(self):
        w = self.peak_halfwidth_pct / 100.0
        lo, hi = self.range_hz
        base = self.broadband_g2_per_hz
        f, s = [lo], [base]
        for k, (fp, level) in enumerate(zip(self.peak_frequencies_hz, self.peak_levels_g2_per_hz)):
            a, b = fp * (1 - w), fp * (1 + w)
            if a <= f[-1] or b >= hi:
                raise ModelError(
                    f"profile.peak_levels_g2_per_hz[{k}]: the peak at {fp:g} Hz (±{self.peak_halfwidth_pct:g} %) "
                    f"does not fit between {f[-1]:g} Hz and the range end {hi:g} Hz; "
                    "use fewer peaks, a narrower width or a wider range"
                )
            f += [float(f"{a:.12g}"), fp, float(f"{b:.12g}")]
            s += [base, level, base]
        f.append(hi)
        s.append(base)
        return np.array(f), np.array(s)

    def psd(self) -> AccelerationPsd:
        """The breakpoint table [Hz, g²/Hz]."""
        f, s = self._breakpoints()
        return AccelerationPsd(f, s, "profile")

    def generate(self) -> SineOnRandom:
        return SineOnRandom(psd=self.psd(), name="propeller aircraft", note=self.note)


# --------------------------------------------------------------------------- jet


#: a typical jet-aircraft broadband shape: +3 dB/oct from 15 Hz to a 0.01 g²/Hz
#: plateau over 100-1000 Hz, then -3 dB/oct to 2000 Hz (typical, not from the standard)
_JET_TYPICAL = AccelerationPsd(np.array([15.0, 100.0, 1000.0, 2000.0]), np.array([0.0015, 0.01, 0.01, 0.005]))


@dataclass(frozen=True)
class JetProfile:
    """Jet aircraft: a broadband PSD with editable breakpoints.

    Parameters
    ----------
    breakpoints : AccelerationPsd or [[f_hz, level_g2_per_hz], ...] — the broadband
        shape; the default is typical (+3 dB/oct from 15 Hz to a 0.01 g²/Hz plateau
        from 100 to 1000 Hz, −3 dB/oct to 2000 Hz)
    scale : float — multiplies every level (to shift a shape up or down) [-]
    note : str
    """

    breakpoints: AccelerationPsd = field(default_factory=lambda: _JET_TYPICAL)
    scale: float = 1.0
    note: str = TYPICAL_NOTE

    def __post_init__(self):
        bp = self.breakpoints
        if not isinstance(bp, AccelerationPsd):
            bp = AccelerationPsd.from_pairs(bp, "profile.psd_g2_per_hz")
        object.__setattr__(self, "breakpoints", bp)
        object.__setattr__(self, "scale", _positive(self.scale, "profile.scale"))

    def psd(self) -> AccelerationPsd:
        bp = self.breakpoints
        return AccelerationPsd(bp.frequencies_hz, bp.levels_g2_per_hz * self.scale, "profile")

    def generate(self) -> SineOnRandom:
        return SineOnRandom(psd=self.psd(), name="jet aircraft", note=self.note)
