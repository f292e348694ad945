"""Vibration-profile generators in project files: ``excitation.profile`` <-> core generators.

A project records the parameters of the generator that produced its tones and PSD
(``excitation.profile``, one of the ``kind``-tagged models of :mod:`isolab.io.schema`),
so that the design is reproducible: :func:`regenerate_excitation` rebuilds the
``harmonic`` and ``random`` sections from those parameters, keeping the axes and the
correlation already chosen.
"""

from __future__ import annotations

from ..core.profiles import HelicopterProfile, JetProfile, PropellerProfile, SineOnRandom
from .schema import (
    ExcitationModel,
    HarmonicModel,
    HelicopterProfileModel,
    JetProfileModel,
    ProjectModel,
    PropellerProfileModel,
    RandomModel,
    ToneModel,
)

__all__ = [
    "generator_from_model",
    "model_from_generator",
    "generate_profile",
    "regenerate_excitation",
    "regenerate_project",
    "profile_differences",
]


def generator_from_model(model):
    """The core generator (HelicopterProfile, PropellerProfile or JetProfile) of a profile record."""
    return model.generator()


def model_from_generator(generator):
    """The ``excitation.profile`` record of a core generator (every parameter explicit)."""
    if isinstance(generator, HelicopterProfile):
        tail = generator.tail_rotor_hz is not None
        return HelicopterProfileModel(
            kind="helicopter",
            main_rotor_hz=generator.main_rotor_hz,
            main_rotor_blades=generator.main_rotor_blades,
            main_amplitudes_g=list(generator.main_amplitudes_g),
            tail_rotor_hz=generator.tail_rotor_hz,
            tail_rotor_blades=generator.tail_rotor_blades,
            tail_amplitudes_g=list(generator.tail_amplitudes_g) if tail else None,
            broadband_psd_g2_per_hz=None if generator.broadband is None else generator.broadband.as_pairs(),
            note=generator.note,
        )
    if isinstance(generator, PropellerProfile):
        return PropellerProfileModel(
            kind="propeller",
            blades=generator.blades,
            shaft_rpm=generator.shaft_rpm,
            broadband_g2_per_hz=generator.broadband_g2_per_hz,
            range_hz=list(generator.range_hz),
            peak_levels_g2_per_hz=list(generator.peak_levels_g2_per_hz),
            peak_halfwidth_pct=generator.peak_halfwidth_pct,
            note=generator.note,
        )
    if isinstance(generator, JetProfile):
        return JetProfileModel(kind="jet", psd_g2_per_hz=generator.breakpoints.as_pairs(), scale=generator.scale,
                               note=generator.note)
    raise TypeError(f"expected HelicopterProfile, PropellerProfile or JetProfile, got {type(generator).__name__}")


def generate_profile(model) -> SineOnRandom:
    """The tones and PSD a profile record generates."""
    return model.generator().generate()


def regenerate_excitation(excitation: ExcitationModel, profile=None) -> ExcitationModel:
    """The excitation with its ``harmonic`` / ``random`` sections rebuilt from the profile.

    Parameters
    ----------
    excitation : ExcitationModel — the current section (its axes and correlation are kept)
    profile : a profile record or a core generator, optional — replaces
        ``excitation.profile``; without one the recorded profile is used

    Only the sections the generator produces are replaced: a propeller or jet profile
    (no tones) leaves a hand-made harmonic section alone (sine on random), a helicopter
    profile without broadband leaves the random section alone. Tones of zero
    amplitude are left out.
    """
    if profile is not None and not hasattr(profile, "kind"):
        profile = model_from_generator(profile)
    profile = profile if profile is not None else excitation.profile
    if profile is None:
        raise ValueError("excitation.profile: no generator recorded; nothing to regenerate")
    generated = generate_profile(profile)
    old_h, old_r = excitation.harmonic, excitation.random
    harmonic = old_h
    tones = [(t, lab) for t, lab in zip(generated.tones, generated.labels) if t.acceleration_g > 0]
    if tones:
        harmonic = HarmonicModel(
            axes=list(old_h.axes) if old_h is not None else ["x", "y", "z"],
            tones=[ToneModel(frequency_hz=t.frequency_hz, acceleration_g=t.acceleration_g, label=lab or None)
                   for t, lab in tones],
        )
    random = old_r
    if generated.psd is not None:
        random = RandomModel(
            axes=list(old_r.axes) if old_r is not None else ["x", "y", "z"],
            correlation=old_r.correlation if old_r is not None else "uncorrelated",
            psd_g2_per_hz=generated.psd.as_pairs(),
        )
    return ExcitationModel(harmonic=harmonic, random=random, profile=profile)


def regenerate_project(model: ProjectModel, profile=None) -> ProjectModel:
    """A copy of the project with its excitation regenerated (see :func:`regenerate_excitation`)."""
    return model.model_copy(update={"excitation": regenerate_excitation(model.excitation, profile)})


def profile_differences(excitation: ExcitationModel, rel_tol: float = 1e-9) -> list[str]:
    """How the harmonic / random sections differ from what the recorded profile generates.

    An empty list means the sections the generator produces are exactly its output (or
    no profile is recorded); otherwise one sentence per difference, e.g. after the tones
    were edited by hand.
    """
    if excitation.profile is None:
        return []
    generated = generate_profile(excitation.profile)
    expected = regenerate_excitation(excitation)
    out = []

    def close(a, b):
        return abs(a - b) <= rel_tol * max(abs(a), abs(b), 1e-300)

    produced = {"harmonic": any(t.acceleration_g > 0 for t in generated.tones), "random": generated.psd is not None}
    for key in ("harmonic", "random"):
        if not produced[key]:
            continue
        got, want = getattr(excitation, key), getattr(expected, key)
        if got is None:
            out.append(f"excitation.{key}: missing; the profile generates it")
            continue
        if key == "harmonic":
            rows_got = [(t.frequency_hz, t.acceleration_g if t.acceleration_g is not None else None) for t in got.tones]
            rows_want = [(t.frequency_hz, t.acceleration_g) for t in want.tones]
            if len(rows_got) != len(rows_want):
                out.append(f"excitation.harmonic.tones: {len(rows_got)} tones, the profile generates {len(rows_want)}")
                continue
            for i, ((fg, ag), (fw, aw)) in enumerate(zip(rows_got, rows_want)):
                if not close(fg, fw) or ag is None or not close(ag, aw):
                    out.append(f"excitation.harmonic.tones[{i}]: differs from the profile "
                               f"({fw:g} Hz, {aw:g} g)")
        else:
            if len(got.psd_g2_per_hz) != len(want.psd_g2_per_hz) or not all(
                close(a, c) and close(b, d) for (a, b), (c, d) in zip(got.psd_g2_per_hz, want.psd_g2_per_hz)
            ):
                out.append("excitation.random.psd_g2_per_hz: differs from the profile's PSD")
    return out
