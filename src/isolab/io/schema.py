"""The ``.isoproj`` project schema (SPEC §6.1) as pydantic v2 models.

Every model forbids unknown keys, so a typo is reported by its key path instead of
being silently ignored. Units are in the key names (mm, deg, N/m, g, Hz) and are
converted to SI only in :mod:`isolab.io.project`.
"""

from __future__ import annotations

import datetime
import math
import numbers
import reprlib
from ..core.limits import LIMITS
from ..core.units import STANDARD_GRAVITY
from typing import TYPE_CHECKING, Annotated, Final, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, StrictBool, create_model, field_validator, model_validator
from pydantic.functional_validators import AfterValidator, BeforeValidator

__all__ = [
    "FORMAT",
    "ProjectModel",
    "BodyModel",
    "InertiaModel",
    "IsolatorModel",
    "IsolatorTypeModel",
    "PointModel",
    "ToneModel",
    "HarmonicModel",
    "RandomModel",
    "ExcitationModel",
    "ShockPulseModel",
    "ProfileModel",
    "HelicopterProfileModel",
    "PropellerProfileModel",
    "JetProfileModel",
    "AnalysisModel",
    "MonteCarloModel",
    "ObjectiveModel",
    "LimitsModel",
    "RegionModel",
    "LocationModel",
    "PartModel",
    "VariablesModel",
    "SettingsModel",
    "OptimizationModel",
    "RobustModel",
    "ParetoModel",
    "ReportModel",
]

FORMAT: Final = "isolab-project/1"


def shown(v, limit: int = 60) -> str:
    """A short text of any decoded YAML value for a message (a list of a million items, a mapping
    nested 30 levels or an integer of 4000 digits are named, never printed in full)."""
    if isinstance(v, bool) or v is None:
        return repr(v)
    if isinstance(v, int) and abs(v).bit_length() > 64:
        return f"an integer of about {int(abs(v).bit_length() * 0.30103) + 1} digits"
    if isinstance(v, (list, tuple)) and len(v) > 6:
        return f"a list of {len(v)} items"
    if isinstance(v, dict) and len(v) > 6:
        return f"a mapping of {len(v)} keys"
    text = _REPR.repr(v)
    return text if len(text) <= limit else text[: limit - 3] + "..."


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother, _REPR.maxlist, _REPR.maxdict = 3, 40, 40, 6, 4


def _kind(v) -> str:
    if isinstance(v, (list, tuple)):
        return f"a list ({shown(v)})"
    if isinstance(v, dict):
        return f"a mapping ({shown(v)})"
    return shown(v)


#: the largest magnitude of any number in a project file (1e15 N/m, kg, mm, Hz, g ...: far beyond any
#: physical mount; products of a few such numbers stay far from the float range, so no result overflows)
MAX_MAGNITUDE = 1e15


def real(v, what: str = "a number") -> float:
    """The one number rule of the project file: a finite real number, returned as float.

    Accepts ints and floats (numpy's too) and number texts (YAML 1.1 reads ``2.5e5``, without a dot,
    as text); refuses bool, None, lists, mappings, other texts, integers too large for a float, NaN
    and infinities, and magnitudes above :data:`MAX_MAGNITUDE`, with a ValueError saying what was found.
    """
    if isinstance(v, bool) or v is None:
        raise ValueError(f"expected {what}, got {v!r}")
    if isinstance(v, str):
        try:
            x = float(v.strip())
        except ValueError:
            raise ValueError(f"expected {what}, got {shown(v)}") from None
    elif isinstance(v, numbers.Real):
        try:
            x = float(v)
        except OverflowError:
            raise ValueError(f"expected {what}, got {shown(v)} (too large)") from None
    else:
        raise ValueError(f"expected {what}, got {_kind(v)}")
    if not math.isfinite(x):
        raise ValueError(f"expected a finite number, got {shown(v) if isinstance(v, str) else x}")
    if abs(x) > MAX_MAGNITUDE:
        raise ValueError(f"expected a number of magnitude at most {MAX_MAGNITUDE:.0e}, got {x:.6g} "
                         "(no input of a mount model is that large; check the unit)")
    return x


