"""Calibration: the model's parameters identified from measured poses.

The parameters of a real installation are not known exactly (cable weight,
EA, platform mass, anchor and attachment points, an offset per winch).
Users command unstrained lengths, measure where the platform hangs (a total
station or laser tracker: positions, or full poses), and fit the model so
that its exact catenary FK of the commanded lengths reproduces the
measurements:

    minimise  sum_k | W (FK(lengths_k + offsets; p) - measured_k) |^2   over p

by Levenberg-Marquardt (``scipy.optimize.least_squares``), the Jacobian
the core's derivative of the equilibrium pose in every parameter
(:meth:`Manipulator.parameter_jacobian`): one batched FK and one batched
Jacobian per step. The result carries the covariance of the estimates
(from the Jacobian and the residuals' own scatter) and their
identifiability: the condition number of the scaled Jacobian and the
combinations of parameters the data cannot separate (its near-null right
singular vectors).

With a ``prior`` (a standard deviation of each parameter about its nominal
value, what a survey and the catalogue say) the estimate is the posterior's
mode, ``minimise |r / s|^2 + |u / sigma|^2``, and the covariance the
posterior's, ``(J^T J / s^2 + diag(sigma^-2))^-1``: where the data hardly
see a combination (an anchor along its cable against the winch's offset,
seen from positions) it keeps the prior's spread instead of wandering along
a nearly flat, curved valley that a linearised covariance misjudges.

Parameter names: ``"mass"`` (kg), ``"w"`` (N/m) and ``"ea"`` (N) for every
cable at once, ``"w_per_cable"`` and ``"ea_per_cable"`` one per cable,
``"anchors"`` (3 per cable, m), ``"attachments"`` (3 per
cable, m), ``"length_offsets"`` (1 per cable, m: the true unstrained length
is the commanded one plus the offset).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import least_squares  # type: ignore[import-untyped]

from fastcable._arrays import CableName, as_float_array, invalid
from fastcable.manipulator import Manipulator, ParameterJacobian
from fastcable.parameters import (
    general_config,
    orientation_rate,
    orientation_residual,
    parameter_columns,
    parameter_labels,
    parameter_layout,
)

__all__ = [
    "PARAMETERS",
    "Calibration",
    "calibrate",
]

Float = npt.NDArray[np.float64]

#: The logarithm of the largest factor by which mass, w or EA may move from
#: the nominal model's (e^SPAN = 10).
SPAN = float(np.log(10.0))

#: The parameter names :func:`calibrate` knows, with their units.
PARAMETERS = {
    "mass": "kg",
    "w": "N/m",
    "ea": "N",
    "w_per_cable": "N/m",
    "ea_per_cable": "N",
    "anchors": "m",
    "attachments": "m",
    "length_offsets": "m",
}


@dataclass(frozen=True)
class Calibration:
    """What :func:`calibrate` identified.

    Attributes
    ----------
    robot : Manipulator
        The identified model (the length offsets are not part of it: add
        ``estimates["length_offsets"]`` to commanded lengths).
    estimates, std : dict of str to float or ndarray
        Each parameter's estimate and standard deviation (SI units; arrays
        (m,) or (m, 3) for per-cable parameters).
    labels : list of str
        The scalar unknowns in order, e.g. ``"anchors[2].z"``.
    covariance : ndarray, (k, k)
        Of the scalar unknowns (SI units), ``s^2 (J^T J)^+`` with ``s^2`` the
        weighted residuals' variance, the pseudo-inverse where the data
        cannot separate some combinations; with a prior the posterior's,
        ``(J^T J / s^2 + diag(sigma^-2))^-1``.
    residual_mm : float
        RMS of the position residuals at the estimate (mm).
    residual_mrad : float or None
        RMS of the orientation residuals (mrad), for measured full poses.
    condition : float
        Condition number of the Jacobian in the search's units (1% of a
        mass, w or EA; 1 cm of a point or length); inf where rank-deficient.
    unidentifiable : list of dict of str to float
        The combinations the data cannot separate: each a unit vector over
        ``labels`` (only the weights above 0.05 kept), a direction along
        which the fit does not change.
    identifiable : dict of str to ndarray of bool
        Per parameter, which of its scalars lie outside every such
        combination (their estimates and covariances mean something); with
        a prior, those whose standard deviation the data at least halve
        from the prior's (the others are mostly what the prior said).
    iterations : int
        Function evaluations of the Levenberg-Marquardt search.
    """

    robot: Manipulator
    estimates: dict[str, Any]
    std: dict[str, Any]
    labels: list[str]
    covariance: Float
    residual_mm: float
    residual_mrad: float | None
    condition: float
    unidentifiable: list[dict[str, float]]
    identifiable: dict[str, npt.NDArray[np.bool_]]
    iterations: int


def calibrate(
    robot: Manipulator,
    lengths: npt.ArrayLike,
    measured_poses: npt.ArrayLike,
    params: Sequence[str] = ("mass", "w", "ea"),
    *,
    cable: CableName = "catenary",
    weights: npt.ArrayLike | None = None,
    prior: Mapping[str, Any] | None = None,
    noise_m: float | None = None,
    orientation_scale_m: float | None = None,
    max_iterations: int = 50,
) -> Calibration:
    """Identify ``params`` of ``robot`` from commanded lengths and measured poses.

    Parameters
    ----------
    robot : Manipulator
        The nominal model: the search's start and every parameter not fitted.
    lengths : array_like, (n, m)
        Commanded unstrained lengths (m).
    measured_poses : array_like, (n, 6) or (n, 3)
        Where the platform was measured: full poses (m, rad) or positions (m).
    params : sequence of str
        Names among :data:`PARAMETERS`.
    cable : {"catenary", "line"}
        The cable model of the FK (the catenary: the real cables sag).
    weights : array_like, (n,), optional
        A weight per measurement (e.g. 1 / its standard deviation in m).
    prior : mapping of str to float or array_like, optional
        What is known before the measurements: a standard deviation of each
        fitted parameter about the nominal model's value, relative for
        ``"mass"``, ``"w"``, ``"ea"`` and their per-cable forms (0.01 is 1%),
        in m for the others (a scalar for all of a parameter's scalars, or
        one per scalar; ``"w"`` and ``"ea"`` serve their per-cable forms);
        e.g. :data:`fastcable.uncertainty.UNCERTAINTY`.
        With a prior the estimate is the posterior's mode and the covariance
        the posterior's: directions the data hardly see keep the prior's
        spread instead of wandering. Every fitted parameter needs one.
    noise_m : float, optional
        The standard deviation of one weighted residual (m without
        ``weights``) that a prior is weighed against; default: estimated
        from the residuals of the fit without the prior.
    orientation_scale_m : float, optional
        Metres per radian of orientation residual (full poses): default the
        platform's largest attachment radius, the displacement a rotation
        gives its cable points.
    max_iterations : int
        Bound on Levenberg-Marquardt steps (scipy's ``max_nfev`` is 20 x it).

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        For unknown parameters, shapes that do not match, non-finite data
        or a prior that misses a fitted parameter.
    """
    l0 = as_float_array(lengths, "lengths")
    meas = as_float_array(measured_poses, "measured_poses")
    m = robot.n_cables
    if l0.ndim != 2 or l0.shape[1] != m:
        raise invalid("lengths", l0.shape, f"must have shape (n, {m})")
    if meas.ndim != 2 or meas.shape[0] != l0.shape[0] or meas.shape[1] not in (3, 6):
        raise invalid("measured_poses", meas.shape, f"must have shape ({l0.shape[0]}, 3 or 6)")
    if not (np.all(np.isfinite(l0)) and np.all(np.isfinite(meas))):
        raise invalid("lengths", "non-finite", "lengths and measured poses must be finite")
    n = l0.shape[0]
    wts = (
        np.ones(n) if weights is None else np.broadcast_to(as_float_array(weights, "weights"), (n,))
    )
    if not np.all(np.isfinite(wts) & (wts > 0)):
        raise invalid("weights", "non-positive", "must be finite and > 0")
    if noise_m is not None and not (np.isfinite(noise_m) and noise_m > 0):
        raise invalid("noise_m", noise_m, "must be finite and > 0")
    full = meas.shape[1] == 6
    scale = (
        float(np.max(np.linalg.norm(robot.attachments, axis=1)))
        if orientation_scale_m is None
        else float(orientation_scale_m)
    )
    layout = parameter_layout(robot, params)
    labels = parameter_labels(layout)
    k = len(labels)
    sigma_u = None if prior is None else _prior_in_units(layout, prior)
    guess = np.array(meas if full else np.hstack([meas, np.zeros((n, 3))]))
    if not full:
        fk0 = robot.fk(l0, cable, on_error="mask")
        guess[:, 3:] = np.where(np.isfinite(fk0.poses[:, 3:]), fk0.poses[:, 3:], 0.0)
    problem = _Problem(robot, l0, meas, wts, scale, layout, cable, guess)

    # Without a prior the search runs in the combinations the data see at
    # the start (the right singular vectors of the Jacobian above 1e-6 of
    # the largest): along the others (an exact symmetry such as mass, w and
    # EA scaled together, seen from positions) the estimate stays nominal.
    _, sv0, vt0 = np.linalg.svd(problem.jacobian(np.zeros(k)), full_matrices=False)
    seen = sv0 > 1e-6 * (sv0[0] if sv0.size else 1.0)
    weak = vt0[~seen]
    lm = {"method": "lm", "max_nfev": 20 * max_iterations, "xtol": 1e-12, "ftol": 1e-12}
    if sigma_u is None:
        basis = vt0[seen].T
        fit = least_squares(
            lambda z: problem.residuals(basis @ z),
            np.zeros(basis.shape[1]),
            jac=lambda z: problem.jacobian(basis @ z) @ basis,
            **lm,
        )
        u_hat = basis @ fit.x
        nfev = int(fit.nfev)
        r = problem.residuals(u_hat)
        s2 = float(r @ r) / max(r.size - basis.shape[1], 1)
    else:
        # The posterior's mode: the data residuals in units of the noise s
        # beside each unknown in units of its prior deviation. Unless given,
        # s is the residuals' scatter over their degrees of freedom (the
        # data less what the fit takes, tr of its hat matrix), found by
        # refitting from the last answer until it settles.
        inv_sigma = 1.0 / sigma_u
        r0 = problem.residuals(np.zeros(k))
        s_noise = float(noise_m) if noise_m is not None else float(np.sqrt(np.mean(r0**2)))
        u_hat, nfev = np.zeros(k), 0
        for _ in range(20):
            post = least_squares(
                lambda u, s_=s_noise: np.concatenate([problem.residuals(u) / s_, u * inv_sigma]),
                u_hat,
                jac=lambda u, s_=s_noise: np.vstack([problem.jacobian(u) / s_, np.diag(inv_sigma)]),
                **lm,
            )
            u_hat, nfev = post.x, nfev + int(post.nfev)
            if noise_m is not None:
                break
            r = problem.residuals(u_hat)
            jw = problem.jacobian(u_hat) / s_noise
            hat = np.trace(np.linalg.solve(jw.T @ jw + np.diag(inv_sigma**2), jw.T @ jw))
            s_new = float(np.sqrt(float(r @ r) / max(r.size - hat, 1.0)))
            settled = abs(s_new / s_noise - 1.0) < 1e-3
            s_noise = s_new
            if settled:
                break
        r = problem.residuals(u_hat)
        s2 = s_noise**2
    model, _ = problem.build(u_hat)
    jac = problem.jacobian(u_hat)
    if sigma_u is None:
        # The covariance in the searched combinations, from the Jacobian at
        # the estimate, (J^T J)^-1 through the SVD (stable however
        # ill-conditioned: a direction the data hardly see gets the large
        # variance it has); the others are what the data cannot separate.
        _, sv, vtb = np.linalg.svd(jac @ basis, full_matrices=False)
        a = basis @ vtb.T
        with np.errstate(divide="ignore", invalid="ignore"):
            cov_u = (a / sv**2) @ a.T * s2
        condition = (
            float(sv[0] / sv[-1]) if weak.shape[0] == 0 and sv.size and sv[-1] > 0 else float("inf")
        )
    else:
        info = jac.T @ jac / s2
        cov_u = np.linalg.inv(info + np.diag(inv_sigma**2))
        sv = np.linalg.svd(jac, compute_uv=False)
        condition = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    unident = [{labels[i]: float(v[i]) for i in np.flatnonzero(np.abs(v) > 0.05)} for v in weak]
    blind = np.zeros(k, dtype=bool)
    for v in weak:
        blind |= np.abs(v) > 0.05
    if sigma_u is not None:
        # With a prior, what the data tell: at least halving its spread.
        blind |= np.sqrt(np.diag(cov_u)) > 0.5 * sigma_u
    jac_scale = problem.slopes(u_hat)
    cov = cov_u * np.outer(jac_scale, jac_scale)
    d = problem.unpack(u_hat)
    estimates: dict[str, Any] = {}
    std: dict[str, Any] = {}
    identifiable: dict[str, npt.NDArray[np.bool_]] = {}
    base = {"anchors": robot.anchors, "attachments": robot.attachments, "length_offsets": 0.0}
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    at = 0
    for name, size, shape in layout:
        if name in POSITIVE:
            estimates[name] = float(np.mean(d[name])) if size == 1 else np.asarray(d[name])
        else:
            estimates[name] = base[name] + d[name]
        s_ = sd[at : at + size]
        std[name] = float(s_[0]) if not shape else s_.reshape(shape)
        identifiable[name] = (
            ~blind[at : at + size].reshape(shape) if shape else np.array(not blind[at])
        )
        at += size
    pos = r.reshape(n, -1)[:, :3] / wts[:, None]
    ori = r.reshape(n, -1)[:, 3:] / (scale * wts[:, None]) if full else None
    return Calibration(
        robot=model,
        estimates=estimates,
        std=std,
        labels=labels,
        covariance=cov,
        residual_mm=float(np.sqrt(np.mean(np.sum(pos**2, axis=1)))) * 1e3,
        residual_mrad=None
        if ori is None
        else float(np.sqrt(np.mean(np.sum(ori**2, axis=1)))) * 1e3,
        condition=condition,
        unidentifiable=unident,
        identifiable=identifiable,
        iterations=nfev,
    )


#: The parameters moved through the logarithm of their ratio to the nominal.
POSITIVE = ("mass", "w", "ea", "w_per_cable", "ea_per_cable")

#: The search's unit of each unknown: 1% of a mass, w or EA, 1 cm of a
#: point or a length.
UNIT = 0.01


def _prior_in_units(
    layout: list[tuple[str, int, tuple[int, ...]]], prior: Mapping[str, Any]
) -> Float:
    """The prior's standard deviations in the search's units, one per unknown."""
    out = []
    for name, size, _ in layout:
        # a per-cable parameter takes its global one's deviation where it has none
        key = name if name in prior else name.removesuffix("_per_cable")
        if key not in prior:
            raise invalid("prior", name, "needs a standard deviation for every fitted parameter")
        v = np.broadcast_to(as_float_array(prior[key], f"prior[{key!r}]"), (size,)).ravel()
        if not np.all(np.isfinite(v) & (v > 0)):
            raise invalid(f"prior[{name!r}]", v, "must be finite and > 0")
        # a relative deviation is (to first order) one of the logarithm
        out.append(v / UNIT)
    return np.concatenate(out)


class _Problem:
    """The calibration's residuals and their Jacobian in the search's unknowns u.

    Each unknown is in units of its typical size (:data:`UNIT`): mass, w and
    EA through the logarithm of the ratio to the nominal one, saturating at
    a factor e^SPAN (they stay positive, and one the data hardly see, such
    as EA where the stretch is the noise, stops short of an inextensible
    cable); points and lengths as displacements. The Jacobian is the core's
    :meth:`Manipulator.parameter_jacobian` at the FK of the last u, through
    the chain rule: one FK and one Jacobian batch per step.
    """

    def __init__(
        self,
        robot: Manipulator,
        l0: Float,
        meas: Float,
        wts: Float,
        scale: float,
        layout: list[tuple[str, int, tuple[int, ...]]],
        cable: CableName,
        guess: Float,
    ) -> None:
        self.robot, self.l0, self.meas, self.wts = robot, l0, meas, wts
        self.scale, self.layout, self.cable, self.guess = scale, layout, cable, guess
        self.full = meas.shape[1] == 6
        self.nominal: dict[str, Any] = {
            "mass": robot.mass,
            "w": robot.w,
            "ea": robot.ea,
            "w_per_cable": robot.w,
            "ea_per_cable": robot.ea,
        }
        self._last: tuple[bytes, Manipulator, Float, Float] | None = None

    def unpack(self, u: Float) -> dict[str, Any]:
        """The parameters' values (positive ones) or changes (the others) at u."""
        out: dict[str, Any] = {}
        at = 0
        for name, size, shape in self.layout:
            v = u[at : at + size] * UNIT
            at += size
            if name in POSITIVE:
                factor = np.exp(SPAN * np.tanh(v / SPAN))
                out[name] = self.nominal[name] * (float(factor[0]) if size == 1 else factor)
            else:
                out[name] = v.reshape(shape)
        return out

    def slopes(self, u: Float) -> Float:
        """d value / d u of every unknown: value x unit x the saturation's
        slope for the positive ones, the unit for the others."""
        d = self.unpack(u)
        out = []
        at = 0
        for name, size, _ in self.layout:
            if name in POSITIVE:
                x = u[at : at + size] * UNIT / SPAN
                value = np.broadcast_to(d[name], (size,)) if size > 1 else float(np.mean(d[name]))
                out.append(UNIT * value * (1.0 - np.tanh(x) ** 2))
            else:
                out.append(np.full(size, UNIT))
            at += size
        return np.concatenate(out)

    def build(self, u: Float) -> tuple[Manipulator, Float]:
        """The model at u and the lengths its cables really have."""
        d = self.unpack(u)
        robot = self.robot
        model = Manipulator.from_dict(
            general_config(
                robot,
                mass=d.get("mass"),
                w=d.get("w", d.get("w_per_cable")),
                ea=d.get("ea", d.get("ea_per_cable")),
                anchors=robot.anchors + d["anchors"] if "anchors" in d else None,
                attachments=robot.attachments + d["attachments"] if "attachments" in d else None,
            )
        )
        return model, self.l0 + d.get("length_offsets", 0.0)

    def solve(self, u: Float) -> tuple[Manipulator, Float, Float]:
        """The model, the lengths and FK's poses at u (the last u's kept)."""
        key = u.tobytes()
        if self._last is None or self._last[0] != key:
            model, lens = self.build(u)
            fk = model.fk(lens, self.cable, guess=self.guess, on_error="mask")
            self._last = (key, model, lens, np.atleast_2d(fk.poses))
        _, model, lens, q = self._last
        return model, lens, q

    def residuals(self, u: Float) -> Float:
        """Weighted (FK - measured) per measurement: positions (m) and, for
        full poses, the rotation vector times the orientation scale."""
        _, _, q = self.solve(u)
        meas, wts = self.meas, self.wts
        r = [(q[:, :3] - meas[:, :3]) * wts[:, None]]
        if self.full:
            r.append(orientation_residual(q, meas) * self.scale * wts[:, None])
        out = np.concatenate(r, axis=1).ravel()
        # A failed FK row: a large, finite residual (the search backs off).
        return np.where(np.isfinite(out), out, 1e3)

    def jacobian(self, u: Float) -> Float:
        """d residuals / d u: the core's d pose / d parameters at u's FK."""
        model, lens, q = self.solve(u)
        n = len(q)
        ok = np.all(np.isfinite(q), axis=1)
        slopes = self.slopes(u)
        columns = np.zeros((n, 6, len(slopes)))
        if np.any(ok):
            jac = model.parameter_jacobian(q[ok], lens[ok], self.cable, on_error="mask")
            finite = ParameterJacobian.from_matrix(np.nan_to_num(jac.matrix), single=False)
            columns[ok] = parameter_columns(finite, self.layout, model)
        # d pose / d value of each unknown, times d value / d u
        dq = columns * slopes[None, None, :]
        rows = [dq[:, :3, :] * self.wts[:, None, None]]
        if self.full:
            rows.append(
                np.einsum("nij,njk->nik", orientation_rate(q, self.meas), dq[:, 3:, :])
                * (self.scale * self.wts)[:, None, None]
            )
        out = np.concatenate(rows, axis=1).reshape(-1, dq.shape[2])
        return np.where(np.isfinite(out), out, 0.0)
