"""Independent scipy reference formulations of fastcable's IK, for the test suite.

Nothing here imports fastcable: the Rust core is checked against these plain
numpy/scipy formulations of docs/spec.md.

Conventions (docs/spec.md):

- pose ``q = [x, y, z, alpha, beta, gamma]`` (m, rad), ``R = Rz(gamma) Ry(beta) Rx(alpha)``,
  platform points ``A_i = R a_i + p`` with ``p = q[:3]``;
- per cable: span ``L`` (horizontal distance A -> B), height ``h = z_B - z_A``,
  ``e`` the horizontal unit vector from A towards B, ``l0`` the unstrained length;
- line model: ``l0 = l / (1 + T / EA)``, ``l = |B - A|``;
- Irvine's elastic catenary with ``H > 0``, ``V_A`` at the platform end A and
  ``V_B = V_A + w l0``; the cable's force on the platform is ``H e + V_A z_hat``;
- tension limits: the lowest tension along each cable >= ``t_min`` and the
  highest <= ``t_max``; redundancy resolved by ``"min_norm"`` (minimise
  ``sum T_A^2``) or ``"closest_to_mean"`` (minimise ``sum (T_A - mid)^2``,
  ``mid = (t_min + t_max) / 2``);
- pulleys: ``C = P + r (1 + sin phi) d + r cos phi z_hat``, ``tan phi = V_B / H``,
  wrap angle ``theta = pi/2 + phi``, ``lengths = l0_free + r theta / (1 + T_C / EA)``.

Every solver is polished to machine precision: the optimisers (SLSQP) only find
the active set; the answer is then the exact solution of the KKT equations for
that active set (a numpy linear solve for the line model, Newton through
``scipy.optimize.root`` for the catenary), whose multiplier signs and bounds are
checked before returning.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog, minimize, root

Array = NDArray[np.float64]
AnyArray = NDArray[Any]  # float results and int8/bool flags
Distribution = Literal["min_norm", "closest_to_mean"]

Z_HAT = np.array([0.0, 0.0, 1.0])

#: Bound on the polished catenary's Irvine residuals (m) and equilibrium residuals (N, N m).
IRVINE_TOL_M = 1e-11
EQUILIBRIUM_TOL_N = 1e-9


# ---------------------------------------------------------------------------
# Geometry
# ---------------------------------------------------------------------------
def rotation(q: ArrayLike) -> Array:
    """Platform rotation matrix ``R = Rz(gamma) @ Ry(beta) @ Rx(alpha)``.

    Parameters
    ----------
    q : array_like, shape (6,)
        Pose ``[x, y, z, alpha, beta, gamma]`` (m, m, m, rad, rad, rad).

    Returns
    -------
    ndarray, shape (3, 3)
        The rotation from the platform frame to the inertial frame.
    """
    q = _pose(q)
    ca, sa = np.cos(q[3]), np.sin(q[3])
    cb, sb = np.cos(q[4]), np.sin(q[4])
    cg, sg = np.cos(q[5]), np.sin(q[5])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
    ry = np.array([[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]])
    rz = np.array([[cg, -sg, 0.0], [sg, cg, 0.0], [0.0, 0.0, 1.0]])
    out: Array = rz @ ry @ rx
    return out


def platform_points(anchors: ArrayLike, attachments: ArrayLike, q: ArrayLike) -> Array:
    """Cable attachment points on the platform in the inertial frame, ``A_i = R a_i + p``.

    Parameters
    ----------
    anchors : array_like, shape (m, 3)
        Fixed points B_i (m), inertial frame. Only checked against ``attachments``
        (same number of cables); they do not enter ``A_i``.
    attachments : array_like, shape (m, 3)
        Platform points a_i (m), platform frame.
    q : array_like, shape (6,)
        Pose (m, rad).

    Returns
    -------
    ndarray, shape (m, 3)
        A_i (m), inertial frame.
    """
    _, a, q = _geometry_inputs(anchors, attachments, q)
    return a @ rotation(q).T + q[:3]


def _pose(q: ArrayLike) -> Array:
    q = np.asarray(q, dtype=float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q must be a finite (6,) pose, got shape {q.shape}")
    return q


def _geometry_inputs(
    anchors: ArrayLike, attachments: ArrayLike, q: ArrayLike
) -> tuple[Array, Array, Array]:
    b = np.asarray(anchors, dtype=float)
    a = np.asarray(attachments, dtype=float)
    if b.ndim != 2 or b.shape[1] != 3:
        raise ValueError(f"anchors must be (m, 3), got {b.shape}")
    if a.shape != b.shape:
        raise ValueError(f"attachments must be (m, 3) like anchors {b.shape}, got {a.shape}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("anchors and attachments must be finite")
    return b, a, _pose(q)


def _per_cable(value: ArrayLike, m: int, name: str) -> Array:
    v = np.broadcast_to(np.asarray(value, dtype=float), (m,)).copy()
    if np.any(np.isnan(v)):
        raise ValueError(f"{name} must not be NaN")
    return v


def _limits(t_min: ArrayLike, t_max: ArrayLike, m: int, distribution: str) -> tuple[Array, Array]:
    lo = _per_cable(t_min, m, "t_min")
    hi = _per_cable(t_max, m, "t_max")
    if np.any(lo > hi):
        raise ValueError("t_min must not exceed t_max")
    if distribution not in ("min_norm", "closest_to_mean"):
        raise ValueError(
            f"distribution must be 'min_norm' or 'closest_to_mean', got {distribution!r}"
        )
    if distribution == "closest_to_mean" and not (
        np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))
    ):
        raise ValueError("distribution='closest_to_mean' needs finite t_min and t_max")
    return lo, hi


# ---------------------------------------------------------------------------
# Line model
# ---------------------------------------------------------------------------
def line_wrench_matrix(
    anchors: ArrayLike, attachments: ArrayLike, q: ArrayLike
) -> tuple[Array, Array]:
    """Wrench matrix of the straight-line model.

    Parameters
    ----------
    anchors, attachments : array_like, shape (m, 3)
        B_i (m, inertial frame) and a_i (m, platform frame).
    q : array_like, shape (6,)
        Pose (m, rad).

    Returns
    -------
    W : ndarray, shape (6, m)
        Column i is ``[u_i; (A_i - p) x u_i]`` with ``u_i`` the unit vector A_i -> B_i:
        ``W @ T`` is the wrench (N, N m) the tensions T (N) apply about p.
    chord : ndarray, shape (m,)
        ``|B_i - A_i|`` (m).
    """
    b, a, q = _geometry_inputs(anchors, attachments, q)
    pts = a @ rotation(q).T + q[:3]
    d = b - pts
    chord = np.linalg.norm(d, axis=1)
    u = d / chord[:, None]
    return np.vstack([u.T, np.cross(pts - q[:3], u).T]), chord


def _solve_kkt_qp(
    w_mat: Array, f: Array, c: Array, lo: Array, hi: Array, state: AnyArray
) -> tuple[Array, Array, Array, float]:
    """Solve the equality-constrained QP with the bounds in ``state`` held as equalities.

    Returns T, the equality multipliers lambda (T - c = W^T lambda + mu_lo - mu_hi on the
    free set), the bound multipliers mu (>= 0 at a KKT point; 0 for free cables) and the
    equilibrium residual norm.
    """
    t = np.where(state < 0, lo, np.where(state > 0, hi, 0.0))
    free = state == 0
    n_free = int(free.sum())
    w_free = w_mat[:, free]
    kkt = np.block([[np.eye(n_free), -w_free.T], [w_free, np.zeros((6, 6))]])
    rhs = np.concatenate([c[free], f - w_mat[:, ~free] @ t[~free]])
    try:
        sol = np.linalg.solve(kkt, rhs)
    except np.linalg.LinAlgError:
        sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    t[free] = sol[:n_free]
    lam = sol[n_free:]
    g = t - c - w_mat.T @ lam  # = mu_lo - mu_hi
    mu = np.where(state < 0, g, np.where(state > 0, -g, 0.0))
    return t, lam, mu, float(np.linalg.norm(w_mat @ t - f))


def _line_qp(
    w_mat: Array, f: Array, c: Array, lo: Array, hi: Array, scale: float
) -> tuple[Array, AnyArray]:
    """Strictly convex QP ``min |T - c|^2, W T = f, lo <= T <= hi``: SLSQP + exact KKT polish."""
    m = w_mat.shape[1]
    bounds = [
        (lo[i] if np.isfinite(lo[i]) else None, hi[i] if np.isfinite(hi[i]) else None)
        for i in range(m)
    ]
    feas = linprog(np.zeros(m), A_eq=w_mat, b_eq=f, bounds=bounds, method="highs")
    if feas.status == 2:
        raise ValueError("no admissible tension distribution: the tension limits are infeasible")
    if feas.status != 0:
        raise RuntimeError(f"linprog feasibility check failed: {feas.message}")

    # SLSQP in units of `scale` (N), from the feasible linprog point.
    lo_s, hi_s, c_s, f_s = lo / scale, hi / scale, c / scale, f / scale
    res = minimize(
        lambda y: 0.5 * float(np.sum((y - c_s) ** 2)),
        feas.x / scale,
        jac=lambda y: y - c_s,
        method="SLSQP",
        bounds=[
            (lo_s[i] if np.isfinite(lo_s[i]) else None, hi_s[i] if np.isfinite(hi_s[i]) else None)
            for i in range(m)
        ],
        constraints=[{"type": "eq", "fun": lambda y: w_mat @ y - f_s, "jac": lambda y: w_mat}],
        options={"ftol": 1e-12, "maxiter": 200},
    )
    t0 = res.x * scale
    tol_active = 1e-6 * scale
    state = np.zeros(m, dtype=np.int8)
    state[t0 <= lo + tol_active] = -1
    state[t0 >= hi - tol_active] = 1

    # Active-set polish: exact KKT solve, then fix multiplier signs / bound violations.
    tol = 1e-9 * scale
    for _ in range(4 * m + 10):
        t, _, mu, eq_res = _solve_kkt_qp(w_mat, f, c, lo, hi, state)
        if eq_res > 1e-10 * scale and np.any(state != 0):
            state[np.argmin(np.where(state != 0, mu, np.inf))] = 0
            continue
        if np.any(mu < -tol):
            state[np.argmin(mu)] = 0
            continue
        violation = np.where(state == 0, np.maximum(lo - t, t - hi), -np.inf)
        if np.any(violation > tol):
            i = int(np.argmax(violation))
            state[i] = -1 if t[i] < lo[i] else 1
            continue
        if eq_res > 1e-10 * scale:
            raise RuntimeError("line QP: equilibrium cannot be met with the active set")
        return t, state
    raise RuntimeError("line QP: the active-set polish did not settle")


def line_ik_distribution(
    anchors: ArrayLike,
    attachments: ArrayLike,
    q: ArrayLike,
    mass: float,
    gravity: float,
    ea: ArrayLike,
    t_min: ArrayLike = 0.0,
    t_max: ArrayLike = np.inf,
    distribution: Distribution = "min_norm",
) -> dict[str, AnyArray]:
    """Inverse kinematics of the straight elastic line model with redundancy resolution.

    Solves the QP ``min sum_i T_i^2`` (``"min_norm"``) or
    ``min sum_i (T_i - (t_min_i + t_max_i)/2)^2`` (``"closest_to_mean"``) subject to
    ``W T = [0, 0, m g, 0, 0, 0]`` and ``t_min <= T <= t_max``; for m = 6 this is the
    unique solution of ``W T = [0, 0, m g, 0, 0, 0]``.

    Parameters
    ----------
    anchors : array_like, shape (m, 3)
        Fixed cable points B_i (m), inertial frame.
    attachments : array_like, shape (m, 3)
        Platform points a_i (m), platform frame.
    q : array_like, shape (6,)
        Pose ``[x, y, z, alpha, beta, gamma]`` (m, rad).
    mass : float
        Platform mass (kg).
    gravity : float
        g (m/s^2); gravity is -Z.
    ea : float or array_like, shape (m,)
        Axial stiffness EA0 (N).
    t_min, t_max : float or array_like, shape (m,)
        Tension limits (N); ``t_max`` may be ``inf``. Defaults 0 and inf.
    distribution : {"min_norm", "closest_to_mean"}
        Redundancy resolution; ``"closest_to_mean"`` needs finite limits.

    Returns
    -------
    dict
        ``lengths`` (m,) unstrained lengths ``l0 = l / (1 + T/EA)`` (m);
        ``tension`` (m,) T (N); ``chord`` (m,) l (m);
        ``active`` (m,) int8: -1 at t_min, +1 at t_max, 0 free.

    Raises
    ------
    ValueError
        Invalid input, or no tension distribution satisfies the limits (linprog).
    """
    w_mat, chord = line_wrench_matrix(anchors, attachments, q)
    m = w_mat.shape[1]
    ea_v = _per_cable(ea, m, "ea")
    lo, hi = _limits(t_min, t_max, m, distribution)
    f = np.array([0.0, 0.0, mass * gravity, 0.0, 0.0, 0.0])
    c = np.zeros(m) if distribution == "min_norm" else 0.5 * (lo + hi)
    scale = max(mass * gravity / m, 1e-300)
    t, state = _line_qp(w_mat, f, c, lo, hi, scale)
    return {"lengths": chord / (1.0 + t / ea_v), "tension": t, "chord": chord, "active": state}


# ---------------------------------------------------------------------------
# Elastic catenary (Irvine)
# ---------------------------------------------------------------------------
def _stable_parts(h_force: Array, va: Array, l0: Array, w: Array) -> dict[str, AnyArray]:
    """Cancellation-free pieces of Irvine's equations (valid down to w -> 0+).

    With a = V_A/H, b = V_B/H, sA = sqrt(1+a^2), sB = sqrt(1+b^2), delta = b - a = w l0/H:
    ``das = asinh(b) - asinh(a)``, ``dsq = sB - sA``, ``dg = b/sB - a/sA``; and the same
    three divided by w (finite as w -> 0).
    """
    vb = va + w * l0
    a = va / h_force
    b = vb / h_force
    sa = np.sqrt(1.0 + a * a)
    sb = np.sqrt(1.0 + b * b)
    same = a * b > 0.0
    # b sA - a sB = (b^2 - a^2)/(b sA + a sB) = delta (a + b) / (b sA + a sB) when ab > 0.
    with np.errstate(divide="ignore", invalid="ignore"):
        k_same = (a + b) / np.where(same, b * sa + a * sb, 1.0)
    l_over_h = l0 / h_force  # = delta / w
    delta = w * l_over_h
    cross = np.where(same, delta * k_same, b * sa - a * sb)  # b sA - a sB
    das = np.where(same, np.arcsinh(cross), np.arcsinh(b) - np.arcsinh(a))
    # (asinh(b) - asinh(a)) / w: asinh(x)/w = x/w * asinh(x)/x, x = delta k (stable for small x)
    x = delta * k_same
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(
            np.abs(x) > 1e-8, np.arcsinh(x) / np.where(x == 0, 1.0, x), 1.0 - x * x / 6.0
        )
    das_w = np.where(same, l_over_h * k_same * ratio, das / w)
    dsq_w = l_over_h * (a + b) / (sa + sb)
    dg_w = np.where(same, l_over_h * k_same, cross / w) / (sa * sb)
    return {
        "vb": vb, "a": a, "b": b, "sa": sa, "sb": sb,
        "das_w": das_w, "dsq_w": dsq_w, "dg_w": dg_w,
    }  # fmt: skip


def catenary_shape(
    h_force: ArrayLike, v_a: ArrayLike, l0: ArrayLike, ea: ArrayLike, w: ArrayLike
) -> tuple[Array, Array]:
    """Span and height of Irvine's elastic catenary (numerically stable form).

    Parameters
    ----------
    h_force : array_like, shape (n,)
        Horizontal tension H > 0 (N).
    v_a : array_like, shape (n,)
        Vertical tension at the platform end A (N), positive pulling the platform up.
    l0 : array_like, shape (n,)
        Unstrained length (m).
    ea : array_like, shape (n,)
        Axial stiffness EA0 (N).
    w : array_like, shape (n,)
        Weight per unstrained metre (N/m), > 0 (may be tiny).

    Returns
    -------
    span, height : ndarray, shape (n,)
        L = H l0/EA + (H/w)[asinh(V_B/H) - asinh(V_A/H)] and
        h = (V_A l0 + w l0^2/2)/EA + (H/w)[sqrt(1+(V_B/H)^2) - sqrt(1+(V_A/H)^2)] (m).
    """
    hh, va, l0a, eaa, wa = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (h_force, v_a, l0, ea, w))
    )
    p = _stable_parts(hh, va, l0a, wa)
    span = hh * l0a / eaa + hh * p["das_w"]
    height = (va * l0a + wa * l0a**2 / 2.0) / eaa + hh * p["dsq_w"]
    return span, height


def tension_extremes(
    h_force: ArrayLike, v_a: ArrayLike, l0: ArrayLike, w: ArrayLike
) -> tuple[Array, Array]:
    """Lowest and highest tension along a catenary cable.

    Parameters
    ----------
    h_force, v_a, l0, w : array_like, shape (n,)
        H (N), V_A (N), l0 (m), w (N/m).

    Returns
    -------
    lowest, highest : ndarray, shape (n,)
        Lowest: T_A if V_A >= 0, H if V_A < 0 < V_B, T_B if V_B <= 0; highest:
        ``sqrt(H^2 + max(V_A^2, V_B^2))`` (N) (the upper end B whenever V_B >= |V_A|).
    """
    hh, va, l0a, wa = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (h_force, v_a, l0, w))
    )
    vb = va + wa * l0a
    ta, tb = np.hypot(hh, va), np.hypot(hh, vb)
    lowest = np.where(va >= 0.0, ta, np.where(vb <= 0.0, tb, hh))
    return lowest, np.maximum(ta, tb)


@dataclass
class _Catenary:
    """A catenary IK problem in scaled variables y = x / D, x = [l0 (m), H (m), V_A (m)]."""

    span: Array
    height: Array
    e: Array  # (m, 3) horizontal unit A -> B
    lever: Array  # (m, 3) A_i - p
    ea: Array
    w: Array
    weight: float  # m g (N)
    lo: Array
    hi: Array
    mid: Array | None  # closest_to_mean targets, or None for min_norm
    len_scale: float
    force_scale: float
    lever_scale: float

    def __post_init__(self) -> None:
        m = self.span.size
        self.m = m
        self.d = np.concatenate([np.full(m, self.len_scale), np.full(2 * m, self.force_scale)])
        cols_h = np.vstack([self.e.T, np.cross(self.lever, self.e).T])
        cols_v = np.vstack([np.tile(Z_HAT[:, None], (1, m)), np.cross(self.lever, Z_HAT).T])
        self.g_mat = np.hstack([cols_h, cols_v])  # (6, 2m): wrench of [H; V_A]
        self.wrench = np.array([0.0, 0.0, self.weight, 0.0, 0.0, 0.0])
        self.eq_scale = np.concatenate(
            [
                np.full(2 * m, 1.0 / self.len_scale),
                np.full(3, 1.0 / self.force_scale),
                np.full(3, 1.0 / (self.force_scale * self.lever_scale)),
            ]
        )
        # inequality list: (cable, kind) with kind 0: lowest >= t_min, 1: T_B <= t_max, 2: T_A <= t_max
        ineq = [(i, 0) for i in range(m) if np.isfinite(self.lo[i])]
        ineq += [(i, k) for i in range(m) if np.isfinite(self.hi[i]) for k in (1, 2)]
        self.ineq = ineq

    def split(self, y: Array) -> tuple[Array, Array, Array]:
        x = y * self.d
        m = self.m
        return x[:m], x[m : 2 * m], x[2 * m :]

    # --- equalities: 2m Irvine + 6 equilibrium -------------------------------------------
    def eq_phys(self, y: Array) -> tuple[Array, Array]:
        """Physical residuals (m, N, N m) and their Jacobian w.r.t. x."""
        l0, hh, va = self.split(y)
        m = self.m
        p = _stable_parts(hh, va, l0, self.w)
        r1 = hh * l0 / self.ea + hh * p["das_w"] - self.span
        r2 = (va * l0 + self.w * l0**2 / 2.0) / self.ea + hh * p["dsq_w"] - self.height
        req = self.g_mat @ np.concatenate([hh, va]) - self.wrench
        sb = p["sb"]
        d1_dl0 = hh / self.ea + 1.0 / sb
        d1_dh = l0 / self.ea + p["das_w"] - p["dg_w"]
        d1_dv = -p["dsq_w"] / (p["sa"] * sb)
        d2_dl0 = p["vb"] / self.ea + p["b"] / sb
        d2_dh = d1_dv
        d2_dv = l0 / self.ea + p["dg_w"]
        jac = np.zeros((2 * m + 6, 3 * m))
        idx = np.arange(m)
        for row, blocks in ((0, (d1_dl0, d1_dh, d1_dv)), (m, (d2_dl0, d2_dh, d2_dv))):
            for k, blk in enumerate(blocks):
                jac[row + idx, k * m + idx] = blk
        jac[2 * m :, m:] = self.g_mat
        return np.concatenate([r1, r2, req]), jac

    def eq(self, y: Array) -> tuple[Array, Array]:
        r, j = self.eq_phys(y)
        return r * self.eq_scale, (self.eq_scale[:, None] * j) * self.d[None, :]

    # --- objective ---------------------------------------------------------------------------
    def obj(self, y: Array) -> tuple[float, Array]:
        _, hh, va = self.split(y)
        fs2 = self.force_scale**2
        grad = np.zeros(3 * self.m)
        if self.mid is None:
            val = float(np.sum(hh * hh + va * va))
            grad[self.m : 2 * self.m] = 2.0 * hh
            grad[2 * self.m :] = 2.0 * va
        else:
            ta = np.hypot(hh, va)
            dev = ta - self.mid
            val = float(np.sum(dev * dev))
            grad[self.m : 2 * self.m] = 2.0 * dev * hh / ta
            grad[2 * self.m :] = 2.0 * dev * va / ta
        return val / fs2, grad * self.d / fs2

    # --- inequalities g(y) >= 0 ------------------------------------------------------------------
    def ineq_all(self, y: Array) -> tuple[Array, Array]:
        l0, hh, va = self.split(y)
        m = self.m
        vb = va + self.w * l0
        ta, tb = np.hypot(hh, va), np.hypot(hh, vb)
        g = np.zeros(len(self.ineq))
        jac = np.zeros((len(self.ineq), 3 * m))
        for r, (i, kind) in enumerate(self.ineq):
            if kind == 0:  # lowest tension - t_min
                if va[i] >= 0.0:
                    g[r] = ta[i] - self.lo[i]
                    jac[r, [m + i, 2 * m + i]] = hh[i] / ta[i], va[i] / ta[i]
                elif vb[i] <= 0.0:
                    g[r] = tb[i] - self.lo[i]
                    jac[r, [i, m + i, 2 * m + i]] = (
                        self.w[i] * vb[i] / tb[i],
                        hh[i] / tb[i],
                        vb[i] / tb[i],
                    )
                else:
                    g[r] = hh[i] - self.lo[i]
                    jac[r, m + i] = 1.0
            elif kind == 1:  # t_max - T_B
                g[r] = self.hi[i] - tb[i]
                jac[r, [i, m + i, 2 * m + i]] = (
                    -self.w[i] * vb[i] / tb[i],
                    -hh[i] / tb[i],
                    -vb[i] / tb[i],
                )
            else:  # t_max - T_A
                g[r] = self.hi[i] - ta[i]
                jac[r, [m + i, 2 * m + i]] = -hh[i] / ta[i], -va[i] / ta[i]
        return g / self.force_scale, jac * self.d[None, :] / self.force_scale

    def result(self, y: Array, active_rows: AnyArray | None = None) -> dict[str, AnyArray]:
        l0, hh, va = self.split(y)
        state = np.zeros(self.m, dtype=np.int8)
        if active_rows is not None:
            for r in np.flatnonzero(active_rows):
                i, kind = self.ineq[r]
                state[i] = -1 if kind == 0 else 1
        return {"lengths": l0, "H": hh, "V_A": va, "V_B": va + self.w * l0, "active": state}

    def check_polished(self, y: Array) -> None:
        r, _ = self.eq_phys(y)
        m = self.m
        if (
            np.max(np.abs(r[: 2 * m])) > IRVINE_TOL_M
            or np.max(np.abs(r[2 * m :])) > EQUILIBRIUM_TOL_N
        ):
            raise RuntimeError(
                f"catenary polish not tight: Irvine {np.max(np.abs(r[: 2 * m])):.2e} m, "
                f"equilibrium {np.max(np.abs(r[2 * m :])):.2e} N"
            )


def _catenary_problem(
    anchors: ArrayLike,
    attachments: ArrayLike,
    q: ArrayLike,
    mass: float,
    gravity: float,
    ea: ArrayLike,
    w: ArrayLike,
    lo: Array,
    hi: Array,
    mid: Array | None,
) -> tuple[_Catenary, Array]:
    b, a, q = _geometry_inputs(anchors, attachments, q)
    m = b.shape[0]
    pts = a @ rotation(q).T + q[:3]
    d = b - pts
    span = np.hypot(d[:, 0], d[:, 1])
    if np.any(span <= 0.0):
        raise ValueError("a cable is vertical (zero span): H e is undefined")
    e = np.column_stack([d[:, 0] / span, d[:, 1] / span, np.zeros(m)])
    w_v = _per_cable(w, m, "w")
    if np.any(w_v <= 0.0):
        raise ValueError("w must be > 0 (use a tiny w for the weightless limit)")
    lever = pts - q[:3]
    chord = np.linalg.norm(d, axis=1)
    prob = _Catenary(
        span=span,
        height=d[:, 2],
        e=e,
        lever=lever,
        ea=_per_cable(ea, m, "ea"),
        w=w_v,
        weight=mass * gravity,
        lo=lo,
        hi=hi,
        mid=mid,
        len_scale=float(np.mean(chord)),
        force_scale=max(mass * gravity / m, 1e-300),
        lever_scale=max(float(np.max(np.linalg.norm(lever, axis=1))), 1e-3),
    )
    return prob, chord


def _line_seed(prob: _Catenary, tension: Array, chord: Array) -> Array:
    """Scaled catenary unknowns from a line solution: H = T L/l, V_A = T h/l, l0 = l/(1+T/EA)."""
    x = np.concatenate(
        [
            chord / (1.0 + tension / prob.ea),
            tension * prob.span / chord,
            tension * prob.height / chord,
        ]
    )
    y: Array = x / prob.d
    return y


def _newton_polish(fun: Callable[[Array], Any], z0: Array, jac: bool | None = None) -> Array:
    """Drive ``fun`` to zero from ``z0`` with scipy root: hybr (tol 1e-14), then lm if needed.

    ``jac=True``: ``fun`` returns (residual, Jacobian); otherwise the residual only (the
    Jacobian by finite differences, which only slows convergence: the zero is exact).
    """
    best = z0
    best_norm = float(np.linalg.norm(fun(z0) if jac is None else fun(z0)[0]))
    for method in ("hybr", "lm"):
        sol = root(fun, best, jac=jac, method=method, tol=1e-14)
        val = sol.fun if jac is None else fun(sol.x)[0]
        nrm = float(np.linalg.norm(val))
        if np.all(np.isfinite(sol.x)) and nrm < best_norm:
            best, best_norm = sol.x, nrm
        if best_norm < 1e-13:
            break
    return best


def _kkt_polish(prob: _Catenary, y0: Array, active: AnyArray) -> tuple[Array, Array]:
    """Newton on the KKT system (stationarity, equalities, active inequalities as equalities).

    Returns the polished y and the multipliers mu of the active inequalities.
    """
    n = 3 * prob.m
    ne = 2 * prob.m + 6
    rows = np.flatnonzero(active)

    def kkt(z: Array) -> Array:
        y, lam, mu = z[:n], z[n : n + ne], z[n + ne :]
        c, jc = prob.eq(y)
        _, grad = prob.obj(y)
        g, jg = prob.ineq_all(y)
        ga, jga = g[rows], jg[rows]
        stat = grad - jc.T @ lam - jga.T @ mu
        return np.concatenate([stat, c, ga])

    _, jc = prob.eq(y0)
    _, grad = prob.obj(y0)
    _, jg = prob.ineq_all(y0)
    mult = np.linalg.lstsq(np.vstack([jc, jg[rows]]).T, grad, rcond=None)[0]
    z = _newton_polish(kkt, np.concatenate([y0, mult]))
    resid = float(np.max(np.abs(kkt(z))))
    if not resid < 1e-10:
        raise RuntimeError(f"catenary KKT polish did not converge (residual {resid:.3e})")
    return z[:n], z[n + ne :]


_SLSQP_OPTIONS = {"ftol": 1e-12, "maxiter": 300}


def _catenary_feasible(prob: _Catenary, y: Array) -> bool:
    c = prob.eq(y)[0]
    g = prob.ineq_all(y)[0] if prob.ineq else np.zeros(0)
    return bool(np.max(np.abs(c)) <= 1e-7 and (g.size == 0 or np.min(g) >= -1e-7))


def _catenary_slsqp(prob: _Catenary, y0: Array) -> Array:
    """SLSQP on the scaled catenary problem, after a phase-1 (least violation) solve.

    Phase 1 (``min s`` subject to ``eq = 0``, ``g + s >= 0``) turns the line-model seed into
    a point inside the limits; it raises ValueError when it ends with s > 0 (no admissible
    distribution in the neighbourhood of the line model's), which is cheaper and clearer
    than letting SLSQP wander on an infeasible problem.
    """
    m = prob.m
    bounds = [(1e-9, None)] * (2 * m) + [(None, None)] * m
    cons: list[dict[str, object]] = [
        {"type": "eq", "fun": lambda y: prob.eq(y)[0], "jac": lambda y: prob.eq(y)[1]}
    ]
    if prob.ineq:
        cons.append(
            {
                "type": "ineq",
                "fun": lambda y: prob.ineq_all(y)[0],
                "jac": lambda y: prob.ineq_all(y)[1],
            }
        )

    def main(start: Array) -> Array:
        res = minimize(
            lambda y: prob.obj(y)[0],
            start,
            jac=lambda y: prob.obj(y)[1],
            method="SLSQP",
            bounds=bounds,
            constraints=cons,
            options=_SLSQP_OPTIONS,
        )
        return np.asarray(res.x, dtype=float)

    if not prob.ineq:
        y = main(y0)
        if not _catenary_feasible(prob, y):
            raise RuntimeError("catenary SLSQP did not meet the equality constraints")
        return y
    # Phase 1: z = [y, s]; minimise s subject to eq(y) = 0 and g(y) + s >= 0.
    n = 3 * m
    g0 = prob.ineq_all(y0)[0]
    z0 = np.concatenate([y0, [max(0.0, -float(np.min(g0))) + 0.1]])
    one = np.ones((len(prob.ineq), 1))
    res = minimize(
        lambda z: z[n],
        z0,
        jac=lambda z: np.concatenate([np.zeros(n), [1.0]]),
        method="SLSQP",
        bounds=[*bounds, (-0.01, None)],  # s < 0: slightly inside the limits
        constraints=[
            {
                "type": "eq",
                "fun": lambda z: prob.eq(z[:n])[0],
                "jac": lambda z: np.hstack([prob.eq(z[:n])[1], np.zeros((2 * m + 6, 1))]),
            },
            {
                "type": "ineq",
                "fun": lambda z: prob.ineq_all(z[:n])[0] + z[n],
                "jac": lambda z: np.hstack([prob.ineq_all(z[:n])[1], one]),
            },
        ],
        options=_SLSQP_OPTIONS,
    )
    if np.max(np.abs(prob.eq(res.x[:n])[0])) > 1e-7:
        raise RuntimeError(f"catenary phase-1 SLSQP did not meet the equalities: {res.message}")
    if res.x[n] > 1e-9:
        raise ValueError(
            "no admissible catenary tension distribution: the least violation of the "
            f"tension limits is {res.x[n] * prob.force_scale:.6g} N"
        )
    y = main(res.x[:n])
    if not _catenary_feasible(prob, y):
        raise RuntimeError("catenary SLSQP failed from a feasible start")
    return y


def catenary_ik_distribution(
    anchors: ArrayLike,
    attachments: ArrayLike,
    q: ArrayLike,
    mass: float,
    gravity: float,
    ea: ArrayLike,
    w: ArrayLike,
    t_min: ArrayLike = 0.0,
    t_max: ArrayLike = np.inf,
    distribution: Distribution = "min_norm",
) -> dict[str, AnyArray]:
    """Inverse kinematics of the elastic catenary model with redundancy resolution.

    Unknowns per cable ``(l0_i, H_i, V_A_i)``; equalities: each cable's two Irvine
    equations on its actual span L_i and height h_i, and the platform's six equilibrium
    equations ``sum (H_i e_i + V_A_i z) = m g z``, ``sum (A_i - p) x (H_i e_i + V_A_i z) = 0``;
    objective ``sum (H^2 + V_A^2)`` (``"min_norm"``) or ``sum (sqrt(H^2+V_A^2) - mid)^2``
    (``"closest_to_mean"``); inequalities: lowest tension along each cable >= t_min and
    both end tensions <= t_max. Seeded from :func:`line_ik_distribution`, solved with
    SLSQP, then polished by Newton on the KKT equations of the active set found.

    Parameters
    ----------
    anchors : array_like, shape (m, 3)
        Fixed cable points B_i (m), inertial frame.
    attachments : array_like, shape (m, 3)
        Platform points a_i (m), platform frame.
    q : array_like, shape (6,)
        Pose (m, rad).
    mass : float
        Platform mass (kg).
    gravity : float
        g (m/s^2).
    ea : float or array_like, shape (m,)
        Axial stiffness EA0 (N).
    w : float or array_like, shape (m,)
        Cable weight per unstrained metre (N/m), > 0.
    t_min, t_max : float or array_like, shape (m,)
        Tension limits (N), defaults 0 and inf.
    distribution : {"min_norm", "closest_to_mean"}
        Redundancy resolution; ``"closest_to_mean"`` needs finite limits.

    Returns
    -------
    dict
        ``lengths`` (m,) unstrained lengths l0 (m); ``H`` (m,) and ``V_A`` (m,) (N);
        ``V_B`` (m,) = V_A + w l0 (N); ``active`` (m,) int8: -1 lowest tension at
        t_min, +1 highest at t_max, 0 free. Irvine residuals <= 1e-11 m, equilibrium
        residuals <= 1e-9 N (N m).

    Raises
    ------
    ValueError
        Invalid input or no admissible distribution.
    RuntimeError
        The polish did not converge.
    """
    m = _geometry_inputs(anchors, attachments, q)[0].shape[0]
    lo, hi = _limits(t_min, t_max, m, distribution)
    mid = None if distribution == "min_norm" else 0.5 * (lo + hi)
    prob, chord = _catenary_problem(anchors, attachments, q, mass, gravity, ea, w, lo, hi, mid)

    # Seed: the line model with the same limits (or looser ones if those are infeasible for it).
    tension = None
    for lims in (
        (lo, hi),
        (lo, np.full(prob.m, np.inf)),
        (np.zeros(prob.m), np.full(prob.m, np.inf)),
    ):
        try:
            tension = line_ik_distribution(
                anchors, attachments, q, mass, gravity, prob.ea, lims[0], lims[1]
            )["tension"]
            break
        except ValueError:
            continue
    if tension is None:
        w_mat, _ = line_wrench_matrix(anchors, attachments, q)
        tension = np.linalg.lstsq(w_mat, prob.wrench, rcond=None)[0]
    y0 = _line_seed(prob, np.maximum(tension, 1e-3 * prob.force_scale), chord)

    y = _catenary_slsqp(prob, y0)
    has_ineq = len(prob.ineq) > 0
    g = prob.ineq_all(y)[0] if has_ineq else np.zeros(0)

    active = g < 1e-6
    tol = 1e-9
    for _ in range(4 * prob.m + 10):
        yp, mu = _kkt_polish(prob, y, active)
        g = prob.ineq_all(yp)[0] if has_ineq else np.zeros(0)
        rows = np.flatnonzero(active)
        if mu.size and np.min(mu) < -tol:
            active[rows[np.argmin(mu)]] = False
            continue
        viol = np.where(active, -np.inf, -g)
        if viol.size and np.max(viol) > tol:
            active[int(np.argmax(viol))] = True
            continue
        prob.check_polished(yp)
        return prob.result(yp, active)
    raise RuntimeError("catenary KKT polish: the active set did not settle")


def catenary_ik_square(
    anchors: ArrayLike,
    attachments: ArrayLike,
    q: ArrayLike,
    mass: float,
    gravity: float,
    ea: ArrayLike,
    w: ArrayLike,
) -> dict[str, AnyArray]:
    """Catenary IK of a 6-cable robot: the 18 equations in 18 unknowns, solved directly.

    Parameters
    ----------
    anchors, attachments : array_like, shape (6, 3)
        B_i (m, inertial) and a_i (m, platform frame).
    q : array_like, shape (6,)
        Pose (m, rad).
    mass, gravity : float
        kg, m/s^2.
    ea, w : float or array_like, shape (6,)
        EA0 (N) and weight per unstrained metre (N/m, > 0).

    Returns
    -------
    dict
        ``lengths``, ``H``, ``V_A``, ``V_B`` (6,) in m and N (no tension limits).

    Raises
    ------
    ValueError
        Not six cables; RuntimeError if the solve does not converge.
    """
    if np.shape(anchors) != (6, 3):
        raise ValueError(f"anchors must be (6, 3) for the square system, got {np.shape(anchors)}")
    inf = np.full(6, np.inf)
    prob, chord = _catenary_problem(anchors, attachments, q, mass, gravity, ea, w, -inf, inf, None)
    w_mat, _ = line_wrench_matrix(anchors, attachments, q)
    tension = np.linalg.solve(w_mat, prob.wrench)
    y0 = _line_seed(prob, np.maximum(tension, 1e-3 * prob.force_scale), chord)
    y = _newton_polish(prob.eq, y0, jac=True)
    prob.check_polished(y)
    return prob.result(y)


# ---------------------------------------------------------------------------
# Pulleys
# ---------------------------------------------------------------------------
def pulley_exit(
    p: ArrayLike, radius: ArrayLike, a: ArrayLike, h_force: ArrayLike, v_b: ArrayLike
) -> tuple[Array, Array]:
    """Exit point and wrap angle of a cable over a swivelling pulley (docs/spec.md).

    Parameters
    ----------
    p : array_like, shape (3,) or (m, 3)
        Pulley entry point P (m), on the vertical swivel axis.
    radius : float or array_like, shape (m,)
        Pulley radius r (m), >= 0.
    a : array_like, shape (3,) or (m, 3)
        Platform point A (m).
    h_force : float or array_like, shape (m,)
        Horizontal tension H > 0 of the free span (N).
    v_b : float or array_like, shape (m,)
        Vertical tension at the free span's upper end C (N); ``tan phi = V_B / H``.

    Returns
    -------
    c : ndarray, shape (3,) or (m, 3)
        ``C = P + r (1 + sin phi) d + r cos phi z_hat`` (m), d the horizontal unit vector
        from the axis through P towards A.
    theta : ndarray, shape () or (m,)
        Wrap angle ``pi/2 + phi`` (rad).
    """
    p = np.asarray(p, dtype=float)
    a = np.asarray(a, dtype=float)
    dxy = (a - p)[..., :2]
    dist = np.hypot(dxy[..., 0], dxy[..., 1])
    if np.any(dist <= 0.0):
        raise ValueError("A lies on the pulley's swivel axis: d is undefined")
    d = np.concatenate([dxy / dist[..., None], np.zeros((*dist.shape, 1))], axis=-1)
    phi = np.arctan2(np.asarray(v_b, dtype=float), np.asarray(h_force, dtype=float))
    r = np.asarray(radius, dtype=float)
    c = p + (r * (1.0 + np.sin(phi)))[..., None] * d + (r * np.cos(phi))[..., None] * Z_HAT
    return c, np.pi / 2.0 + phi


def catenary_ik_pulleys_square(
    anchors: ArrayLike,
    attachments: ArrayLike,
    q: ArrayLike,
    mass: float,
    gravity: float,
    ea: ArrayLike,
    w: ArrayLike,
    radius: ArrayLike,
) -> dict[str, AnyArray]:
    """Catenary IK of a 6-cable robot whose cables leave over swivelling pulleys.

    Unknowns per cable ``(l0_free, H, V_A)``: the free span runs from A_i to the exit point
    C_i, which depends on its own descent angle ``phi_i = atan2(V_B_i, H_i)``; everything is
    solved together (18 equations). The horizontal direction e_i (A_i towards the swivel
    axis) does not depend on phi.

    Parameters
    ----------
    anchors : array_like, shape (6, 3)
        Pulley entry points P_i (m), inertial frame.
    attachments : array_like, shape (6, 3)
        Platform points a_i (m), platform frame.
    q : array_like, shape (6,)
        Pose (m, rad).
    mass, gravity : float
        kg, m/s^2.
    ea, w : float or array_like, shape (6,)
        EA0 (N), weight per unstrained metre (N/m, > 0).
    radius : float or array_like, shape (6,)
        Pulley radii (m), >= 0; 0 is the fixed-point model (:func:`catenary_ik_square`).

    Returns
    -------
    dict
        ``lengths`` (6,) unstrained length from P to A, ``l0_free + r theta / (1 + T_C/EA)``
        (m); ``l0_free`` (6,) (m); ``H``, ``V_A``, ``V_B`` (6,) (N); ``C`` (6, 3) exit
        points (m); ``theta`` (6,) wrap angles (rad).
    """
    if np.shape(anchors) != (6, 3):
        raise ValueError(f"anchors must be (6, 3) for the square system, got {np.shape(anchors)}")
    r = _per_cable(radius, 6, "radius")
    if np.any(r < 0.0):
        raise ValueError("radius must be >= 0")
    inf = np.full(6, np.inf)
    prob, chord = _catenary_problem(anchors, attachments, q, mass, gravity, ea, w, -inf, inf, None)
    m = 6
    span0, height0 = prob.span.copy(), prob.height.copy()

    def fun(y: Array) -> tuple[Array, Array]:
        l0, hh, va = prob.split(y)
        vb = va + prob.w * l0
        phi = np.arctan2(vb, hh)
        tb2 = hh * hh + vb * vb
        dphi = np.stack([prob.w * hh / tb2, -vb / tb2, hh / tb2])  # d phi / d(l0, H, V_A)
        prob.span = span0 - r * (1.0 + np.sin(phi))
        prob.height = height0 + r * np.cos(phi)
        res, jac = prob.eq_phys(y)
        idx = np.arange(m)
        for k in range(3):  # r1 = shape - span(phi), r2 = shape - height(phi)
            jac[idx, k * m + idx] += r * np.cos(phi) * dphi[k]
            jac[m + idx, k * m + idx] += r * np.sin(phi) * dphi[k]
        return res * prob.eq_scale, (prob.eq_scale[:, None] * jac) * prob.d[None, :]

    w_mat, _ = line_wrench_matrix(anchors, attachments, q)
    tension = np.linalg.solve(w_mat, prob.wrench)
    y0 = _line_seed(prob, np.maximum(tension, 1e-3 * prob.force_scale), chord)
    y = _newton_polish(fun, y0, jac=True)
    fun(y)  # leave prob.span/height at the solution for the check
    prob.check_polished(y)
    l0, hh, va = prob.split(y)
    vb = va + prob.w * l0
    b, a_loc, qq = _geometry_inputs(anchors, attachments, q)
    pts = a_loc @ rotation(qq).T + qq[:3]
    c, theta = pulley_exit(b, r, pts, hh, vb)
    t_c = np.hypot(hh, vb)
    return {
        "lengths": l0 + r * theta / (1.0 + t_c / prob.ea),
        "l0_free": l0,
        "H": hh,
        "V_A": va,
        "V_B": vb,
        "C": c,
        "theta": theta,
    }


def _clearance(prob: _Catenary, y: Array, z_a: Array, ground: float) -> Array:
    """Each cable's lowest point above the ground (over the mean chord), for
    the scaled unknowns ``y``: at arc length ``s* = -V_A / w`` from A where
    ``V_A < 0``, the elastic catenary's height above A is
    ``(V_A s + w s^2 / 2) / EA + (sqrt(H^2 + (V_A + w s)^2) - T_A) / w``."""
    l0, hh, va = prob.split(y)
    s = np.clip(-va / prob.w, 0.0, l0)
    dip = (va * s + prob.w * s**2 / 2) / prob.ea + (
        np.hypot(hh, va + prob.w * s) - np.hypot(hh, va)
    ) / prob.w
    return (z_a + dip - ground) / prob.len_scale


def catenary_max_margin(
    anchors: ArrayLike,
    attachments: ArrayLike,
    q: ArrayLike,
    mass: float,
    gravity: float,
    ea: ArrayLike,
    w: ArrayLike,
    t_min: ArrayLike = 0.0,
    t_max: ArrayLike = np.inf,
    vertex: bool = True,
    ground: float | None = None,
) -> dict[str, AnyArray]:
    """The wrench-feasibility margin of a redundant robot of catenary cables.

    ``max s`` over the catenary distributions (the unknowns and equalities of
    :func:`catenary_ik_distribution`) subject to ``lowest - t_min >= s`` and
    ``t_max - T_A >= s``, ``t_max - T_B >= s`` on every cable: SLSQP from the line
    model's max-margin LP (``scipy.optimize.linprog``), then Newton on the vertex it
    finds (the equalities and the active rows at ``g = s``: 3 m + 1 equations in the
    3 m + 1 unknowns), whose multipliers' signs and the inactive rows are checked.
    With ``vertex=False`` SLSQP's optimum as it stands (for an optimum on a face,
    where fewer rows are active: accurate to SLSQP's tolerance only). With
    ``ground`` (m), every cable's lowest point is held at or above that height
    too (an inequality of SLSQP's, ``vertex=False`` only): at arc length
    ``s* = -V_A / w`` from A where ``V_A < 0``, the elastic catenary's height
    ``z(s) = (V_A s + w s^2 / 2) / EA + (sqrt(H^2 + (V_A + w s)^2) - T_A) / w``
    above A.

    Returns
    -------
    dict
        ``margin`` (N), ``lengths``, ``H``, ``V_A`` (m,) of the maximising distribution.

    Raises
    ------
    RuntimeError
        The optimiser or the polish did not converge (or the vertex is degenerate).
    """
    if ground is not None and vertex:
        raise ValueError("a ground needs vertex=False")
    _, a_body, q_v = _geometry_inputs(anchors, attachments, q)
    m = a_body.shape[0]
    z_a = (a_body @ rotation(q_v).T + q_v[:3])[:, 2]
    lo, hi = _limits(t_min, t_max, m, "min_norm")
    prob, chord = _catenary_problem(anchors, attachments, q, mass, gravity, ea, w, lo, hi, None)
    # The line model's max-margin LP: max s, W T = f, t_min + s <= T <= t_max - s.
    w_mat, _ = line_wrench_matrix(anchors, attachments, q)
    wrench = prob.wrench
    rows_ub = [np.concatenate([-np.eye(m), np.ones((m, 1))], axis=1)]
    b_ub = [-lo]
    fin = np.isfinite(hi)
    if fin.any():
        rows_ub.append(np.concatenate([np.eye(m)[fin], np.ones((int(fin.sum()), 1))], axis=1))
        b_ub.append(hi[fin])
    lp = linprog(
        np.concatenate([np.zeros(m), [-1.0]]),
        A_ub=np.vstack(rows_ub),
        b_ub=np.concatenate(b_ub),
        A_eq=np.hstack([w_mat, np.zeros((6, 1))]),
        b_eq=wrench,
        bounds=[(None, None)] * (m + 1),
        method="highs",
    )
    if lp.status != 0:
        raise RuntimeError(f"line max-margin LP: {lp.message}")
    y0 = _line_seed(prob, np.maximum(lp.x[:m], 1e-3 * prob.force_scale), chord)
    n = 3 * m

    def clearance(z: Array) -> Array:
        assert ground is not None
        return _clearance(prob, z[:n], z_a, ground)

    g0 = prob.ineq_all(y0)[0]
    one = np.ones((len(prob.ineq), 1))
    res = minimize(
        lambda z: -z[n],
        np.concatenate([y0, [float(np.min(g0))]]),
        jac=lambda z: np.concatenate([np.zeros(n), [-1.0]]),
        method="SLSQP",
        bounds=[(1e-9, None)] * (2 * m) + [(None, None)] * (m + 1),
        constraints=[
            {
                "type": "eq",
                "fun": lambda z: prob.eq(z[:n])[0],
                "jac": lambda z: np.hstack([prob.eq(z[:n])[1], np.zeros((2 * m + 6, 1))]),
            },
            {
                "type": "ineq",
                "fun": lambda z: prob.ineq_all(z[:n])[0] - z[n],
                "jac": lambda z: np.hstack([prob.ineq_all(z[:n])[1], -one]),
            },
        ]
        + ([] if ground is None else [{"type": "ineq", "fun": clearance}]),
        options=_SLSQP_OPTIONS,
    )
    z = np.asarray(res.x, dtype=float)
    if not vertex:
        if not res.success:
            raise RuntimeError(f"max-margin SLSQP: {res.message}")
        l0, hh, va = prob.split(z[:n])
        return {"margin": z[n] * prob.force_scale, "lengths": l0, "H": hh, "V_A": va}
    # The vertex: the rows within 1e-6 of the margin, as many as the
    # unknowns beyond the equalities (m - 6 + 1).
    gap = prob.ineq_all(z[:n])[0] - z[n]
    rows = np.argsort(gap)[: m - 5]
    if np.max(gap[rows]) > 1e-6:
        raise RuntimeError(f"max-margin SLSQP: no vertex ({res.message})")

    def vertex(x: Array) -> Array:
        g = prob.ineq_all(x[:n])[0]
        return np.concatenate([prob.eq(x[:n])[0], g[rows] - x[n]])

    z = _newton_polish(vertex, z)
    if not np.max(np.abs(vertex(z))) < 1e-12:
        raise RuntimeError("max-margin vertex polish did not converge")
    gap = prob.ineq_all(z[:n])[0] - z[n]
    if np.min(np.delete(gap, rows)) < -1e-12:
        raise RuntimeError("max-margin vertex: an inactive row is violated")
    # KKT of min -s: its gradient (0, ..., -1) a combination of the
    # equalities' and the active rows' with non-negative weights on the rows.
    jc = np.hstack([prob.eq(z[:n])[1], np.zeros((2 * m + 6, 1))])
    jg = np.hstack([prob.ineq_all(z[:n])[1][rows], -np.ones((rows.size, 1))])
    target = np.concatenate([np.zeros(n), [-1.0]])
    mult = np.linalg.lstsq(np.vstack([jc, jg]).T, target, rcond=None)[0]
    if np.min(mult[2 * m + 6 :]) < -1e-9:
        raise RuntimeError("max-margin vertex: a negative multiplier (not the maximum)")
    l0, hh, va = prob.split(z[:n])
    return {"margin": z[n] * prob.force_scale, "lengths": l0, "H": hh, "V_A": va}


def catenary_equilibrium_with_ground(
    anchors: ArrayLike,
    attachments: ArrayLike,
    q: ArrayLike,
    mass: float,
    gravity: float,
    ea: ArrayLike,
    w: ArrayLike,
    ground: float,
    starts: int = 30,
    seed: int = 0,
) -> dict[str, AnyArray] | None:
    """A taut catenary distribution holding pose ``q`` with every cable's
    lowest point at or above ``ground`` (m), without tension limits, or None.

    SLSQP on the closure and equilibrium equalities of
    :func:`catenary_ik_distribution` and the clearance of
    :func:`catenary_max_margin`, from ``starts`` straight seeds with
    tensions drawn log-uniformly from 1e-2 to 10 times the platform's weight
    over m (seeded by ``seed``); the first start that meets the equalities
    to 1e-7 and the clearance to -1e-7 (scaled) answers.

    Returns
    -------
    dict or None
        ``lengths``, ``H``, ``V_A`` (m,) of the distribution found.
    """
    _, a_body, q_v = _geometry_inputs(anchors, attachments, q)
    m = a_body.shape[0]
    z_a = (a_body @ rotation(q_v).T + q_v[:3])[:, 2]
    lo, hi = np.zeros(m), np.full(m, np.inf)
    prob, chord = _catenary_problem(anchors, attachments, q, mass, gravity, ea, w, lo, hi, None)
    n = 3 * m

    def clearance(y: Array) -> Array:
        return _clearance(prob, y, z_a, ground)

    rng = np.random.default_rng(seed)
    for _ in range(starts):
        tension = prob.force_scale * 10.0 ** rng.uniform(-2.0, 1.0, m)
        y0 = _line_seed(prob, tension, chord)
        res = minimize(
            lambda y, y0=y0: float(np.sum((y - y0) ** 2)) / n,
            y0,
            jac=lambda y, y0=y0: 2.0 * (y - y0) / n,
            method="SLSQP",
            bounds=[(1e-9, None)] * (2 * m) + [(None, None)] * m,
            constraints=[
                {"type": "eq", "fun": lambda y: prob.eq(y)[0], "jac": lambda y: prob.eq(y)[1]},
                {"type": "ineq", "fun": clearance},
            ],
            options=_SLSQP_OPTIONS,
        )
        y = np.asarray(res.x, dtype=float)
        if np.max(np.abs(prob.eq(y)[0])) <= 1e-7 and np.min(clearance(y)) >= -1e-7:
            l0, hh, va = prob.split(y)
            return {"lengths": l0, "H": hh, "V_A": va}
    return None