def integer(v, what: str = "a whole number") -> int:
    """A whole number (an int, or a float / number text without a fraction); refuses bool, None and the rest."""
    if isinstance(v, int) and not isinstance(v, bool):
        return v
    x = real(v, what)
    if x != int(x):
        raise ValueError(f"expected {what}, got {x:g}")
    return int(x)


def _reals(v, n=None, what="numbers", at_least=None):
    """A list of finite numbers (exactly ``n`` / at least ``at_least``); messages say which item is wrong."""
    if not isinstance(v, (list, tuple)):
        count = f"{n} " if n else ""
        raise ValueError(f"expected a list of {count}{what}, got {_kind(v)}")
    if n is not None and len(v) != n:
        raise ValueError(f"expected {n} {what}, got {len(v)}")
    if at_least is not None and len(v) < at_least:
        raise ValueError(f"expected at least {at_least} {what}, got {len(v)}")
    out = []
    for i, x in enumerate(v):
        try:
            out.append(real(x))
        except ValueError as exc:
            raise ValueError(f"[{i}]: {exc}") from None
    return out


def _rows(v, width: int, names: str, at_least: int = 0) -> list:
    """``[[a, b], ...]`` rows of ``width`` finite numbers; a message names the row and the item."""
    if not isinstance(v, (list, tuple)):
        raise ValueError(f"expected a list of [{names}] rows, got {_kind(v)}")
    if len(v) < at_least:
        raise ValueError(f"expected at least {at_least} [{names}] rows, got {len(v)}")
    out = []
    for i, row in enumerate(v):
        if not isinstance(row, (list, tuple)) or len(row) != width:
            raise ValueError(f"row {i}: expected [{names}], got {_kind(row)}")
        try:
            out.append([real(x) for x in row])
        except ValueError as exc:
            raise ValueError(f"row {i}: {exc}") from None
    return out


Number = Annotated[float, BeforeValidator(real)]
PositiveNumber = Annotated[Number, Field(gt=0)]
NonNegativeNumber = Annotated[Number, Field(ge=0)]
Integer = Annotated[int, BeforeValidator(integer)]


def _vector_check(n: int, *, positive: bool = False, nonnegative: bool = False):
    """The validator of a list of ``n`` finite reals (optionally positive or non-negative)."""
    adjective = "positive " if positive else "non-negative " if nonnegative else ""

    def check(v):
        out = _reals(v, n, f"{adjective}numbers")
        for i, x in enumerate(out):
            if (positive and x <= 0) or (nonnegative and x < 0):
                raise ValueError(f"expected {n} {adjective}numbers, got {x:g} at [{i}]")
        return out

    return check


Vector3 = Annotated[list, BeforeValidator(_vector_check(3))]
PositiveVector3 = Annotated[list, BeforeValidator(_vector_check(3, positive=True))]
PositivePair = Annotated[list, BeforeValidator(_vector_check(2, positive=True))]


def _range(v):
    """[min, max] with min <= max."""
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ValueError(f"expected [min, max], got {_kind(v)}")
    a, b = _reals(v, 2)
    if a > b:
        raise ValueError(f"expected [min, max] with min <= max, got {[a, b]}")
    return [a, b]


Range = Annotated[list, BeforeValidator(_range)]


def _pairs(v):
    """[[frequency_hz, level], ...] with increasing positive frequencies and levels >= 0."""
    out = _rows(v, 2, "frequency_hz, level", at_least=2)
    for i, (f, s) in enumerate(out):
        if f <= 0:
            raise ValueError(f"row {i}: frequency must be positive, got {f:g} Hz")
        if s < 0:
            raise ValueError(f"row {i}: level must be non-negative, got {s:g}")
        if i and f <= out[i - 1][0]:
            raise ValueError(f"row {i}: frequencies must increase, got {f:g} Hz after {out[i - 1][0]:g} Hz")
    return out


