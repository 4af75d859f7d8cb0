"""Independent references for the dynamics of a cable robot with heavy elastic cables.

Nothing here imports fastcable. Two references of docs/spec.md ("Dynamics"):

- :func:`lumped_modes_reference`: the lumped-mass model's static equilibrium and its
  undamped linear modes, in plain numpy/scipy. The stiffness is the Hessian of the total
  potential energy taken by central finite differences of its analytic gradient, so it
  does not share the analytic Hessian of the Rust core.
- :func:`moordyn_ringdown`: a free ring-down of the same lumped model integrated by
  MoorDyn (the ``moordyn`` PyPI package, a test-only dependency), with
  :func:`spectral_peaks` to read its frequencies.

The lumped model (docs/spec.md):

- platform: rigid body, pose ``q = [x, y, z, alpha, beta, gamma]``,
  ``R = Rz(gamma) Ry(beta) Rx(alpha)``, centre of mass at ``p = q[:3]``, attachment points
  ``A_i = R a_i + p``, inertia about the centre of mass in platform axes; gravity along -z;
- cable i from its fixed anchor ``B_i`` to ``A_i``: unstrained length ``l0`` cut into ``N``
  equal segments ``l_s = l0 / N``; interior nodes of mass ``w l0 / (N g)``, the two end
  nodes half of that (the one at the anchor fixed, the one at ``A_i`` a point mass on the
  platform); each segment an axial spring that only pulls, ``T = EA (l / l_s - 1)`` for
  ``l > l_s`` and 0 otherwise; gravity on every mass; no damping, drag or bending.

Linearisation coordinates: the platform's displacement ``dx`` and rotation vector
``dtheta`` in the inertial frame (``R -> expm([dtheta]x) R``), then every interior node's
displacement, cable by cable from the platform end to the anchor end.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import cho_factor, cho_solve, eigh
from scipy.optimize import fsolve

Array = NDArray[np.float64]

#: Finite-difference step of the Hessian (m for translations, rad for rotations).
FD_STEP = 1e-5


# ---------------------------------------------------------------------------
# Rotations
# ---------------------------------------------------------------------------
def _rx(a: float) -> Array:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(b: float) -> Array:
    c, s = np.cos(b), np.sin(b)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(g: float) -> Array:
    c, s = np.cos(g), np.sin(g)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_zyx(angles: ArrayLike) -> Array:
    """The project's rotation ``R = Rz(gamma) @ Ry(beta) @ Rx(alpha)``.

    Parameters
    ----------
    angles : array_like, shape (3,)
        ``[alpha, beta, gamma]`` (rad).

    Returns
    -------
    ndarray, shape (3, 3)
        Platform frame -> inertial frame.
    """
    a, b, g = np.asarray(angles, dtype=float)
    out: Array = _rz(g) @ _ry(b) @ _rx(a)
    return out


def angles_zyx(rot: ArrayLike) -> Array:
    """The pose angles ``[alpha, beta, gamma]`` of ``R = Rz(gamma) Ry(beta) Rx(alpha)``.

    Parameters
    ----------
    rot : array_like, shape (3, 3)
        A rotation matrix.

    Returns
    -------
    ndarray, shape (3,)
        ``[alpha, beta, gamma]`` (rad), ``beta`` in ``[-pi/2, pi/2]``.
    """
    r = np.asarray(rot, dtype=float)
    beta = np.arctan2(-r[2, 0], np.hypot(r[0, 0], r[1, 0]))
    return np.array([np.arctan2(r[2, 1], r[2, 2]), beta, np.arctan2(r[1, 0], r[0, 0])])


def rotation_xyz(angles: ArrayLike) -> Array:
    """MoorDyn's body rotation ``R = Rx(roll) @ Ry(pitch) @ Rz(yaw)``.

    MoorDyn 2.7 builds a body's orientation from its (roll, pitch, yaw) as the
    quaternion ``AngleAxis(roll, x) * AngleAxis(pitch, y) * AngleAxis(yaw, z)``, and
    ``GetBodyState`` reads the same convention back: not the project's ZYX order.

    Parameters
    ----------
    angles : array_like, shape (3,)
        ``[roll, pitch, yaw]`` (rad).

    Returns
    -------
    ndarray, shape (3, 3)
        Body frame -> inertial frame.
    """
    a, b, g = np.asarray(angles, dtype=float)
    out: Array = _rx(a) @ _ry(b) @ _rz(g)
    return out


def angles_xyz(rot: ArrayLike) -> Array:
    """MoorDyn's ``[roll, pitch, yaw]`` of ``R = Rx(roll) Ry(pitch) Rz(yaw)``.

    Parameters
    ----------
    rot : array_like, shape (3, 3)
        A rotation matrix.

    Returns
    -------
    ndarray, shape (3,)
        ``[roll, pitch, yaw]`` (rad), ``pitch`` in ``[-pi/2, pi/2]``.
    """
    r = np.asarray(rot, dtype=float)
    pitch = np.arctan2(r[0, 2], np.hypot(r[1, 2], r[2, 2]))
    return np.array([np.arctan2(-r[1, 2], r[2, 2]), pitch, np.arctan2(-r[0, 1], r[0, 0])])


def _skew(v: Array) -> Array:
    """``[v]x`` for v of shape (..., 3): ``[v]x @ u = v x u``."""
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], axis=-1),
            np.stack([v[..., 2], z, -v[..., 0]], axis=-1),
            np.stack([-v[..., 1], v[..., 0], z], axis=-1),
        ],
        axis=-2,
    )


def _expm_so3(theta: Array) -> tuple[Array, Array]:
    """``expm([theta]x)`` and the left Jacobian ``J_l(theta)``, batched over (..., 3).

    ``d expm([theta]x) = [J_l(theta) dtheta]x expm([theta]x)``. Series near 0.
    """
    t2 = np.sum(theta * theta, axis=-1)[..., None, None]
    t = np.sqrt(t2)
    small = t2 < 1e-8
    ts = np.where(small, 1.0, t)
    a = np.where(small, 1.0 - t2 / 6.0, np.sin(ts) / ts)
    b = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(ts)) / ts**2)
    c = np.where(small, 1.0 / 6.0 - t2 / 120.0, (ts - np.sin(ts)) / ts**3)
    k = _skew(theta)
    k2 = k @ k
    eye = np.eye(3)
    return eye + a * k + b * k2, eye + b * k + c * k2


# ---------------------------------------------------------------------------
# Irvine's elastic catenary (the starting shape of the nodes)
# ---------------------------------------------------------------------------
def irvine_shape(h_force: float, v_a: float, ea: float, w: float, s: ArrayLike) -> Array:
    """Points of Irvine's elastic catenary at unstrained arc lengths ``s`` from A.

    Parameters
    ----------
    h_force, v_a : float
        Horizontal force H > 0 and vertical force V_A (N) the cable applies at A
        (``V_A > 0``: the cable leaves A upwards).
    ea, w : float
        Axial stiffness EA (N) and weight per unstrained metre (N/m).
    s : array_like, shape (k,)
        Unstrained arc lengths from A (m).

    Returns
    -------
    ndarray, shape (k, 2)
        ``(x, z)``: horizontal distance from A towards B and height above A (m).
    """
    s = np.asarray(s, dtype=float)
    u0 = v_a / h_force
    u = (v_a + w * s) / h_force
    x = h_force * s / ea + h_force / w * (np.arcsinh(u) - np.arcsinh(u0))
    z = (v_a * s + 0.5 * w * s**2) / ea + h_force / w * (np.sqrt(1 + u**2) - np.sqrt(1 + u0**2))
    return np.stack([x, z], axis=-1)


def irvine_forces(
    span: float, height: float, l0: float, ea: float, w: float
) -> tuple[float, float]:
    """H and V_A of the elastic catenary of span ``span`` and height ``height`` (B over A).

    Solved with ``scipy.optimize.fsolve`` on Irvine's equations at ``s = l0`` in
    ``(log H, V_A)``, from the straight chord's tension.

    Parameters
    ----------
    span, height : float
        Horizontal distance A -> B (m, > 0) and ``z_B - z_A`` (m).
    l0, ea, w : float
        Unstrained length (m), EA (N), weight per unstrained metre (N/m).

    Returns
    -------
    (float, float)
        ``H`` (N) and ``V_A`` (N) at the platform end A.
    """
    chord = float(np.hypot(span, height))
    t0 = max(ea * (chord / l0 - 1.0), 0.5 * w * l0)
    h0 = t0 * span / chord
    y0 = np.array([np.log(h0), t0 * height / chord - 0.5 * w * l0])

    def residual(y: Array) -> Array:
        xz = irvine_shape(float(np.exp(y[0])), float(y[1]), ea, w, [l0])[0]
        out: Array = (xz - np.array([span, height])) / l0
        return out

    y, _, _, msg = fsolve(residual, y0, xtol=1e-13, full_output=True)
    if np.max(np.abs(residual(y))) > 1e-11:
        raise RuntimeError(f"Irvine catenary did not converge: {msg}")
    return float(np.exp(y[0])), float(y[1])


# ---------------------------------------------------------------------------
# The lumped model's potential energy and its gradient
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _Lumped:
    anchors: Array  # (m, 3)
    attachments: Array  # (m, 3) platform frame
    ea: Array  # (m,)
    ls: Array  # (m,) unstrained segment length
    w_node: Array  # (m,) weight of an interior node (N)
    mass: float
    gravity: float
    n_seg: int

    @property
    def m(self) -> int:
        return int(self.anchors.shape[0])

    def chains(self, p: Array, rot: Array, nodes: Array) -> tuple[Array, Array]:
        """All node positions (B, m, N+1, 3) from A (k = 0) to the anchor (k = N), and r_i."""
        r = np.einsum("...jk,ik->...ij", rot, self.attachments)  # (B, m, 3) = R a_i
        a_pts = r + p[..., None, :]
        b_pts = np.broadcast_to(self.anchors, a_pts.shape)
        return np.concatenate([a_pts[..., None, :], nodes, b_pts[..., None, :]], axis=-2), r

    def energy(self, p: Array, rot: Array, nodes: Array) -> Array:
        """Total potential energy (J), batched over the leading axis."""
        chain, _ = self.chains(p, rot, nodes)
        d = np.diff(chain, axis=-2)
        ln = np.linalg.norm(d, axis=-1)
        stretch = np.maximum(ln - self.ls[:, None], 0.0)
        springs = np.sum(0.5 * (self.ea / self.ls)[:, None] * stretch**2, axis=(-2, -1))
        heights = chain[..., 2]
        weights = (
            np.sum(self.w_node[:, None] * heights[..., 1:-1], axis=(-2, -1))
            + np.sum(0.5 * self.w_node * heights[..., 0], axis=-1)
            + self.mass * self.gravity * p[..., 2]
        )
        out: Array = springs + weights
        return out

    def gradient(self, p: Array, rot: Array, nodes: Array) -> tuple[Array, Array, Array]:
        """dU/dx (B, 3), the moment-like dU/dtheta at theta = 0 (B, 3), dU/dnodes (B, m, N-1, 3)."""
        chain, r = self.chains(p, rot, nodes)
        d = np.diff(chain, axis=-2)
        ln = np.linalg.norm(d, axis=-1)
        tension = (self.ea[:, None] * (ln / self.ls[:, None] - 1.0)) * (ln > self.ls[:, None])
        f = (tension / ln)[..., None] * d  # (B, m, N, 3): dU/d(end k+1) of segment k
        g = np.zeros_like(chain)
        g[..., :-1, :] -= f
        g[..., 1:, :] += f
        g[..., 1:-1, 2] += self.w_node[:, None]
        g[..., 0, 2] += 0.5 * self.w_node
        g_a = g[..., 0, :]  # (B, m, 3)
        g_x = np.sum(g_a, axis=-2)
        g_x[..., 2] += self.mass * self.gravity
        g_th = np.sum(np.cross(r, g_a), axis=-2)
        return g_x, g_th, g[..., 1:-1, :]


@dataclass
class _State:
    p: Array  # (3,)
    rot: Array  # (3, 3)
    nodes: Array  # (m, N-1, 3)

    def displaced(self, delta: Array) -> tuple[Array, Array, Array, Array]:
        """Batched states at local coordinates delta (B, ndof) and their J_l(theta)."""
        exp, jl = _expm_so3(delta[:, 3:6])
        return (
            self.p + delta[:, :3],
            exp @ self.rot,
            self.nodes + delta[:, 6:].reshape((-1, *self.nodes.shape)),
            jl,
        )


def _local_gradient(model: _Lumped, state: _State, delta: Array) -> Array:
    """The exact gradient of U in the local coordinates, at each row of delta (B, ndof)."""
    p, rot, nodes, jl = state.displaced(delta)
    g_x, g_th, g_n = model.gradient(p, rot, nodes)
    g_rot = np.einsum("bji,bj->bi", jl, g_th)  # J_l(theta)^T (r x dU/dA)
    return np.concatenate([g_x, g_rot, g_n.reshape(len(delta), -1)], axis=1)


def _fd_hessian(model: _Lumped, state: _State, ndof: int, chunk: int = 256) -> Array:
    """Central finite differences of the analytic gradient, symmetrised."""
    hess = np.empty((ndof, ndof))
    for start in range(0, ndof, chunk):
        cols = np.arange(start, min(start + chunk, ndof))
        steps = np.zeros((len(cols), ndof))
        steps[np.arange(len(cols)), cols] = FD_STEP
        g_plus = _local_gradient(model, state, steps)
        g_minus = _local_gradient(model, state, -steps)
        hess[:, cols] = ((g_plus - g_minus) / (2.0 * FD_STEP)).T
    out: Array = 0.5 * (hess + hess.T)
    return out


def _apply(state: _State, step: Array) -> _State:
    exp, _ = _expm_so3(step[3:6])
    return _State(
        state.p + step[:3], exp @ state.rot, state.nodes + step[6:].reshape(state.nodes.shape)
    )


def _energy(model: _Lumped, state: _State) -> float:
    return float(model.energy(state.p[None], state.rot[None], state.nodes[None])[0])


def _equilibrium(
    model: _Lumped, state: _State, tol: float, max_iter: int = 60
) -> tuple[_State, Array, float, int]:
    """Damped Newton on grad U = 0 with the FD Hessian, energy backtracking and a shift.

    Stops when ``max |grad U| < tol``, or below ``100 tol`` once a Newton step no longer
    halves it (the rounding floor, ``eps EA`` a segment, grows with the segment count).
    """
    ndof = 6 + state.nodes.size
    zero = np.zeros((1, ndof))
    previous = np.inf
    for it in range(max_iter):
        g = _local_gradient(model, state, zero)[0]
        gnorm = float(np.max(np.abs(g)))
        hess = _fd_hessian(model, state, ndof)
        # Converged, or stalled on the rounding floor of the tensions close to tol.
        if gnorm < tol or (gnorm < 100.0 * tol and gnorm > 0.5 * previous):
            return state, hess, gnorm, it
        previous = gnorm
        shift = 0.0
        diag_scale = float(np.max(np.abs(np.diag(hess))))
        while True:
            try:
                factor = cho_factor(hess + shift * np.eye(ndof))
                break
            except np.linalg.LinAlgError:
                shift = max(2.0 * shift, 1e-8 * diag_scale)
        step = -cho_solve(factor, g)
        e0 = _energy(model, state)
        slope = float(g @ step)
        alpha = 1.0
        while alpha > 1e-10:
            trial = _apply(state, alpha * step)
            e1 = _energy(model, trial)
            # Near convergence the energy change drowns in rounding: accept the full step.
            if e1 <= e0 + 1e-4 * alpha * slope or abs(e1 - e0) < 1e-13 * max(abs(e0), 1.0):
                break
            alpha *= 0.5
        state = trial
    g = _local_gradient(model, state, zero)[0]
    raise RuntimeError(
        f"lumped equilibrium did not converge in {max_iter} Newton steps "
        f"(|grad| = {np.max(np.abs(g)):.3e} N)"
    )


# ---------------------------------------------------------------------------
# Public: the lumped model's modes
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class LumpedModes:
    """Undamped linear modes of the lumped model about its static equilibrium.

    Attributes
    ----------
    frequency_hz : ndarray, shape (n,)
        Natural frequencies (Hz), ascending.
    pose : ndarray, shape (6,)
        The lumped static equilibrium pose ``[x, y, z, alpha, beta, gamma]`` (m, rad).
    platform_energy : ndarray, shape (n,)
        ``phi^T M_pp phi / phi^T M phi``: the platform's share (its 6x6 block, with the
        cables' end point masses) of each mode's kinetic energy.
    platform_shape : ndarray, shape (n, 6)
        The platform part ``(dx, dtheta)`` of each mass-normalised mode (sign arbitrary).
    nodes : ndarray, shape (m, N - 1, 3)
        Interior node positions at equilibrium (m), platform end first.
    gradient_norm : float
        ``max |dU/dq|`` at the equilibrium (N, N m).
    newton_steps : int
        Newton steps the equilibrium took.
    stiffness, mass_matrix : ndarray, shape (ndof, ndof)
        K (finite-difference Hessian) and M in the linearisation coordinates.
    """

    frequency_hz: Array
    pose: Array
    platform_energy: Array
    platform_shape: Array
    nodes: Array
    gradient_norm: float
    newton_steps: int
    stiffness: Array
    mass_matrix: Array


def _inputs(
    anchors: ArrayLike,
    attachments: ArrayLike,
    lengths: ArrayLike,
    ea: ArrayLike,
    w: ArrayLike,
    pose: ArrayLike,
) -> tuple[Array, Array, Array, Array, Array, Array]:
    b = np.asarray(anchors, dtype=float)
    a = np.asarray(attachments, dtype=float)
    if b.ndim != 2 or b.shape[1] != 3 or a.shape != b.shape:
        raise ValueError(f"anchors and attachments must be (m, 3), got {b.shape}, {a.shape}")
    m = b.shape[0]
    l0 = np.broadcast_to(np.asarray(lengths, dtype=float), (m,)).copy()
    ea_v = np.broadcast_to(np.asarray(ea, dtype=float), (m,)).copy()
    w_v = np.broadcast_to(np.asarray(w, dtype=float), (m,)).copy()
    q = np.asarray(pose, dtype=float)
    if q.shape != (6,):
        raise ValueError(f"pose must be (6,), got {q.shape}")
    if np.any(l0 <= 0) or np.any(ea_v <= 0) or np.any(w_v <= 0):
        raise ValueError("lengths, ea and w must be positive")
    return b, a, l0, ea_v, w_v, q


def catenary_nodes(
    anchors: ArrayLike,
    attachments: ArrayLike,
    lengths: ArrayLike,
    ea: ArrayLike,
    w: ArrayLike,
    pose: ArrayLike,
    segments: int,
) -> Array:
    """Interior nodes on each cable's elastic catenary at equal unstrained arc length.

    Parameters
    ----------
    anchors, attachments : array_like, shape (m, 3)
        ``B_i`` (inertial) and ``a_i`` (platform frame), m.
    lengths, ea, w : array_like, shape (m,) or scalar
        Unstrained lengths (m), EA (N), weight per unstrained metre (N/m).
    pose : array_like, shape (6,)
        Platform pose (m, rad).
    segments : int
        Segments per cable N.

    Returns
    -------
    ndarray, shape (m, N - 1, 3)
        Node k at unstrained arc ``k l0 / N`` from ``A_i`` (m).
    """
    b, a, l0, ea_v, w_v, q = _inputs(anchors, attachments, lengths, ea, w, pose)
    a_pts = a @ rotation_zyx(q[3:]).T + q[:3]
    out = np.empty((b.shape[0], segments - 1, 3))
    s = np.arange(1, segments) * l0[:, None] / segments
    for i in range(b.shape[0]):
        d = b[i] - a_pts[i]
        span = float(np.hypot(d[0], d[1]))
        e = np.array([d[0], d[1], 0.0]) / span
        h_f, v_a = irvine_forces(span, float(d[2]), float(l0[i]), float(ea_v[i]), float(w_v[i]))
        xz = irvine_shape(h_f, v_a, float(ea_v[i]), float(w_v[i]), s[i])
        out[i] = a_pts[i] + xz[:, :1] * e + xz[:, 1:] * np.array([0.0, 0.0, 1.0])
    return out


def lumped_modes_reference(
    anchors: ArrayLike,
    attachments: ArrayLike,
    lengths: ArrayLike,
    ea: ArrayLike,
    w: ArrayLike,
    mass: float,
    inertia: ArrayLike,
    gravity: float,
    pose: ArrayLike,
    segments: int,
    n: int = 12,
    tol: float | None = None,
) -> LumpedModes:
    """Static equilibrium and lowest undamped modes of the lumped-mass cable robot.

    The unknowns of the statics are the platform pose and every interior node; the
    start is the platform at ``pose`` with the nodes on each cable's elastic catenary
    (Irvine, solved with ``fsolve``). Damped Newton in the linearisation coordinates
    (platform ``dx``, inertial rotation vector ``dtheta``, node displacements), with the
    Hessian from central differences (step :data:`FD_STEP`) of the analytic gradient of
    the potential energy, energy backtracking and a diagonal shift when the Hessian is not
    positive definite, drives ``max |grad U|`` below ``tol``. The stiffness is that
    Hessian at the equilibrium; the mass matrix has the platform block
    ``[[M I, -S], [S, R J R^T - sum m_A [r]x^2]]`` (``M = mass + sum m_A``,
    ``S = sum m_A [r]x``, ``r = A_i - p``) and the interior nodes' masses on its diagonal;
    ``scipy.linalg.eigh(K, M)`` gives the modes.

    Parameters
    ----------
    anchors : array_like, shape (m, 3)
        Fixed anchors ``B_i`` (m), inertial frame.
    attachments : array_like, shape (m, 3)
        Platform points ``a_i`` (m), platform frame (relative to the centre of mass).
    lengths : array_like, shape (m,)
        Unstrained lengths ``l0`` (m).
    ea, w : array_like, shape (m,) or scalar
        Axial stiffness EA (N) and weight per unstrained metre (N/m).
    mass : float
        Platform mass (kg), without the cables' end point masses.
    inertia : array_like, shape (3,) or (3, 3)
        Platform inertia about its centre of mass in platform axes (kg m^2); (3,) is the
        diagonal.
    gravity : float
        g (m/s^2).
    pose : array_like, shape (6,)
        Start pose ``[x, y, z, alpha, beta, gamma]`` (m, rad).
    segments : int
        Segments per cable N (>= 2).
    n : int
        Number of modes returned.
    tol : float, optional
        Bound on ``max |grad U|`` (N, N m) at the equilibrium; by default
        ``1e-13 max(EA)``, some 500 times the rounding floor of the segment tensions
        (``eps EA``): 8e-7 N on FAST 40 m. Within ``100 tol``, a Newton step that no
        longer halves the gradient (its rounding floor) also ends the solve.

    Returns
    -------
    LumpedModes
        Frequencies (Hz, ascending), the equilibrium pose, the platform's energy share and
        shape of each mode, and the matrices.
    """
    b, a, l0, ea_v, w_v, q = _inputs(anchors, attachments, lengths, ea, w, pose)
    if segments < 2:
        raise ValueError(f"segments must be >= 2, got {segments}")
    inertia_m = np.asarray(inertia, dtype=float)
    if inertia_m.shape == (3,):
        inertia_m = np.diag(inertia_m)
    if inertia_m.shape != (3, 3):
        raise ValueError(f"inertia must be (3,) or (3, 3), got {inertia_m.shape}")
    model = _Lumped(b, a, ea_v, l0 / segments, w_v * l0 / segments, mass, gravity, segments)
    nodes0 = catenary_nodes(b, a, l0, ea_v, w_v, q, segments)
    tol_v = 1e-13 * float(np.max(ea_v)) if tol is None else tol
    state, hess, gnorm, steps = _equilibrium(
        model, _State(q[:3].copy(), rotation_zyx(q[3:]), nodes0), tol_v
    )

    ndof = hess.shape[0]
    m_node = model.w_node / gravity  # interior node mass (kg)
    m_end = 0.5 * m_node  # the point masses at A_i
    r = a @ state.rot.T  # A_i - p
    rx = _skew(r)
    s_mat = np.einsum("i,ijk->jk", m_end, rx)
    m_pp = np.zeros((6, 6))
    m_pp[:3, :3] = (mass + m_end.sum()) * np.eye(3)
    m_pp[:3, 3:] = -s_mat
    m_pp[3:, :3] = s_mat
    m_pp[3:, 3:] = state.rot @ inertia_m @ state.rot.T - np.einsum("i,ijk->jk", m_end, rx @ rx)
    mass_matrix = np.zeros((ndof, ndof))
    mass_matrix[:6, :6] = m_pp
    idx = np.arange(6, ndof)
    mass_matrix[idx, idx] = np.repeat(m_node, 3 * (segments - 1))

    vals, vecs = eigh(hess, mass_matrix, subset_by_index=[0, n - 1])
    if vals[0] <= 0:
        raise RuntimeError(f"the lumped equilibrium is not stable: eigenvalue {vals[0]:.3e}")
    phi_p = vecs[:6]
    energy = np.einsum("in,ij,jn->n", phi_p, m_pp, phi_p) / np.einsum(
        "in,ij,jn->n", vecs, mass_matrix, vecs
    )
    pose_eq = np.concatenate([state.p, angles_zyx(state.rot)])
    return LumpedModes(
        frequency_hz=np.sqrt(vals) / (2.0 * np.pi),
        pose=pose_eq,
        platform_energy=energy,
        platform_shape=phi_p.T.copy(),
        nodes=state.nodes,
        gradient_norm=gnorm,
        newton_steps=steps,
        stiffness=hess,
        mass_matrix=mass_matrix,
    )


# ---------------------------------------------------------------------------
# MoorDyn ring-down
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class RingDown:
    """A MoorDyn ring-down of the lumped model.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Times (s), from 0 (the kicked start, at rest) in steps of ``dt_out``.
    poses : ndarray, shape (n_t, 6)
        The body's ``[x, y, z, alpha, beta, gamma]`` in the project's frame (z shifted back,
        angles converted from MoorDyn's XYZ to the project's ZYX convention).
    wall_s : float
        Wall time (s) of MoorDyn reading the file, starting and integrating.
    input_file : str
        The MoorDyn input file that was run (its text).
    """

    t: Array
    poses: Array
    wall_s: float
    input_file: str


def moordyn_input(
    anchors: ArrayLike,
    attachments: ArrayLike,
    lengths: ArrayLike,
    ea: ArrayLike,
    w: ArrayLike,
    mass: float,
    inertia_diag: ArrayLike,
    gravity: float,
    pose: ArrayLike,
    segments: int,
    dt: float = 1e-4,
    z_shift: float = -100.0,
    scheme: str = "RK4",
    diameter: float = 0.008,
    damping: ArrayLike | None = None,
) -> str:
    """The MoorDyn v2 input file of the lumped model in air, the body at ``pose`` at rest.

    Everything is shifted by ``z_shift`` below MoorDyn's water surface; the fluid density is
    1e-6 kg/m^3 and every drag and added-mass coefficient 0; the line type has mass
    ``w / g`` per metre, ``EA`` and the internal damping ``BA`` of ``damping`` (one line
    type per cable); the
    body is ``Free`` with its reference point at the centre of mass, no volume, its
    initial angles in MoorDyn's XYZ convention (degrees); anchors are ``Fixed`` points and
    the attachments ``Body1`` points; line i runs from its body point (MoorDyn's end A) to
    its anchor (end B).

    Parameters
    ----------
    anchors, attachments, lengths, ea, w, mass, gravity, pose, segments
        As :func:`lumped_modes_reference`.
    inertia_diag : array_like, shape (3,)
        ``[Ixx, Iyy, Izz]`` about the centre of mass (kg m^2).
    dt : float
        MoorDyn's internal step ``dtM`` (s).
    z_shift : float
        Added to every z (m).
    scheme : str
        MoorDyn's ``tScheme``.
    diameter : float
        Line diameter (m): only buoyancy in a 1e-6 kg/m^3 fluid.
    damping : array_like, shape (m,), optional
        Each line's internal damping ``BA`` (N s; MoorDyn's line-type column, a
        segment's damping force ``BA`` times its strain rate). Default 0.

    Returns
    -------
    str
        The input file's text.
    """
    b, a, l0, ea_v, w_v, q = _inputs(anchors, attachments, lengths, ea, w, pose)
    inertia_v = np.asarray(inertia_diag, dtype=float)
    if inertia_v.shape != (3,):
        raise ValueError(f"inertia_diag must be (3,), got {inertia_v.shape}")
    m = b.shape[0]
    ba = np.zeros(m) if damping is None else np.broadcast_to(np.asarray(damping, dtype=float), (m,))
    rpy = np.degrees(angles_xyz(rotation_zyx(q[3:])))
    depth = 10.0 * abs(z_shift) + 10.0 * float(np.max(np.abs(b[:, 2])))
    lines = ["--------------------- MoorDyn Input File -------------------------------"]
    lines.append("fastcable lumped-model reference (robot in air)")
    lines.append("---------------------- LINE TYPES -----------------------------------")
    lines.append("TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx")
    lines.append("(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)")
    for i in range(m):
        lines.append(
            f"cable{i + 1} {diameter:.6g} {w_v[i] / gravity:.17g} {ea_v[i]:.17g} "
            f"{ba[i]:.17g} 0.0 0.0 0.0 0.0 0.0"
        )
    lines.append("---------------------- BODIES -----------------------------------")
    lines.append("ID Attachment X0 Y0 Z0 r0 p0 y0 Mass CG* I* Volume CdA* Ca*")
    lines.append("(#) (word) (m) (m) (m) (deg) (deg) (deg) (kg) (m) (kg-m^2) (m^3) (m^2) (-)")
    inertia_s = "|".join(f"{v:.17g}" for v in inertia_v)
    lines.append(
        f"1 Free {q[0]:.17g} {q[1]:.17g} {q[2] + z_shift:.17g} "
        f"{rpy[0]:.17g} {rpy[1]:.17g} {rpy[2]:.17g} {mass:.17g} 0 {inertia_s} 0 0 0"
    )
    lines.append("---------------------- POINTS -----------------------------------")
    lines.append("ID Attachment X Y Z Mass Volume CdA Ca")
    lines.append("(#) (word/ID) (m) (m) (m) (kg) (m^3) (m^2) (-)")
    for i in range(m):
        lines.append(
            f"{i + 1} Fixed {b[i, 0]:.17g} {b[i, 1]:.17g} {b[i, 2] + z_shift:.17g} 0 0 0 0"
        )
    for i in range(m):
        lines.append(f"{m + i + 1} Body1 {a[i, 0]:.17g} {a[i, 1]:.17g} {a[i, 2]:.17g} 0 0 0 0")
    lines.append("---------------------- LINES -----------------------------------")
    lines.append("ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs")
    lines.append("(#) (name) (ID) (ID) (m) (-) (-)")
    for i in range(m):
        lines.append(f"{i + 1} cable{i + 1} {m + i + 1} {i + 1} {l0[i]:.17g} {segments} -")
    lines.append("---------------------- OPTIONS -----------------------------------")
    lines.append("0 writeLog")
    lines.append(f"{dt:.17g} dtM")
    lines.append(f"{scheme} tScheme")
    lines.append(f"{gravity:.17g} g")
    lines.append("1e-6 rho")
    lines.append(f"{depth:.17g} WtrDpth")
    lines.append("1 disableOutput")
    lines.append("1 disableOutTime")
    lines.append("------------------------- need this line ---------------------------")
    return "\n".join(lines) + "\n"


def moordyn_ringdown(
    anchors: ArrayLike,
    attachments: ArrayLike,
    lengths: ArrayLike,
    ea: ArrayLike,
    w: ArrayLike,
    mass: float,
    inertia_diag: ArrayLike,
    gravity: float,
    pose: ArrayLike,
    segments: int,
    duration: float,
    kick: ArrayLike,
    dt: float = 1e-4,
    dt_out: float = 0.01,
    z_shift: float = -100.0,
    scheme: str = "RK4",
    quiet: bool = True,
    damping: ArrayLike | None = None,
) -> RingDown:
    """Free ring-down of the lumped model in MoorDyn from the kicked pose at rest.

    The body starts at ``pose + kick`` at rest, each line on its static catenary between
    its end points there (``Init_NoIC``: no static relaxation), and moves freely: MoorDyn
    oscillates about its own lumped equilibrium, damped only by ``damping``. See
    :func:`moordyn_input` for the setup. MoorDyn integrates explicitly: ``dt`` must
    resolve the highest axial mode of a segment, about ``2 (N / l0) sqrt(EA g / w)``
    rad/s (with RK4, ``dt`` below about ``2.8`` over it); a step that is too large blows
    up, reported as ``RuntimeError``. On FAST 40 m (l0 = 21.6 m at the home pose) with
    N = 10, RK4 is stable at 7e-4 s and grows without bound at 8e-4 s; measured cost
    (wall per simulated second): N = 10 at 5e-4 s about 0.1-0.2 s, N = 20 at 2.5e-4 s
    about 0.4 s, N = 40 at 1.5e-4 s about 1.8 s.

    Parameters
    ----------
    anchors, attachments, lengths, ea, w, mass, gravity, pose, segments
        As :func:`lumped_modes_reference`.
    inertia_diag : array_like, shape (3,)
        ``[Ixx, Iyy, Izz]`` about the centre of mass (kg m^2).
    duration : float
        Simulated time (s).
    kick : array_like, shape (6,)
        Offset of the start pose from ``pose`` (m, rad), e.g. 1 mm and 0.3 mrad.
    dt : float
        MoorDyn's internal step (s).
    dt_out : float
        Sampling step of the returned record (s).
    z_shift : float
        MoorDyn's frame is the project's shifted by this in z (m); the output is shifted back.
    scheme : str
        MoorDyn's time scheme.
    quiet : bool
        Send what MoorDyn prints while it reads the file and starts (to the process's
        standard output and error) to /dev/null.
    damping : array_like, shape (m,), optional
        Each line's internal damping ``BA`` (N s), as :func:`moordyn_input`.

    Returns
    -------
    RingDown
        Times, poses (the project's frame and angles), wall time and the input file.
    """
    import moordyn

    q0 = np.asarray(pose, dtype=float) + np.asarray(kick, dtype=float)
    text = moordyn_input(
        anchors,
        attachments,
        lengths,
        ea,
        w,
        mass,
        inertia_diag,
        gravity,
        q0,
        segments,
        dt=dt,
        z_shift=z_shift,
        scheme=scheme,
        damping=damping,
    )
    n_out = round(duration / dt_out)
    t: Array = np.arange(n_out + 1, dtype=np.float64) * dt_out
    poses = np.empty((n_out + 1, 6))
    with tempfile.TemporaryDirectory(prefix="fastcable-moordyn-") as tmp:
        path = Path(tmp) / "robot.txt"
        path.write_text(text)
        start = time.perf_counter()
        with _silenced(quiet):
            system: Any = moordyn.Create(str(path))
            status = moordyn.Init_NoIC(system, [], [])
        try:
            if status != 0:
                raise RuntimeError(f"MoorDyn Init_NoIC failed ({status})")
            body = moordyn.GetBody(system, 1)
            poses[0] = _body_pose(body, z_shift)
            for k in range(n_out):
                try:
                    moordyn.Step(system, [], [], float(t[k]), dt_out)
                except RuntimeError as err:
                    raise RuntimeError(
                        f"MoorDyn failed at t = {t[k]:.4g} s (dt = {dt} s too large for "
                        f"{segments} segments?): {err}"
                    ) from err
                poses[k + 1] = _body_pose(body, z_shift)
            wall = time.perf_counter() - start
        finally:
            moordyn.Close(system)
    if not np.all(np.isfinite(poses)):
        raise RuntimeError(f"MoorDyn diverged (dt = {dt} s too large for {segments} segments?)")
    return RingDown(t=t, poses=poses, wall_s=wall, input_file=text)


@contextlib.contextmanager
def _silenced(quiet: bool) -> Iterator[None]:
    """Redirect the file descriptors 1 and 2 (MoorDyn's C++ banner and log) to /dev/null."""
    if not quiet:
        yield
        return
    libc = ctypes.CDLL(None)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in [*saved, devnull]:
            os.close(fd)


def _body_pose(body: Any, z_shift: float) -> Array:
    import moordyn

    r, _ = moordyn.GetBodyState(body)
    r = np.asarray(r, dtype=float)
    return np.concatenate([r[:2], [r[2] - z_shift], angles_zyx(rotation_xyz(r[3:]))])


# ---------------------------------------------------------------------------
# Spectra
# ---------------------------------------------------------------------------
def spectral_peaks(
    t: ArrayLike,
    x: ArrayLike,
    fmin: float,
    fmax: float,
    k: int,
    pad: int = 16,
    rel_floor: float = 0.04,
) -> tuple[Array, Array]:
    """The ``k`` largest spectral peaks of a uniformly sampled signal in ``[fmin, fmax]``.

    The mean is removed, a Hann window applied, the record zero-padded to ``pad`` times
    its length (at least), and each local maximum of the amplitude spectrum refined by a
    parabola through the log amplitudes of its bin and its two neighbours.

    Resolution: the FFT of a record of length ``T = t[-1] - t[0]`` has bins ``1 / T``
    apart; the Hann window's main lobe is ``4 / T`` wide (null to null), so two peaks of
    similar height are told apart only if they are some ``2 / T`` apart or more, and a
    weaker peak within about ``2 / T`` of a stronger one is lost in its main lobe (and a
    close neighbour pulls a peak's estimate). An isolated peak is located much better than
    ``1 / T``: with the padding and the log-parabola, to a small fraction of a bin.
    The Hann window's side lobes (the first -31.5 dB, 2.7% of their peak, some
    ``2.4 / T`` to either side) are local maxima too: ``rel_floor`` drops every maximum
    below that fraction of the largest, which removes them (and true peaks as weak).

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform sample times (s).
    x : array_like, shape (n,) or (n, c)
        Signal(s); with several columns their power spectra are summed.
    fmin, fmax : float
        Frequency band searched (Hz).
    k : int
        Number of peaks returned (fewer if the band has fewer local maxima).
    pad : int
        Zero-padding factor.
    rel_floor : float
        Maxima below ``rel_floor`` times the largest one in the band are dropped.

    Returns
    -------
    frequency_hz : ndarray, shape (<= k,)
        Peak frequencies (Hz), ascending.
    amplitude : ndarray, shape (<= k,)
        Their interpolated amplitudes (the signal's units, up to the window's gain).
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    dt = float(np.mean(np.diff(t)))
    n = len(t)
    n_fft = 1 << int(np.ceil(np.log2(n * pad)))
    win = np.hanning(n)[:, None]
    spec = np.fft.rfft((x - x.mean(axis=0)) * win, n=n_fft, axis=0)
    amp = np.sqrt(np.sum(np.abs(spec) ** 2, axis=1)) * 2.0 / np.sum(win)
    freq = np.fft.rfftfreq(n_fft, dt)
    df = freq[1]
    inner = np.arange(1, len(amp) - 1)
    is_peak = (amp[inner] > amp[inner - 1]) & (amp[inner] >= amp[inner + 1])
    is_peak &= (freq[inner] >= fmin) & (freq[inner] <= fmax)
    idx = inner[is_peak]
    if len(idx):
        idx = idx[amp[idx] >= rel_floor * np.max(amp[idx])]
    idx = idx[np.argsort(amp[idx])[::-1][:k]]
    tiny = 1e-300
    la, lb, lc = (np.log(amp[idx + j] + tiny) for j in (-1, 0, 1))
    denom = la - 2.0 * lb + lc
    off = np.where(denom < 0, 0.5 * (la - lc) / np.where(denom < 0, denom, 1.0), 0.0)
    f_peak = freq[idx] + off * df
    a_peak = np.exp(lb - 0.25 * (la - lc) * off)
    order = np.argsort(f_peak)
    return f_peak[order], a_peak[order]
