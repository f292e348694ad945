"""Base-excitation response of isolators whose stiffness depends on frequency: a direct
solve per frequency, batched.

With the complex factor ``c_i(f)`` of isolator i (:class:`FrequencyDependence`) and
its static 6×6 stiffness ``K_i = T(a_i)^T K_{g,i} T(a_i)``:

.. math::

    K^*(f) = \\sum_i c_i(f)\\,K_i, \\qquad B^*(f) = K^*(f)_{[:, 0:3]}, \\qquad
    H(f) = \\bigl(K^*(f) - \\omega^2 M\\bigr)^{-1} B^*(f), \\qquad T_P(f) = T(P)\\,H(f)

``K*(f)`` is assembled as one matrix product per batch member (the factors times the
stacked ``K_i``), and every frequency of every batch
member (Monte Carlo sample, optimizer design) is one ``numpy.linalg.solve`` over the
stack, in chunks that bound the memory; only the excited base axes are solved for.

When every isolator of a batch member has the same factor ``c(f)`` (one type, one
loss-factor scale: a nominal single-type design, an optimizer population of one type)
``K*(f) = c(f) K_s`` and the static modes ``Φ`` (``Φ^T K_s Φ = Λ``, ``Φ^T M Φ = I``)
diagonalise it exactly at every frequency:

.. math::

    H(f) = \\sum_r \\phi_r\\,\\frac{c(f)\\lambda_r}{c(f)\\lambda_r - \\omega^2}\\,\\phi_r^T M_{[:, 0:3]}

which replaces the 6×6 solve by six divisions. The harmonic and random results have
the layout of :func:`~isolab.core.harmonic.harmonic_response` and
:func:`~isolab.core.random_response.random_response` and the same quadrature, so that
for constant isolators both paths agree to rounding. The outputs (points, isolator
deflections along global and own axes, isolator forces) are rows of one stacked
transfer matrix applied to ``H`` in one matrix product per batch member.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import SystemMatrices, point_transfer, rotation_matrix
from .errors import ModelError
from .excitation import HarmonicExcitation, RandomExcitation
from .frequency_dependence import FrequencyDependence
from .harmonic import HarmonicResult
from .modal import ModalResult, modal_analysis
from .model import MountArrays
from .psd import quadrature_weights
from .random_response import RandomResult
from .units import STANDARD_GRAVITY

__all__ = ["DirectReceptance", "isolator_matrices", "SOLVE_CHUNK"]

#: 6×6 systems per numpy.linalg.solve call (a few kB of work arrays each)
SOLVE_CHUNK = 8192


def isolator_matrices(matrices: SystemMatrices) -> np.ndarray:
    """Static 6×6 stiffness ``T(a_i)^T K_{g,i} T(a_i)`` of every isolator, (..., n, 6, 6)."""
    t = matrices.isolator_transfer
    k = np.swapaxes(t, -1, -2) @ matrices.isolator_stiffness @ t
    return 0.5 * (k + np.swapaxes(k, -1, -2))


def _excitation_columns(mask, coherent):
    """(3, J): base translation per unit input of each solved column (J excited axes, or 1 if coherent)."""
    mask = np.asarray(mask, dtype=float)
    return mask[:, None] if coherent else np.eye(3)[:, np.flatnonzero(mask)]


@dataclass(frozen=True)
class _Rows:
    """Stacked output rows ``y = G H E − O`` (points, isolator deflection global/local, force)."""

    transfer: np.ndarray  # (..., R, 6)
    offset: np.ndarray  # (..., R, 3): subtracted base part (isolator rows), times E
    points: int
    isolators: int
    parts: int  # isolator row groups: 1 (deflection) or 3 (deflection, own axes, force)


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
    static : ModalResult — modes of the static stiffness
    common_factor : bool — every isolator of every batch member has the same ``c_i(f)``
        (then the exact modal form replaces the solve)
    """

    mass: np.ndarray
    isolator_matrices: np.ndarray
    isolator_stiffness: np.ndarray
    positions_m: np.ndarray
    orientation_rad: np.ndarray
    loss_factor: np.ndarray
    dependence: FrequencyDependence
    static: ModalResult
    common_factor: bool

    @classmethod
    def from_arrays(cls, arrays: MountArrays, matrices: SystemMatrices,
                    static: ModalResult | None = None) -> "DirectReceptance":
        """From (batched) mount arrays, their assembled matrices and (optionally) static modes."""
        dep = arrays.frequency_dependence
        n = arrays.positions_m.shape[-2]
        if dep is None:
            dep = FrequencyDependence.constant(n)
        if dep.n_isolators != n:
            raise ModelError(f"frequency_dependence: expected tables for {n} isolators, got {dep.n_isolators}")
        if static is None:
            static = modal_analysis(matrices.mass, matrices.stiffness)
        loss = np.asarray(arrays.loss_factor, dtype=float)
        common = dep.identical_isolators and bool(np.all(loss == loss[..., :1]))
        return cls(
            mass=np.asarray(matrices.mass, dtype=float),
            isolator_matrices=isolator_matrices(matrices),
            isolator_stiffness=matrices.isolator_stiffness,
            positions_m=np.asarray(arrays.positions_m, dtype=float),
            orientation_rad=np.asarray(arrays.orientation_rad, dtype=float),
            loss_factor=loss,
            dependence=dep,
            static=static,
            common_factor=common,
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
        f = np.asarray(frequencies_hz, dtype=float).reshape(-1)
        k = self.isolator_matrices
        c = self.complex_factors(f)
        flat = k.reshape(k.shape[:-2] + (36,)).astype(complex)  # (..., n, 36)
        # one (F × n)·(n × 36) product per batch member
        out = np.matmul(np.swapaxes(c, -1, -2), flat)  # (..., F, 36)
        return out.reshape(out.shape[:-1] + (6, 6))

    def solve(self, frequencies_hz, columns=None) -> np.ndarray:
        """``H(f) E`` with ``H = (K*(f) − ω² M)^{-1} B*(f)``, (..., F, 6, J).

        Parameters
        ----------
        frequencies_hz : (F,) [Hz]
        columns : (3, J), optional — combinations of base axes to solve for (default the
            identity: H itself, CG motion per unit base translation along x, y, z)
        """
        e = np.eye(3) if columns is None else np.asarray(columns, dtype=float)
        f = np.asarray(frequencies_hz, dtype=float).reshape(-1)
        parts = [self._solve_chunk(f[sl], e) for sl in self._chunks(f.size)]
        if not parts:
            return np.zeros(self.batch_shape + (0, 6, e.shape[1]), dtype=complex)
        return np.concatenate(parts, axis=-3)

    def _chunks(self, size, batch=None):
        members = int(np.prod(self.batch_shape if batch is None else batch, dtype=int))
        step = max(1, SOLVE_CHUNK // max(members, 1))
        return [slice(a, min(a + step, size)) for a in range(0, size, step)]

    def _solve_chunk(self, f, e):
        w2 = (2 * np.pi * f) ** 2
        if self.common_factor:
            return self._solve_common(f, w2, e)
        kc = self.complex_stiffness(f)  # (..., F, 6, 6)
        if e.shape == (3, 3) and np.array_equal(e, np.eye(3)):
            b = kc[..., :, :3].copy()  # B* itself (every axis excited, uncorrelated)
        else:
            b = (kc[..., :, :3].reshape(-1, 3) @ e).reshape(kc.shape[:-1] + (e.shape[1],))  # B* E, one product
        # K* − ω² M in place, entry by entry: M has at most 12 non-zero entries
        for r, c in zip(*np.nonzero(self.mass)):
            kc[..., r, c] -= w2 * self.mass[r, c]
        with np.errstate(all="ignore"):
            try:
                return np.linalg.solve(kc, b)
            except np.linalg.LinAlgError:
                return _solve_each(kc, b)

    def _solve_common(self, f, w2, e):
        phi, lam = self.static.shapes, self.static.eigenvalues
        c = self.complex_factors(f)[..., 0, :]  # (..., F): the same for every isolator
        cl = c[..., :, None] * lam[..., None, :]  # (..., F, 6)
        with np.errstate(all="ignore"):
            g = cl / (cl - w2[:, None])
        q = np.swapaxes(phi, -1, -2) @ (self.mass[:, :3] @ e)  # (..., 6, J)
        w = phi[..., :, :, None] * q[..., None, :, :]  # (..., 6 dof, 6 modes, J)
        w = np.swapaxes(w, -2, -3).reshape(w.shape[:-3] + (6, -1))  # (..., modes, dof·J)
        h = np.matmul(g, w)  # (..., F, 6·J)
        return h.reshape(h.shape[:-1] + (6, e.shape[1]))

    # ------------------------------------------------------------------ outputs

    def _rows(self, points_m, e, isolators, deflection_only=False) -> _Rows:
        """Rows of the outputs: ``T(P)``; with isolators ``T(a_i)``, ``R_i T(a_i)``, ``K_{g,i} T(a_i)``
        (only ``T(a_i)`` with ``deflection_only``).

        The isolator rows give ``δ = (T(a_i) H − I) u_b`` and its own-axis and force
        versions, so their base part ``[I, R_i, K_{g,i}] E`` is the offset.
        """
        tp = point_transfer(points_m)  # (..., P, 3, 6)
        p = tp.shape[-3]
        blocks, offsets = [tp], [np.zeros(tp.shape[:-1] + (3,))]
        n = 0
        if isolators:
            ti = point_transfer(self.positions_m)  # (..., n, 3, 6)
            rot = rotation_matrix(self.orientation_rad)
            kg = self.isolator_stiffness
            n = ti.shape[-3]
            eye = np.broadcast_to(np.eye(3), ti.shape[:-1] + (3,))
            if deflection_only:
                blocks, offsets = blocks + [ti], offsets + [eye]
            else:
                blocks, offsets = blocks + [ti, rot @ ti, kg @ ti], offsets + [eye, rot, kg]
        batch = np.broadcast_shapes(*(b.shape[:-3] for b in blocks))
        g = np.concatenate([np.broadcast_to(b, batch + b.shape[-3:]).reshape(batch + (-1, 6)) for b in blocks],
                           axis=-2)
        o = np.concatenate([np.broadcast_to(b, batch + b.shape[-3:]).reshape(batch + (-1, 3)) for b in offsets],
                           axis=-2) @ e
        return _Rows(g, o, p, n, 1 if deflection_only else 3)

    def _outputs(self, rows: _Rows, f, e):
        """Complex outputs (..., R, F, J) at frequencies f (one chunk): the row transfers times H E."""
        h = self.solve(f, e)  # (..., F, 6, J)
        j = e.shape[1]
        ht = np.ascontiguousarray(np.swapaxes(h, -2, -3)).reshape(h.shape[:-3] + (6, -1))  # (..., 6, F·J)
        # real rows times complex columns as one real product on the interleaved parts
        y = np.matmul(rows.transfer, ht.view(float)).view(complex)  # (..., R, F·J)
        y = y.reshape(y.shape[:-1] + (f.size, j))
        p3, n3 = 3 * rows.points, 3 * rows.isolators
        if n3:
            y[..., p3:, :, :] -= rows.offset[..., p3:, None, :]
            if rows.parts == 3:
                # the force rows carry each isolator's complex factor at each frequency
                c = np.repeat(self.complex_factors(f), 3, axis=-2)  # (..., 3n, F)
                y[..., p3 + 2 * n3:, :, :] *= c[..., None]
        return y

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

    def harmonic(self, points_m, excitation: HarmonicExcitation, isolators=True,
                 deflection_only=False) -> HarmonicResult:
        """Tone-by-tone amplitudes, as :func:`~isolab.core.harmonic.harmonic_response`.

        Parameters
        ----------
        points_m : (P, 3) or (..., P, 3) — points relative to the CG [m]
        excitation : HarmonicExcitation — all excited axes in phase
        isolators : bool — also the isolator deflections and forces
        deflection_only : bool — of the isolator quantities only the deflection along
            the global axes (what Monte Carlo collects; the other two are then empty)
        """
        f = excitation.frequencies_hz
        amp = excitation.amplitudes_g
        w2 = (2 * np.pi * f) ** 2
        e = excitation.mask[:, None]  # the excited axes together, in phase
        rows = self._rows(points_m, e, isolators, deflection_only)
        y = self._outputs(rows, f, e)[..., 0] * amp  # (..., R, T) [g]
        y = np.swapaxes(y, -1, -2)  # (..., T, R)
        p3, n3 = 3 * rows.points, 3 * rows.isolators
        acc = np.abs(y[..., :p3]).reshape(y.shape[:-1] + (rows.points, 3))
        disp = acc * (STANDARD_GRAVITY / w2)[:, None, None]
        defl = local = force = np.zeros(acc.shape[:-2] + (0, 3))
        if isolators:
            rel = np.abs(y[..., p3:]) * (STANDARD_GRAVITY / w2)[:, None]  # deflections [m], force [N]
            parts = [rel[..., k * n3:(k + 1) * n3].reshape(rel.shape[:-1] + (rows.isolators, 3))
                     for k in range(rows.parts)]
            defl = parts[0]
            if rows.parts == 3:
                local, force = parts[1], parts[2]
        return HarmonicResult(
            frequencies_hz=f,
            input_acceleration_g=amp,
            acceleration_g=acc,
            displacement_m=disp,
            isolator_deflection_m=defl,
            isolator_deflection_local_m=local,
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
        w2 = (2 * np.pi * f) ** 2
        to_disp = (STANDARD_GRAVITY / w2) ** 2
        w_acc = quadrature_weights(f, s)
        w_disp = quadrature_weights(f, s, extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2
        power, ms = self.random_power(points_m, excitation, f, isolators, w_disp)
        acc_psd = power * s[:, None, None]
        disp_psd = acc_psd * to_disp[:, None, None]
        acc_rms = np.sqrt(np.einsum("...fpi,f->...pi", power, w_acc))
        disp_rms = np.sqrt(np.einsum("...fpi,f->...pi", power, w_disp))
        if isolators:
            defl, local, force = np.sqrt(np.maximum(ms, 0.0))
        else:
            defl = local = force = np.zeros(acc_rms.shape[:-2] + (0, 3))
        return RandomResult(
            frequencies_hz=f,
            input_psd_g2_per_hz=s,
            input_grms=excitation.psd.grms(),
            excited_axes=excitation.mask,
            acceleration_psd_g2_per_hz=acc_psd,
            displacement_psd_m2_per_hz=disp_psd,
            acceleration_grms=acc_rms,
            displacement_rms_m=disp_rms,
            isolator_deflection_rms_m=defl,
            isolator_deflection_local_rms_m=local,
            isolator_force_rms_n=force,
        )


    def random_power(self, points_m, excitation: RandomExcitation, frequencies_hz, isolators=False, weights=None,
                     deflection_only=False):
        """Response power per unit input level and, optionally, isolator mean squares.

        Parameters
        ----------
        points_m : (P, 3) or (..., P, 3) [m]
        excitation : RandomExcitation — its axes and correlation (the level is not used)
        frequencies_hz : (F,) [Hz]
        isolators : bool — also the weighted mean squares of the isolator outputs
        weights : (F,) — quadrature weights of those mean squares per unit ``|T − I|²``
            (``random`` passes the displacement weights, so that they are [m²])
        deflection_only : bool — only the deflection along the global axes (Monte Carlo)

        Returns
        -------
        power : (..., F, P, 3) — ``diag(T S_in T^H) / S`` at the points [-]
        mean_squares : (3, ..., n, 3) or None — Σ_f w_f |·|² of the relative deflection
            (global axes), the same along the own axes, and the force [m², m², N²];
            (1, ..., n, 3) with ``deflection_only``
        """
        f = np.asarray(frequencies_hz, dtype=float)
        e = _excitation_columns(excitation.mask, excitation.correlation == "coherent")
        rows = self._rows(points_m, e, isolators, deflection_only)
        p3, n3 = 3 * rows.points, 3 * rows.isolators
        batch = np.broadcast_shapes(rows.transfer.shape[:-2], self.batch_shape)
        power = np.empty(batch + (p3, f.size))
        ms = np.zeros(batch + (rows.parts * n3,))
        if n3 and weights is None:
            raise ModelError("random_power: expected quadrature weights for the isolator mean squares")
        for sl in self._chunks(f.size, batch):
            y = self._outputs(rows, f[sl], e)  # (..., R, Fc, J), contiguous
            yv = y.view(float)  # (..., R, Fc, 2J): real and imaginary parts
            pw = np.einsum("...k,...k->...", yv, yv)  # Σ_J |y|², (..., R, Fc)
            power[..., sl] = pw[..., :p3, :]
            if n3:
                ms += pw[..., p3:, :] @ weights[sl]
        power = np.swapaxes(power, -1, -2).reshape(batch + (f.size, rows.points, 3))  # (..., F, P, 3)
        if not n3:
            return power, None
        ms = np.stack([ms[..., k * n3:(k + 1) * n3].reshape(batch + (rows.isolators, 3)) for k in range(rows.parts)])
        return power, ms


def _solve_each(dyn, b):
    """Solve per system, NaN for the singular ones (an undamped system exactly at resonance)."""
    flat_a = dyn.reshape(-1, 6, 6)
    flat_b = np.broadcast_to(b, dyn.shape[:-2] + b.shape[-2:]).reshape(-1, 6, b.shape[-1])
    out = np.full(flat_b.shape, np.nan, dtype=complex)
    for i in range(flat_a.shape[0]):
        try:
            out[i] = np.linalg.solve(flat_a[i], flat_b[i])
        except np.linalg.LinAlgError:
            pass
    return out.reshape(dyn.shape[:-2] + b.shape[-2:])