Pairs = Annotated[list, BeforeValidator(_pairs)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class InertiaModel(_Strict):
    xx: PositiveNumber
    yy: PositiveNumber
    zz: PositiveNumber
    xy: Number = 0.0
    xz: Number = 0.0
    yz: Number = 0.0


class BodyModel(_Strict):
    mass_kg: PositiveNumber
    inertia_kgm2: InertiaModel
    #: outline for the layout view: box size along x, y, z, centred at box_center_mm
    dimensions_mm: Optional[PositiveVector3] = None
    box_center_mm: Optional[Vector3] = None


LossFactor = Annotated[Number, Field(ge=0, le=2)]
Temperature = Annotated[Number, Field(gt=-273.15, le=1000.0)]


def _scheduler_address(v):
    from ..core.executor import ClusterError, check_scheduler_address

    try:
        return check_scheduler_address(v, "scheduler")
    except ClusterError:
        raise ValueError(f"expected a Dask scheduler address like tcp://host:8786, got {v!r}") from None


#: a Dask scheduler's address, ``scheme://host:port`` (SPEC §10 scale-out)
SchedulerAddress = Annotated[str, BeforeValidator(_scheduler_address)]


def _temperature_rows(v):
    """[[temperature_c, value], ...] rows of two finite numbers (order checked by the core)."""
    return _rows(v, 2, "temperature_c, value", at_least=2)


TemperatureRows = Annotated[list, BeforeValidator(_temperature_rows)]


class DynamicRowModel(_Strict):
    frequency_hz: PositiveNumber
    #: dynamic storage stiffness / static stiffness
    stiffness_ratio: PositiveNumber
    loss_factor: LossFactor


class DynamicModel(_Strict):
    """The dynamic table at the reference temperature: interpolated linearly in log f."""

    reference_temperature_c: Temperature = 23.0
    table: Annotated[list[DynamicRowModel], Field(min_length=2)]


class WlfModel(_Strict):
    c1: PositiveNumber
    c2_k: PositiveNumber


class TemperatureShiftModel(_Strict):
    """Time-temperature superposition: a table of [temperature_c, log10 a_T] or WLF constants."""

    table: Optional[TemperatureRows] = None
    wlf: Optional[WlfModel] = None

    @model_validator(mode="after")
    def _one(self):
        if (self.table is None) == (self.wlf is None):
            raise ValueError("give exactly one of table or wlf")
        return self


class RatingModel(_Strict):
    axial_axis: Optional[Literal["p", "q", "r"]] = None
    axial_load_n: Optional[Range] = None
    radial_load_n: Optional[PositiveNumber] = None
    #: [axial, radial] largest static + dynamic deflection
    max_deflection_mm: Optional[PositivePair] = None
    temperature_c: Optional[Range] = None


class IsolatorTypeModel(_Strict):
    """A catalogue isolator (SPEC §8); the same record forms a catalog file."""

    name: str = Field(min_length=1)
    #: the part number of the part one buys (informative)
    part_number: Optional[str] = None
    #: kp, kq, kr at the reference temperature; or axial_n_per_m + axial_to_radial + axial_axis
    static_stiffness_n_per_m: Optional[PositiveVector3] = None
    axial_n_per_m: Optional[PositiveNumber] = None
    axial_to_radial: Optional[PositiveNumber] = None
    axial_axis: Optional[Literal["p", "q", "r"]] = None
    #: constant loss factor of a type without a dynamic table
    loss_factor: Optional[LossFactor] = None
    dynamic: Optional[DynamicModel] = None
    temperature_shift: Optional[TemperatureShiftModel] = None
    #: [[temperature_c, static stiffness at T / at the reference temperature], ...]
    static_factor: Optional[TemperatureRows] = None
    rating: Optional[RatingModel] = None
    note: str = ""


class IsolatorModel(_Strict):
    name: str = Field(min_length=1)
    position_mm: Vector3
    #: the name of one of the project's isolator_types; then stiffness_n_per_m and
    #: loss_factor are optional and, when given, replace the type's static stiffness (at
    #: its reference temperature) and scale its loss factors
    type: Optional[str] = Field(default=None, min_length=1)
    stiffness_n_per_m: Optional[PositiveVector3] = Field(default=None, validate_default=True)
    #: required without a type: damping is a design input, never assumed
    loss_factor: Optional[LossFactor] = Field(default=None, validate_default=True)
    orientation_deg: Vector3 = [0.0, 0.0, 0.0]

    @field_validator("stiffness_n_per_m", "loss_factor")
    @classmethod
    def _required_without_type(cls, v, info):
        if v is None and info.data.get("type") is None and "type" not in info.data.get("_errors", ()):
            if info.field_name == "loss_factor":
                raise ValueError("required key is missing: the isolator's hysteretic loss factor eta (elastomers "
                                 "about 0.05-0.3; 0 = undamped), or give the type of one of the project's "
                                 "isolator_types")
            raise ValueError("required key is missing (or give the type of one of the project's isolator_types)")
        return v


class PointModel(_Strict):
    name: str = Field(min_length=1)
    position_mm: Vector3


Axis = Literal["x", "y", "z"]


def _axes(v):
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, (list, tuple)) or not v:
        raise ValueError(f"expected a non-empty list of axes from x, y, z, got {_kind(v)}")
    seen = []
    for a in v:
        if not isinstance(a, str):
            raise ValueError(f"expected axes from x, y, z, got {_kind(a)}")
        a = a.strip().lower()
        if a not in ("x", "y", "z"):
            raise ValueError(f"expected axes from x, y, z, got {a!r}")
        if a in seen:
            raise ValueError(f"axis {a} is listed twice")
        seen.append(a)
    return seen


