"""The compensation fitted to the full pose and the richer correction: the
fits against scipy's own least squares on the same objective written here,
and what each buys in position and orientation on held-out poses."""

from __future__ import annotations

import fastcable as fc
import numpy as np
import pytest
from fastcable.paper.compensation import (
    QUADRATIC_TERMS,
    Polynomial,
    Quadratic,
    commanded_lengths,
    error_norms,
    fit_least_squares,
    pose_errors,
)
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

ROBOT = fc.fast_model()
FIT = fc.DEFAULT_WORKSPACE.sample(120, np.random.default_rng(5))
HELD = fc.DEFAULT_WORKSPACE.sample(400, np.random.default_rng(6))
WEIGHT_M = 0.5  # the platform's attachment radius


def residuals(correction, poses: np.ndarray, weight: float | None) -> np.ndarray:
    """The objective written independently: FK of the compensated lengths from the
    targets, position error and (weighted) rotation vector, flattened (m)."""
    ik = ROBOT.ik(poses, "line")
    lengths = ik.lengths + correction(ik.span, ik.height, ik.H)
    reached = ROBOT.fk(lengths, "catenary", guess=poses).poses
    r = [reached[:, :3] - poses[:, :3]]
    if weight is not None:
        ra = Rotation.from_euler("ZYX", reached[:, 5:2:-1])
        rb = Rotation.from_euler("ZYX", poses[:, 5:2:-1])
        r.append((rb.inv() * ra).as_rotvec() * weight)
    return np.hstack(r).ravel()


@pytest.mark.parametrize(
    ("correction", "objective"),
    [("paper", "pose"), ("quadratic", "position"), ("quadratic", "pose")],
)
def test_the_fit_is_the_least_squares_optimum(correction: str, objective: str) -> None:
    """scipy's trust-region least squares, started from our answer, finds nothing
    better than it by more than its own stopping tolerance."""
    weight = WEIGHT_M if objective == "pose" else None
    fit = fit_least_squares(
        ROBOT, FIT, objective=objective, correction=correction, orientation_weight_m=weight
    )
    kind = Polynomial if correction == "paper" else Quadratic
    c0 = fit.polynomial.as_array()
    scale = np.where(c0 != 0, np.abs(c0), 1.0)
    ours = residuals(fit.polynomial, FIT, weight)
    ref = least_squares(
        lambda z: residuals(kind.from_array(z * scale), FIT, weight),
        c0 / scale,
        diff_step=1e-6,
        xtol=1e-12,
        ftol=1e-12,
    )
    assert ref.success
    assert np.sum(ours**2) <= np.sum(ref.fun**2) * (1 + 1e-4)


def test_the_full_pose_objective_repairs_the_orientation() -> None:
    """Eq. 29's fit makes the orientation worse than the line model's; fitted to the
    full pose the same polynomial keeps a fraction of both errors, and the quadratic
    does better than either on both."""
    out = {}
    for name, corr, obj in [
        ("eq29", "paper", "position"),
        ("pose", "paper", "pose"),
        ("quadratic_pose", "quadratic", "pose"),
    ]:
        f = fit_least_squares(ROBOT, FIT, objective=obj, correction=corr)
        assert f.settings["objective"] == obj and f.settings["correction"] == corr
        p, o = error_norms(
            pose_errors(ROBOT, HELD, commanded_lengths(ROBOT, HELD, f.polynomial)), HELD
        )
        out[name] = (np.sqrt(np.mean(p**2)), np.sqrt(np.mean(o**2)))
    p_line, o_line = error_norms(
        pose_errors(ROBOT, HELD, commanded_lengths(ROBOT, HELD, None)), HELD
    )
    line = (np.sqrt(np.mean(p_line**2)), np.sqrt(np.mean(o_line**2)))
    assert out["eq29"][1] > line[1]  # the orientation made worse
    assert out["pose"][1] < out["eq29"][1] / 4
    assert out["pose"][0] < line[0] / 30
    assert out["quadratic_pose"][0] < out["pose"][0]
    assert out["quadratic_pose"][1] < out["pose"][1]


def test_starts_and_quadratic_terms() -> None:
    """Both starts reach the same optimum on the 40 m model; the quadratic's terms
    are what it says; bad options are refused."""
    a = fit_least_squares(ROBOT, FIT, start="line")
    b = fit_least_squares(ROBOT, FIT, start="lengths")
    assert a.rms_mm == pytest.approx(b.rms_mm, rel=1e-3)
    assert b.settings["start"].startswith("the least-squares fit")
    L, h, H = 19.5, 9.6, 710.0
    c = np.arange(1.0, 11.0) * 1e-6
    q = Quadratic.from_array(c)
    terms = [1, L, h, H / 1e3, L**2, h**2, (H / 1e3) ** 2, L * h, L * H / 1e3, h * H / 1e3]
    assert q(L, h, H) == pytest.approx(np.dot(c, terms), rel=1e-14)
    assert list(q.as_dict()) == list(QUADRATIC_TERMS)
    with pytest.raises(ValueError, match="coefficients"):
        Quadratic((1.0, 2.0))
    with pytest.raises(ValueError, match="objective"):
        fit_least_squares(ROBOT, FIT, objective="angles")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="correction"):
        fit_least_squares(ROBOT, FIT, correction="cubic")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="start"):
        fit_least_squares(ROBOT, FIT, start="zero")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="orientation_weight_m"):
        fit_least_squares(ROBOT, FIT, objective="pose", orientation_weight_m=-1.0)
