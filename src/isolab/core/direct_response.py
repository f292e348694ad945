"""Base-excitation response of isolators whose stiffness depends on frequency: a direct
solve per frequency, batched.

With the complex factor ``c_i(f)`` of isolator i (:class:`FrequencyDependence`) and
its static 6×6 stiffness ``K_i = T(a_i)^T K_{g,i} T(a_i)``:

.. math::

    K^*(f) = \\sum_i c_i(f)\\,K_i, \\qquad B^*(f) = K^*(f)_{[:, 0:3]}, \\qquad
    H(f) = \\bigl(K^*(f) - \\omega^2 M\\bigr)^{-1} B^*(f), \\qquad T_P(f) = T(P)\\,H(f)

``K*(f)`` is assembled as two real matrix products per batch member (real and
imaginary parts of the factors times the stacked ``K_i``), and every frequency of every
batch member (Monte Carlo sample, optimizer design) is one ``numpy.linalg.solve`` call
over the stack, in chunks that bound the memory. The harmonic and random results have
the layout of :func:`~isolab.core.harmonic.harmonic_response` and
:func:`~isolab.core.random_response.random_response` and the same quadrature, so that
for constant isolators both paths agree to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import SystemMatrices, point_transfer, rotation_matrix
from .errors import ModelError
from .excitation import HarmonicExcitation, RandomExcitation
from .frequency_dependence import FrequencyDependence
from .harmonic import HarmonicResult
from .model import MountArrays
from .psd import quadrature_weights
from .random_response import RandomResult
from .units import STANDARD_GRAVITY

__all__ = ["DirectReceptance", "isolator_matrices", "SOLVE_CHUNK"]

#: 6×6 systems per numpy.linalg.solve call (about 1.5 kB of work arrays each)
SOLVE_CHUNK = 8192


def isolator_matrices(matrices: SystemMatrices) -> np.ndarray:
    """Static 6×6 stiffness ``T(a_i)^T K_{g,i} T(a_i)`` of every isolator, (..., n, 6, 6)."""
    t = matrices.isolator_transfer
    k = np.swapaxes(t, -1, -2) @ matrices.isolator_stiffness @ t
    return 0.5 * (k + np.swapaxes(k, -1, -2))


def _power(y):
    return y.real**2 + y.imag**2


@dataclass(frozen=True)
class DirectReceptance:
    """Frequency-by-frequency receptance of a (batched) mount system.

    Attributes
    ----------
    mass : (6, 6) [kg, kg·m²]
    isolator_matrices : (..., n, 6, 6) static stiffness of each isolator [N/m, N, N·m]
    isolator_stiffness : (..., n, 3, 3) Kg of each isolator, global axes [N/m]
    positions_m : (..., n, 3) [m]
    orientation_rad : (..., n, 3) [rad]
    loss_factor : (..., n) loss-factor scale of each isolator [-]
    dependence : FrequencyDependence
    """

    mass: np.ndarray
    isolator_matrices: np.ndarray
    isolator_stiffness: np.ndarray
    positions_m: np.ndarray
    orientation_rad: np.ndarray
    loss_factor: np.ndarray
    dependence: FrequencyDependence

    @classmethod
    def from_arrays(cls, arrays: MountArrays, matrices: SystemMatrices) -> "DirectReceptance":
        dep = arrays.frequency_dependence
        if dep is None:
            dep = FrequencyDependence.constant(arrays.positions_m.shape[-2])
        n = arrays.positions_m.shape[-2]
        if dep.n_isolators != n:
            raise ModelError(
                f"frequency_dependence: expected tables for {n} isolators, got {dep.n_isolators}"
            )
        return cls(
            mass=np.asarray(matrices.mass, dtype=float),
            isolator_matrices=isolator_matrices(matrices),
            isolator_stiffness=matrices.isolator_stiffness,
            positions_m=np.asarray(arrays.positions_m, dtype=float),
            orientation_rad=np.asarray(arrays.orientation_rad, dtype=float),
            loss_factor=np.asarray(arrays.loss_factor, dtype=float),
            dependence=dep,
        )

    @property
    def batch_shape(self) -> tuple:
        return self.isolator_matrices.shape[:-3]

    # ------------------------------------------------------------------ matrices

    def complex_factors(self, frequencies_hz) -> np.ndarray:
        """``c_i(f)`` of every isolator, (..., n, F) [-]."""
        return self.dependence.complex_factors(self.loss_factor, frequencies_hz)

    def complex_stiffness(self, frequencies_hz) -> np.ndarray:
        """``K*(f) = Σ_i c_i(f) K_i``, (..., F, 6, 6) complex [N/m, N, N·m]."""
        c = self.complex_factors(frequencies_hz)
        return self._assemble(c)

    def _assemble(self, c):
        k = self.isolator_matrices
        flat = k.reshape(k.shape[:-2] + (36,))  # (..., n, 36)
        ct = np.swapaxes(c, -1, -2)  # (..., F, n)
        # two real products per batch member instead of a complex einsum
        out = np.matmul(np.ascontiguousarray(ct.real), flat) + 1j * np.matmul(np.ascontiguousarray(ct.imag), flat)
        return out.reshape(out.shape[:-1] + (6, 6))

    def solve(self, frequencies_hz) -> np.ndarray:
        """``H(f) = (K*(f) − ω² M)^{-1} B*(f)``, (..., F, 6, 3): CG motion per unit base translation."""
        f = np.asarray(frequencies_hz, dtype=float).reshape(-1)
        members = int(np.prod(self.batch_shape, dtype=int))
        step = max(1, SOLVE_CHUNK // max(members, 1))
        parts = [self._solve_chunk(f[a:a + step]) for a in range(0, f.size, step)]
        if not parts:
            return np.zeros(self.batch_shape + (0, 6, 3), dtype=complex)
        return np.concatenate(parts, axis=-3)

    def _solve_chunk(self, f):
        w2 = (2 * np.pi * f) ** 2
        kc = self.complex_stiffness(f)  # (..., F, 6, 6)
        b = kc[..., :, :3].copy()
        dyn = kc - w2[:, None, None] * self.mass
        with np.errstate(all="ignore"):
            try:
                return np.linalg.solve(dyn, b)
            except np.linalg.LinAlgError:
                return _solve_each(dyn, b)

    # ------------------------------------------------------------------ responses

    def transmissibility(self, points_m, frequencies_hz) -> np.ndarray:
        """Complex 3×3 transmissibility base → point, (..., F, P, 3, 3).

        Parameters
        ----------
        points_m : (P, 3) or (..., P, 3) — points relative to the CG [m]
        frequencies_hz : (F,) [Hz]
        """
        h = self.solve(frequencies_hz)
        return np.einsum("...pik,...fkj->...fpij", point_transfer(points_m), h)

    def relative_transmissibility(self, points_m, frequencies_hz) -> np.ndarray:
        """T_P − I: point motion relative to the base, (..., F, P, 3, 3)."""
        return self.transmissibility(points_m, frequencies_hz) - np.eye(3)

    def _isolator_force(self, c, rel):
        """Complex force ``c_i(f) K_{g,i} δ`` across each isolator for δ (..., F, n, 3, J)."""
        kd = np.einsum("...nik,...fnkj->...fnij", self.isolator_stiffness, rel)
        return np.swapaxes(c, -1, -2)[..., None, None] * kd

    def harmonic(self, points_m, excitation: HarmonicExcitation, isolators=True) -> HarmonicResult:
        """Tone-by-tone amplitudes, as :func:`~isolab.core.harmonic.harmonic_response`.

        Parameters
        ----------
        points_m : (P, 3) or (..., P, 3) — points relative to the CG [m]
        excitation : HarmonicExcitation
        isolators : bool — also the isolator deflections and forces
        """
        f = excitation.frequencies_hz
        amp = excitation.amplitudes_g
        w2 = (2 * np.pi * f) ** 2
        base = amp[:, None] * excitation.mask  # (T, 3) [g]
        h = self.solve(f)  # (..., T, 6, 3)
        hb = np.einsum("...tkj,tj->...tk", h, base)  # CG motion per tone [g-equivalent]
        acc = np.einsum("...pik,...tk->...tpi", point_transfer(points_m), hb)
        acc_amp = np.abs(acc)
        disp = acc_amp * (STANDARD_GRAVITY / w2)[:, None, None]
        defl = defl_local = force = np.zeros(acc_amp.shape[:-3] + (f.size, 0, 3))
        if isolators:
            ti = point_transfer(self.positions_m)  # (..., n, 3, 6)
            rel = np.einsum("...nik,...tk->...tni", ti, hb) - base[:, None, :]
            rel_m = -rel * (STANDARD_GRAVITY / w2)[:, None, None]
            rot = rotation_matrix(self.orientation_rad)
            force_c = self._isolator_force(self.complex_factors(f), rel_m[..., None])[..., 0]
            defl = np.abs(rel_m)
            defl_local = np.abs(np.einsum("...nij,...tnj->...tni", rot, rel_m))
            force = np.abs(force_c)
        return HarmonicResult(
            frequencies_hz=f,
            input_acceleration_g=amp,
            acceleration_g=acc_amp,
            displacement_m=disp,
            isolator_deflection_m=defl,
            isolator_deflection_local_m=defl_local,
            isolator_force_n=force,
        )

    def random(self, points_m, excitation: RandomExcitation, frequencies_hz, isolators=True) -> RandomResult:
        """Response PSDs and RMS values on a grid, as :func:`~isolab.core.random_response.random_response`.

        Parameters
        ----------
        points_m : (P, 3) or (..., P, 3) [m]
        excitation : RandomExcitation
        frequencies_hz : (F,) grid covering the PSD's range [Hz]
        isolators : bool — also the isolator deflections and forces (RMS)
        """
        f = np.asarray(frequencies_hz, dtype=float)
        s = excitation.psd(f)
        mask = excitation.mask
        cols = np.flatnonzero(mask)
        coherent = excitation.correlation == "coherent"
        identity = mask[:, None] if coherent else np.eye(3)[:, cols]
        w2 = (2 * np.pi * f) ** 2
        to_disp = (STANDARD_GRAVITY / w2) ** 2
        w_acc = quadrature_weights(f, s)
        w_disp = quadrature_weights(f, s, extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2
        tp = point_transfer(points_m)
        ti = point_transfer(self.positions_m)
        rot = rotation_matrix(self.orientation_rad)
        batch = np.broadcast_shapes(self.batch_shape, tp.shape[:-3])
        power = np.empty(batch + (f.size, tp.shape[-3], 3))
        n = self.positions_m.shape[-2]
        ms = np.zeros((3,) + batch + (n, 3))  # mean squares: deflection, local deflection, force
        members = int(np.prod(batch, dtype=int))
        step = max(1, SOLVE_CHUNK // max(members, 1))
        for a in range(0, f.size, step):
            sl = slice(a, min(a + step, f.size))
            h = self._solve_chunk(f[sl])  # (..., Fc, 6, 3)
            h = h[..., cols].sum(axis=-1, keepdims=True) if coherent else h[..., cols]
            y = np.einsum("...pik,...fkj->...fpij", tp, h)
            power[..., sl, :, :] = _power(y).sum(axis=-1)
            if isolators:
                rel = np.einsum("...nik,...fkj->...fnij", ti, h) - identity
                local = np.einsum("...nik,...fnkj->...fnij", rot, rel)
                force = self._isolator_force(self.complex_factors(f[sl]), rel)
                for k, cols_k in enumerate((rel, local, force)):
                    ms[k] += np.einsum("...fni,f->...ni", _power(cols_k).sum(axis=-1), w_disp[sl])
        acc_psd = power * s[:, None, None]
        disp_psd = acc_psd * to_disp[:, None, None]
        acc_rms = np.sqrt(np.einsum("...fpi,f->...pi", power, w_acc))
        disp_rms = np.sqrt(np.einsum("...fpi,f->...pi", power, w_disp))
        if isolators:
            defl, defl_local, force = np.sqrt(ms)
        else:
            defl = defl_local = force = np.zeros(acc_rms.shape[:-2] + (0, 3))
        return RandomResult(
            frequencies_hz=f,
            input_psd_g2_per_hz=s,
            input_grms=excitation.psd.grms(),
            excited_axes=mask,
            acceleration_psd_g2_per_hz=acc_psd,
            displacement_psd_m2_per_hz=disp_psd,
            acceleration_grms=acc_rms,
            displacement_rms_m=disp_rms,
            isolator_deflection_rms_m=defl,
            isolator_deflection_local_rms_m=defl_local,
            isolator_force_rms_n=force,
        )


def _solve_each(dyn, b):
    """Solve per system, NaN for the singular ones (an undamped system exactly at resonance)."""
    shape = b.shape
    flat_a = dyn.reshape(-1, 6, 6)
    flat_b = np.broadcast_to(b, dyn.shape[:-2] + shape[-2:]).reshape(-1, 6, shape[-1])
    out = np.full(flat_b.shape, np.nan, dtype=complex)
    for i in range(flat_a.shape[0]):
        try:
            out[i] = np.linalg.solve(flat_a[i], flat_b[i])
        except np.linalg.LinAlgError:
            pass
    return out.reshape(dyn.shape[:-2] + shape[-2:])