Axes = Annotated[list, BeforeValidator(_axes)]


class ToneModel(_Strict):
    frequency_hz: PositiveNumber
    acceleration_g: Optional[NonNegativeNumber] = None
    displacement_mm: Optional[NonNegativeNumber] = None
    label: Optional[str] = None

    @model_validator(mode="after")
    def _one_amplitude(self):
        if (self.acceleration_g is None) == (self.displacement_mm is None):
            raise ValueError("give exactly one of acceleration_g or displacement_mm")
        return self


class HarmonicModel(_Strict):
    axes: Axes = ["x", "y", "z"]
    tones: list[ToneModel] = Field(min_length=1)


class RandomModel(_Strict):
    axes: Axes = ["x", "y", "z"]
    correlation: Literal["uncorrelated", "coherent"] = "uncorrelated"
    psd_g2_per_hz: Pairs


def _amplitudes4(v):
    """4 non-negative amplitudes [g] at 1P, nP, 2nP, 3nP."""
    out = _reals(v, 4, "amplitudes [g] for 1P, nP, 2nP, 3nP")
    for i, x in enumerate(out):
        if x < 0:
            raise ValueError(f"expected 4 non-negative amplitudes [g], got {x:g} at [{i}]")
    return out


Amplitudes4 = Annotated[list, BeforeValidator(_amplitudes4)]
BladeCount = Annotated[Integer, Field(ge=1, le=100)]


class _ProfileModel(_Strict):
    """Common to the generator records (each ends with ``note``: where the values come
    from; the built-ins say "typical", never "quoted from the standard"): the core
    generator must accept the values."""

    @model_validator(mode="after")
    def _generates(self):
        from ..core.errors import ModelError

        try:
            self.generator()
        except ModelError as exc:
            raise ValueError(str(exc).removeprefix("profile.")) from None
        return self


class HelicopterProfileModel(_ProfileModel):
    """Tones at 1P, nP, 2nP, 3nP of the main and tail rotors (isolab.core.profiles.HelicopterProfile)."""

    kind: Literal["helicopter"]
    main_rotor_hz: PositiveNumber
    main_rotor_blades: BladeCount
    main_amplitudes_g: Amplitudes4
    #: none: no tail rotor
    tail_rotor_hz: Optional[PositiveNumber] = None
    tail_rotor_blades: BladeCount = 2
    tail_amplitudes_g: Optional[Amplitudes4] = None
    broadband_psd_g2_per_hz: Optional[Pairs] = None
    note: str = ""

    @model_validator(mode="before")
    @classmethod
    def _tail_complete(cls, data):
        if isinstance(data, dict) and data.get("tail_rotor_hz") is not None and data.get("tail_amplitudes_g") is None:
            raise ValueError("tail_amplitudes_g: required with tail_rotor_hz (4 amplitudes [g] for 1P, nP, 2nP, 3nP)")
        return data

    def generator(self):
        from ..core.profiles import HelicopterProfile
        from ..core.psd import AccelerationPsd

        bb = self.broadband_psd_g2_per_hz
        return HelicopterProfile(
            main_rotor_hz=self.main_rotor_hz, main_rotor_blades=self.main_rotor_blades,
            tail_rotor_hz=self.tail_rotor_hz, tail_rotor_blades=self.tail_rotor_blades,
            main_amplitudes_g=tuple(self.main_amplitudes_g),
            tail_amplitudes_g=tuple(self.tail_amplitudes_g) if self.tail_amplitudes_g is not None else (0.0,) * 4,
            broadband=None if bb is None else AccelerationPsd.from_pairs(bb, "profile.broadband_psd_g2_per_hz"),
            note=self.note,
        )


class PropellerProfileModel(_ProfileModel):
    """Broadband plus peaks at the blade-passage harmonics (isolab.core.profiles.PropellerProfile)."""

    kind: Literal["propeller"]
    blades: BladeCount
    shaft_rpm: PositiveNumber
    broadband_g2_per_hz: PositiveNumber
    range_hz: Range
    peak_levels_g2_per_hz: list[PositiveNumber] = []
    peak_halfwidth_pct: Annotated[Number, Field(gt=0, lt=100)] = 5.0
    note: str = ""

    def generator(self):
        from ..core.profiles import PropellerProfile

        return PropellerProfile(
            blades=self.blades, shaft_rpm=self.shaft_rpm, broadband_g2_per_hz=self.broadband_g2_per_hz,
            range_hz=tuple(self.range_hz), peak_levels_g2_per_hz=tuple(self.peak_levels_g2_per_hz),
            peak_halfwidth_pct=self.peak_halfwidth_pct, note=self.note,
        )


class JetProfileModel(_ProfileModel):
    """A broadband PSD with editable breakpoints (isolab.core.profiles.JetProfile)."""

    kind: Literal["jet"]
    psd_g2_per_hz: Pairs
    scale: PositiveNumber = 1.0
    note: str = ""

    def generator(self):
        from ..core.profiles import JetProfile
        from ..core.psd import AccelerationPsd

        return JetProfile(breakpoints=AccelerationPsd.from_pairs(self.psd_g2_per_hz, "profile.psd_g2_per_hz"),
                          scale=self.scale, note=self.note)


ProfileModel = Annotated[
    Union[HelicopterProfileModel, PropellerProfileModel, JetProfileModel], Field(discriminator="kind")
]


def _time_history(v):
    """[[t_s, a_g], ...] rows of two finite numbers (order and length are checked by the core)."""
    return _rows(v, 2, "t_s, a_g")


TimeHistory = Annotated[list, BeforeValidator(_time_history)]


class ShockPulseModel(_Strict):
    """One shock pulse (SPEC §9), applied on each of ``axes`` with each ``polarity``."""

    name: str = Field(min_length=1)
    pulse: Literal["half_sine", "terminal_peak_sawtooth", "initial_peak_sawtooth", "trapezoid", "table"]
    #: peak acceleration [g]; for a table, optional: scales the table to this peak
    peak_g: Optional[PositiveNumber] = None
    #: pulse duration [ms]; not used by a table (its last row ends it)
    duration_ms: Optional[PositiveNumber] = None
    #: trapezoid only: rise and fall times [ms]
    rise_ms: Optional[NonNegativeNumber] = None
    fall_ms: Optional[NonNegativeNumber] = None
    #: table only: [[t_s, a_g], ...], piecewise linear, zero outside
    time_history: Optional[TimeHistory] = None
    axes: Axes = ["x", "y", "z"]
    polarity: Literal["both", "positive", "negative"] = "both"
    note: str = ""


class ExcitationModel(_Strict):
    harmonic: Optional[HarmonicModel] = None
    random: Optional[RandomModel] = None
    #: shock pulses, each its own load cases per axis and polarity (SPEC §9)
    shock: Optional[Annotated[list[ShockPulseModel], Field(min_length=1)]] = None
    #: parameters of the generator that produced the tones / PSD (isolab.core.profiles),
    #: kept so that a design is reproducible and editable; isolab.io.profiles regenerates
    #: the harmonic / random sections from it
    profile: Optional[ProfileModel] = None


def _temperatures(v):
    if not isinstance(v, (list, tuple)) or not v:
        raise ValueError(f"expected a non-empty list of temperatures [°C], got {_kind(v)}")
    out = _reals(v, what="temperatures [°C]")
    for i, x in enumerate(out):
        if not -273.15 < x <= 1000.0:
            raise ValueError(f"expected temperatures above -273.15 °C and at most 1000 °C, got {x:g} at [{i}]")
        if x in out[:i]:
            raise ValueError(f"the temperature {x:g} °C is listed twice")
    return out


class AnalysisModel(_Strict):
    #: plots, transmissibility and the shock response spectra
    frequency_range_hz: Range = [1.0, 2000.0]
    #: operating temperatures [°C]: every analysis runs at each (isolator types, SPEC §8);
    #: none: each type at its reference temperature
    temperatures_c: Optional[Annotated[list, BeforeValidator(_temperatures)]] = None
    #: quality factor Q of the shock response spectra (damping ratio 1/(2Q))
    srs_q: Annotated[Number, Field(ge=0.5, le=1000)] = 10.0

    @field_validator("frequency_range_hz")
    @classmethod
    def _positive(cls, v):
        if v[0] <= 0 or v[1] <= v[0]:
            raise ValueError(f"expected 0 < min < max, got {v}")
        return v


class MonteCarloModel(_Strict):
    samples: Annotated[Integer, Field(ge=1, le=10_000_000)] = 250
    seed: Annotated[Integer, Field(ge=0)] = 1
    stiffness_pct: Annotated[Number, Field(ge=0, lt=100)] = 10.0
    loss_factor_pct: Annotated[Number, Field(ge=0, lt=100)] = 10.0
    position_mm: NonNegativeNumber = 2.0
    orientation_deg: NonNegativeNumber = 2.0
    point_mm: NonNegativeNumber = 0.0
    distribution: Literal["uniform", "normal"] = "uniform"
    #: operating temperature of the samples [°C]; default: the first of analysis.temperatures_c
    temperature_c: Optional[Temperature] = None
    #: a Dask scheduler's address (tcp://host:8786): the samples are evaluated on its cluster
    scheduler: Optional[SchedulerAddress] = None


class ObjectiveModel(_Strict):
    quantity: Literal["acceleration", "displacement"] = "acceleration"
    #: shock: the peak absolute acceleration, worst case over the shock load cases
    excitation: Literal["random", "harmonic", "shock"] = "random"
    #: weight per point name (CG included); points not named weigh 0; empty = all 1
    weights: dict[str, NonNegativeNumber] = {}


def _limit_field(spec):
    if spec.value_kind == "psd":
        return (Optional[Pairs], None)
    if spec.value_kind == "switch":
        return (Optional[StrictBool], None)
    return (Optional[NonNegativeNumber if spec.allow_zero else PositiveNumber], None)


#: ``optimization.limits``: one optional key per limit of the registry (isolab.core.limits.LIMITS)
if TYPE_CHECKING:
    class LimitsModel(_Strict):
        """Every limit optional; its fields come from the limit registry at run time."""
else:
    LimitsModel = create_model(
        "LimitsModel",
        __base__=_Strict,
        __doc__="Every limit optional; keys, units and signs from the limit registry.",
        **{spec.key: _limit_field(spec) for spec in LIMITS},
    )


class RegionModel(_Strict):
    x_mm: Range
    y_mm: Range
    z_mm: Range


class LocationModel(_Strict):
    kind: Literal["continuous", "discrete", "candidates"]
    regions: list[RegionModel] = []
    grid_mm: Optional[PositiveNumber] = None
    candidates_mm: list[Vector3] = []

    @model_validator(mode="after")
    def _consistent(self):
        if self.kind in ("continuous", "discrete") and not self.regions:
            raise ValueError(f"kind {self.kind} needs at least one region")
        if self.kind == "discrete" and self.grid_mm is None:
            raise ValueError("kind discrete needs grid_mm")
        if self.kind == "candidates" and not self.candidates_mm:
            raise ValueError("kind candidates needs candidates_mm")
        return self


class PartModel(_Strict):
    """Catalog part choice (SPEC §10): which isolator type, from a list of candidates."""

    #: the candidate parts: names of the project's isolator_types and/or catalog files (a path,
    #: relative to the project file, or ``bundled`` for isolab's typical catalog): all of its types
    types: Annotated[list[Annotated[str, Field(min_length=1)]], Field(min_length=1)]
    #: ``single``: one part for every isolator; ``individual``: each isolator its own
    choose: Literal["single", "individual"] = "single"

    @field_validator("types", mode="before")
    @classmethod
    def _one_file(cls, v):
        return [v] if isinstance(v, str) else v


class VariablesModel(_Strict):
    isolator_type: Literal["single", "individual"] = "single"
    axial_axis: Literal["p", "q", "r"] = "q"
    axial_stiffness_n_per_m: Union[PositiveNumber, Range, None] = None
    axial_to_radial: Union[PositiveNumber, Range] = 1.0
    orientation_deg: Optional[Range] = None
    location: Optional[LocationModel] = None
    #: choose the isolator type from candidate parts (then no axial_stiffness_n_per_m)
    part: Optional[PartModel] = None

    @field_validator("axial_stiffness_n_per_m", "axial_to_radial")
    @classmethod
    def _positive_range(cls, v):
        if isinstance(v, list) and v[0] <= 0:
            raise ValueError(f"expected positive bounds, got {v}")
        return v


class SettingsModel(_Strict):
    seed: Annotated[Integer, Field(ge=0)] = 1
    population: Annotated[Integer, Field(ge=4, le=10_000)] = 30
    generations: Annotated[Integer, Field(ge=1, le=1_000_000)] = 300
    stall_generations: Annotated[Integer, Field(ge=1)] = 30
    time_limit_s: PositiveNumber = 120.0
    mutation: Union[Annotated[Number, Field(ge=0, le=2)], Range] = [0.5, 1.0]
    crossover: Annotated[Number, Field(ge=0, le=1)] = 0.7
    workers: Annotated[Integer, Field(ge=1, le=64)] = 1
    polish: StrictBool = True
    restarts: Annotated[Integer, Field(ge=0, le=100)] = 0
    #: distinct designs the SLSQP polish starts from (multistart)
    polish_starts: Annotated[Integer, Field(ge=1, le=100)] = 4
    #: a Dask scheduler's address (tcp://host:8786): the populations are evaluated on its cluster
    scheduler: Optional[SchedulerAddress] = None
    #: location variables: further rounds (a fresh global run and its own local phase) while a
    #: quarter of the time limit remains
    rounds: Annotated[Integer, Field(ge=0, le=100)] = 0
    #: grid (discrete) locations: first solve the continuous relaxation (isolators anywhere in
    #: the grid's boxes) and start the grid search from its roundings
    relaxation: StrictBool = True


class RobustModel(_Strict):
    """Robust optimization (SPEC §10) over the tolerances of the project's ``montecarlo`` section."""

    #: Monte Carlo samples every design is scored on (the same deviates for every design)
    samples: Annotated[Integer, Field(ge=2, le=100_000)] = 64
    #: the objective: mean, mean + 3 standard deviations, or 99th percentile over the samples
    statistic: Literal["mean", "mean_plus_3sigma", "p99"] = "mean_plus_3sigma"
    #: every limit may be violated by at most this share of the samples (chance constraint)
    max_violation_probability: Annotated[Number, Field(ge=0, lt=1)] = 0.05
    #: confidence that a limit's true violation probability is below the bound (sets how many of the
    #: samples may violate it; see isolab.optim.robust)
    confidence: Annotated[Number, Field(gt=0, lt=1)] = 0.9
    #: fresh samples (other deviates) of the Monte Carlo check of the final design
    check_samples: Annotated[Integer, Field(ge=2, le=1_000_000)] = 1000


class ParetoModel(_Strict):
    """A trade-off front (SPEC §10): the objective against a second quantity (a limit key)."""

    #: the second quantity: an upper-bounded limit of the registry (static_deflection_mm = static sag,
    #: shock_isolator_deflection_mm, shock_acceleration_g, random_displacement_mm_rms, ...)
    second: Literal[tuple(spec.key for spec in LIMITS  # type: ignore[valid-type]
                          if spec.value_kind == "number" and spec.sense == "max")]
    #: bounds on the second quantity, from its smallest reachable value to the objective's optimum
    points: Annotated[Integer, Field(ge=2, le=100)] = 7


class OptimizationModel(_Strict):
    objective: ObjectiveModel = ObjectiveModel()
    limits: LimitsModel = LimitsModel()
    variables: VariablesModel = VariablesModel()
    settings: SettingsModel = SettingsModel()
    #: score every design over Monte Carlo samples (see RobustModel)
    robust: Optional[RobustModel] = None
    #: the trade-off front of the objective against a second quantity (see ParetoModel)
    pareto: Optional[ParetoModel] = None


class ReportModel(_Strict):
    """The document-control block of the PDF report (every entry optional, free text)."""

    document_number: Optional[str] = None
    revision: Optional[str] = None
    author: Optional[str] = None
    checker: Optional[str] = None
    #: the report's date as the engineer writes it (empty: the date of writing the report)
    date: Optional[str] = None

    @field_validator("document_number", "revision", "author", "checker", "date", mode="before")
    @classmethod
    def _text(cls, v):
        if v is None:
            return None
        if isinstance(v, (datetime.date, datetime.datetime)):
            return v.isoformat()  # YAML reads 2024-05-01 as a date
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            v = f"{v:g}" if isinstance(v, float) else str(v)  # YAML reads "3" or "1.0" as numbers
        if not isinstance(v, str):
            raise ValueError(f"expected a text, got {v!r}")
        v = v.strip()
        return v or None


class ProjectModel(_Strict):
    format: Literal["isolab-project/1"] = FORMAT
    name: str = Field(min_length=1)
    description: str = ""
    body: BodyModel
    gravity_ms2: Vector3 = [0.0, -STANDARD_GRAVITY, 0.0]
    #: catalogue parts the isolators may name (SPEC §8)
    isolator_types: list[IsolatorTypeModel] = []
    isolators: list[IsolatorModel] = Field(min_length=1)
    points: list[PointModel] = []
    excitation: ExcitationModel = ExcitationModel()
    analysis: AnalysisModel = AnalysisModel()
    montecarlo: Optional[MonteCarloModel] = None
    optimization: Optional[OptimizationModel] = None
    report: Optional[ReportModel] = None

    @model_validator(mode="after")
    def _unique_names(self):
        for key, items in (("isolator_types", self.isolator_types), ("isolators", self.isolators),
                           ("points", self.points)):
            seen = set()
            for i, item in enumerate(items):
                if item.name in seen:
                    raise ValueError(f"{key}[{i}].name: the name {item.name!r} is used twice")
                seen.add(item.name)
        types = [t.name for t in self.isolator_types]
        for i, iso in enumerate(self.isolators):
            if iso.type is not None and iso.type not in types:
                known = ", ".join(repr(n) for n in types) if types else "none (add isolator_types)"
                raise ValueError(f"isolators[{i}].type: unknown isolator type {iso.type!r}; the project's types: {known}")
        return self
