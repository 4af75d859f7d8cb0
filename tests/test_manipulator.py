"""Tests of fastcable.Manipulator: the FAST model, IK, FK, statics and stiffness.

The reference answers here are computed independently of the library: the
FAST geometry from the paper's eqs. 18-19, the line model by a numpy linear
solve of J^T T = [0, 0, m g, 0, 0, 0], and the elastic catenary IK/FK by
setting up the 18 equations (six cables' Irvine equations and the six
platform equilibrium equations) in numpy and solving them with
``scipy.optimize.least_squares``. Conventions: docs/spec.md.
"""

from __future__ import annotations

import copy
import itertools
import subprocess
import sys
import textwrap
import time

import fastcable as fc
import numpy as np
import pytest
from fastcable.config import fast_config
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

# ---------------------------------------------------------------------------
# The FAST similarity model, written out from the paper (Table 1, eqs. 18-19)
# ---------------------------------------------------------------------------
G = 9.81
MASS = 213.0
R_A, R_B, H_TOWER = 0.5, 20.0, 18.0
EA = 1.6e11 * np.pi * 0.008**2 / 4  # 8.0425e6 N
W = 0.5145 * G  # N per unstrained metre
_I = np.arange(1, 7)
TOWERS = np.column_stack(
    [R_B * np.cos((_I - 1) * np.pi / 3), R_B * np.sin((_I - 1) * np.pi / 3), np.full(6, H_TOWER)]
)
_J = np.arange(1, 4)
PLATFORM = np.column_stack(
    [R_A * np.cos((4 * _J - 3) * np.pi / 6), R_A * np.sin((4 * _J - 3) * np.pi / 6), np.zeros(3)]
)
ATTACH = np.array([0, 0, 1, 1, 2, 2])  # cable i -> platform point ceil(i/2), 0-based

CENTRE = np.array([0.0, 0.0, 8.4, 0.0, 0.0, 0.0])
POSES = [
    CENTRE,
    np.array([1.5, -0.8, 9.0, 0.03, -0.05, 0.02]),
    np.array([-1.9, 0.4, 8.9, -0.06, 0.04, -0.03]),
    np.array([0.3, 1.8, 9.6, 0.1, 0.0, 0.05]),
    np.array([0.0, 0.0, 9.4, 0.0, 0.0, 0.0]),
    np.array([2.0, 0.0, 8.7, 0.0, -np.deg2rad(6.0), 0.0]),
]
POSE_IDS = ["centre", "off-centre", "left", "high-tilt", "top", "arc-end"]

# Default workspace (docs/spec.md): the crown cap through (0,0,8.4) and (2,0,8.7).
R_CROWN = (2.0**2 + 0.3**2) / (2 * 0.3)


def rotation(q: np.ndarray) -> np.ndarray:
    """R = Rz(gamma) Ry(beta) Rx(alpha) for poses (..., 6): (..., 3, 3)."""
    q = np.asarray(q, dtype=float)
    a, b, g = q[..., 3], q[..., 4], q[..., 5]
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    one, zero = np.ones_like(a), np.zeros_like(a)
    rx = np.stack([one, zero, zero, zero, ca, -sa, zero, sa, ca], -1).reshape((*a.shape, 3, 3))
    ry = np.stack([cb, zero, sb, zero, one, zero, -sb, zero, cb], -1).reshape((*a.shape, 3, 3))
    rz = np.stack([cg, -sg, zero, sg, cg, zero, zero, zero, one], -1).reshape((*a.shape, 3, 3))
    return rz @ ry @ rx


def anchors(q: np.ndarray) -> np.ndarray:
    """Platform anchor of each cable in the inertial frame, A = R a_j + O': (..., 6, 3)."""
    q = np.asarray(q, dtype=float)
    a = PLATFORM[ATTACH]  # (6, 3)
    return np.einsum("...ij,cj->...ci", rotation(q), a) + q[..., None, :3]


def cable_geometry(q: np.ndarray):
    """Per cable: anchors A, span L, height h = z_B - z_A, horizontal unit e (A -> B)."""
    a = anchors(q)
    d = TOWERS - a
    span = np.hypot(d[..., 0], d[..., 1])
    e = np.stack([d[..., 0] / span, d[..., 1] / span, np.zeros_like(span)], -1)
    return a, d, span, d[..., 2], e


def line_statics(q: np.ndarray, mass: float = MASS, ea: float = EA):
    """Independent line model for poses (..., 6): tension T, chord l, l0 = l / (1 + T/EA)."""
    q = np.asarray(q, dtype=float)
    a, d, _, _, _ = cable_geometry(q)
    chord = np.linalg.norm(d, axis=-1)
    u = d / chord[..., None]
    lever = a - q[..., None, :3]
    jt = np.concatenate([u, np.cross(lever, u)], axis=-1)  # (..., cable, 6): rows of J
    rhs = np.zeros((*q.shape[:-1], 6, 1))
    rhs[..., 2, 0] = mass * G
    t = np.linalg.solve(np.swapaxes(jt, -1, -2), rhs)[..., 0]
    return t, chord, chord / (1.0 + t / ea)


def irvine_residual(span, height, hh, va, l0, ea=EA, w=W):
    """Irvine's elastic catenary (docs/spec.md), residuals in metres."""
    vb = va + w * l0
    r_span = hh * l0 / ea + (hh / w) * (np.arcsinh(vb / hh) - np.arcsinh(va / hh)) - span
    r_height = (
        (va * l0 + w * l0**2 / 2) / ea
        + (hh / w) * (np.sqrt(1 + (vb / hh) ** 2) - np.sqrt(1 + (va / hh) ** 2))
        - height
    )
    return r_span, r_height


def equilibrium_residual(q, hh, va, mass=MASS):
    """sum f_i - m g z and sum (A_i - O') x f_i, f_i = H e + V_A z: scaled by m g."""
    a, _, _, _, e = cable_geometry(q)
    f = hh[:, None] * e + va[:, None] * np.array([0.0, 0.0, 1.0])
    force = f.sum(0) - np.array([0.0, 0.0, mass * G])
    moment = np.cross(a - q[:3], f).sum(0)
    mg = mass * G
    return np.concatenate([force / mg, moment / (mg * R_A)])


_TIGHT = {"xtol": 1e-15, "ftol": 1e-15, "gtol": 1e-15, "method": "lm", "max_nfev": 5000}


def scipy_catenary_ik(q, x0=None, mass=MASS, w=W):
    """Solve the 18 IK equations in (H, V_A, l0); seeded from the line model."""
    q = np.asarray(q, dtype=float)
    _, _, span, height, _ = cable_geometry(q)
    if x0 is None:
        t, chord, l0 = line_statics(q, mass)
        x0 = np.concatenate([t * span / chord, t * height / chord, l0])

    def fun(x):
        hh, va, l0 = x[:6], x[6:12], x[12:]
        rs, rh = irvine_residual(span, height, hh, va, l0, w=w)
        return np.concatenate([rs, rh, equilibrium_residual(q, hh, va, mass)])

    scale = np.concatenate([np.full(12, mass * G / 6), np.full(6, 20.0)])
    sol = least_squares(fun, x0, x_scale=scale, **_TIGHT)
    assert np.max(np.abs(sol.fun)) < 1e-11, f"scipy IK did not converge at {q}: {sol.message}"
    return sol.x[12:], sol.x[:6], sol.x[6:12]


def scipy_catenary_fk(l0, seed_pose, mass=MASS):
    """Solve the 18 FK equations in (pose, H, V_A) for unstrained lengths l0."""
    seed_pose = np.asarray(seed_pose, dtype=float)
    t, chord, _ = line_statics(seed_pose, mass)
    _, _, span, height, _ = cable_geometry(seed_pose)
    x0 = np.concatenate([seed_pose, t * span / chord, t * height / chord])

    def fun(x):
        q, hh, va = x[:6], x[6:12], x[12:]
        _, _, span, height, _ = cable_geometry(q)
        rs, rh = irvine_residual(span, height, hh, va, l0)
        return np.concatenate([rs, rh, equilibrium_residual(q, hh, va, mass)])

    scale = np.concatenate([np.ones(3), np.full(3, 0.1), np.full(12, mass * G / 6)])
    sol = least_squares(fun, x0, x_scale=scale, **_TIGHT)
    assert np.max(np.abs(sol.fun)) < 1e-11, f"scipy FK did not converge for {l0}: {sol.message}"
    return sol.x[:6], sol.x[6:12], sol.x[12:]


def scipy_line_fk(l0, seed_pose, mass=MASS):
    """Line-model FK: six equilibrium equations in the pose, T = EA (l / l0 - 1)."""

    def fun(q):
        _, d, span, height, _ = cable_geometry(q)
        chord = np.linalg.norm(d, axis=-1)
        t = EA * (chord / l0 - 1.0)
        return equilibrium_residual(q, t * span / chord, t * height / chord, mass)

    sol = least_squares(fun, seed_pose, x_scale=np.array([1e-3] * 3 + [1e-4] * 3), **_TIGHT)
    assert np.max(np.abs(sol.fun)) < 1e-11
    return sol.x


def euler_zyx(rotvec: np.ndarray) -> np.ndarray:
    """[alpha, beta, gamma] of R = Rz(gamma) Ry(beta) Rx(alpha) for rotation vectors (n, 3)."""
    gamma_beta_alpha = Rotation.from_rotvec(rotvec).as_euler("ZYX")
    return gamma_beta_alpha[:, ::-1]


def sample_workspace(rng: np.random.Generator, n: int) -> np.ndarray:
    """The default workspace of docs/spec.md: uniform in area and height, tied tilt."""
    r = 2.0 * np.sqrt(rng.random(n))
    phi = rng.uniform(0.0, 2 * np.pi, n)
    z = 8.4 + R_CROWN - np.sqrt(R_CROWN**2 - r**2) + rng.random(n)
    axis = np.column_stack([-np.sin(phi), np.cos(phi), np.zeros(n)])
    angle = -np.deg2rad(6.0) * r / 2.0
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z, euler_zyx(axis * angle[:, None])])


def sample_box(rng: np.random.Generator, n: int) -> np.ndarray:
    """A wider box: |x|, |y| <= 3 m, z in [8, 10] m, each angle within 8 deg."""
    t = np.deg2rad(8.0)
    return np.column_stack(
        [
            rng.uniform(-3, 3, n),
            rng.uniform(-3, 3, n),
            rng.uniform(8, 10, n),
            rng.uniform(-t, t, (n, 3)),
        ]
    )


def circle_trajectory(n: int = 2000) -> np.ndarray:
    """The paper's circle trajectory (docs/spec.md), n samples over one turn."""
    phi = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    axis = np.column_stack([-np.sin(phi), np.cos(phi), np.zeros(n)])
    eul = euler_zyx(axis * -np.deg2rad(6.0))
    return np.column_stack([2 * np.cos(phi), 2 * np.sin(phi), np.full(n, 8.7), eul])


def arc_trajectory(rate_hz: float = 10.0, speed: float = 2.5e-3) -> np.ndarray:
    """The paper's arc trajectory sampled at the control rate."""
    theta_end = np.arcsin(2.0 / R_CROWN)
    s_end = R_CROWN * theta_end
    s = np.linspace(0.0, s_end, round(s_end / (speed / rate_hz)) + 1)
    th = s / R_CROWN
    zero = np.zeros_like(s)
    return np.column_stack(
        [
            R_CROWN * np.sin(th),
            zero,
            8.4 + R_CROWN * (1 - np.cos(th)),
            zero,
            -np.deg2rad(6.0) * s / s_end,
            zero,
        ]
    )


def line_trajectory(rate_hz: float = 10.0, speed: float = 2.3e-3) -> np.ndarray:
    z = np.linspace(8.4, 9.4, round(1.0 / (speed / rate_hz)) + 1)
    q = np.zeros((len(z), 6))
    q[:, 2] = z
    return q


# ---------------------------------------------------------------------------
# The reference helpers themselves
# ---------------------------------------------------------------------------
def test_reference_helpers_are_self_consistent():
    q = np.array([0.4, -0.3, 9.1, 0.05, -0.07, 0.11])
    r_scipy = Rotation.from_euler("ZYX", q[[5, 4, 3]]).as_matrix()
    np.testing.assert_allclose(rotation(q), r_scipy, atol=1e-15)
    # The tilt of the workspace sampler at polar angle 0 is a pure -6 deg * r / 2 about +y.
    eul = euler_zyx(np.array([[0.0, -np.deg2rad(6.0) * 0.7, 0.0]]))[0]
    np.testing.assert_allclose(eul, [0.0, -np.deg2rad(6.0) * 0.7, 0.0], atol=1e-15)
    # The crown cap passes through both ends of the arc trajectory.
    arc = arc_trajectory()
    np.testing.assert_allclose(arc[0, :3], [0, 0, 8.4], atol=1e-12)
    np.testing.assert_allclose(arc[-1, :3], [2, 0, 8.7], atol=1e-12)


# ---------------------------------------------------------------------------
# Model and configuration
# ---------------------------------------------------------------------------
def test_fast_model_matches_table_1_and_eqs_18_19(robot):
    np.testing.assert_allclose(robot.towers, TOWERS, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.platform_points, PLATFORM, rtol=0, atol=1e-12)
    assert robot.towers.shape == (6, 3)
    assert robot.platform_points.shape == (3, 3)
    np.testing.assert_array_equal(robot.attachment, [0, 0, 1, 1, 2, 2])
    np.testing.assert_allclose(robot.ea, np.full(6, EA), rtol=1e-14)
    assert abs(robot.ea[0] - 8.0425e6) < 0.5e2  # Table 1's rounded EA0
    np.testing.assert_allclose(robot.w, np.full(6, 0.5145 * 9.81), rtol=1e-14)
    assert robot.mass == 213.0
    assert robot.gravity == 9.81
    assert robot.weight == pytest.approx(213.0 * 9.81, rel=1e-15)
    # Cables 1, 2 meet at 30 deg, 3, 4 at 150 deg, 5, 6 at 270 deg.
    angles = np.rad2deg(np.arctan2(PLATFORM[:, 1], PLATFORM[:, 0])) % 360
    np.testing.assert_allclose(angles, [30, 150, 270], atol=1e-12)


def test_fast_model_overrides():
    heavy = fc.fast_model(mass=250.0)
    assert heavy.mass == 250.0
    assert heavy.weight == pytest.approx(250.0 * 9.81)
    np.testing.assert_allclose(heavy.towers, TOWERS, atol=1e-12)
    # The override changes the answers: more weight, more tension.
    v_a = heavy.ik(CENTRE).V_A
    np.testing.assert_allclose(v_a, 250.0 * 9.81 / 6, rtol=1e-12)
    thick = fc.fast_model(cable_diameter=0.01, cable_density=1.0, gravity=9.8)
    np.testing.assert_allclose(thick.ea, 1.6e11 * np.pi * 0.01**2 / 4, rtol=1e-14)
    np.testing.assert_allclose(thick.w, 9.8, rtol=1e-14)
    assert thick.gravity == 9.8
    # The default model is untouched.
    assert fc.fast_model().mass == 213.0


def _check_same_model(a: fc.Manipulator, b: fc.Manipulator) -> None:
    for name in ("towers", "platform_points", "attachment", "ea", "w", "home"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.mass == b.mass
    assert a.gravity == b.gravity


def test_from_dict(robot):
    m = fc.Manipulator.from_dict(fast_config())
    _check_same_model(m, robot)
    np.testing.assert_array_equal(m.ik(POSES[1]).lengths, robot.ik(POSES[1]).lengths)
    cfg = fast_config()
    cfg["platform"]["mass_kg"] = 250.0
    assert fc.Manipulator.from_dict(cfg).mass == 250.0


TOML_TEXT = """
[platform]
mass_kg = 213.0
radius_m = 0.5

[towers]
radius_m = 20.0
height_m = 18.0

[cable]
diameter_m = 0.008
density_kg_per_m = 0.5145
youngs_modulus_pa = 1.6e11

[environment]
gravity_m_per_s2 = 9.81

[solver]
home_pose = [0.0, 0.0, 8.9, 0.0, 0.0, 0.0]
"""


def test_from_toml(tmp_path, robot):
    path = tmp_path / "fast.toml"
    path.write_text(TOML_TEXT)
    m = fc.Manipulator.from_toml(path)
    _check_same_model(m, robot)
    m2 = fc.Manipulator.from_toml(str(path))
    _check_same_model(m2, robot)
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(TOML_TEXT.replace("mass_kg = 213.0", "mass_kg = 250.0"))
    assert fc.Manipulator.from_toml(heavy).mass == 250.0


def test_explicit_geometry_reproduces_fast(robot):
    cfg = fast_config()
    cfg["geometry"] = {
        "towers": TOWERS.tolist(),
        "platform_points": PLATFORM.tolist(),
        "attachment": ATTACH.tolist(),
    }
    m = fc.Manipulator.from_dict(cfg)
    np.testing.assert_allclose(m.ik(POSES[1]).lengths, robot.ik(POSES[1]).lengths, atol=1e-12)


def _mutate(section, key, value=None, delete=False):
    def f(cfg):
        if delete:
            if key is None:
                del cfg[section]
            else:
                del cfg[section][key]
        elif key is None:
            cfg[section] = value
        else:
            cfg.setdefault(section, {})[key] = value
        return cfg

    return f


BAD_CONFIGS = [
    ("unknown key", _mutate("platform", "mass_kgs", 3.0), "platform.mass_kgs"),
    ("unknown section", _mutate("platfrom", None, {"mass_kg": 1.0}), "platfrom"),
    ("wrong type str", _mutate("platform", "mass_kg", "heavy"), "platform.mass_kg"),
    ("wrong type bool", _mutate("platform", "mass_kg", True), "platform.mass_kg"),
    ("wrong type list", _mutate("cable", "diameter_m", [0.008]), "cable.diameter_m"),
    ("section not table", _mutate("cable", None, 3), "cable"),
    ("missing field", _mutate("cable", "diameter_m", delete=True), "cable.diameter_m"),
    ("missing section", _mutate("environment", None, delete=True), "environment.gravity"),
    ("negative mass", _mutate("platform", "mass_kg", -1.0), "platform.mass_kg"),
    ("zero diameter", _mutate("cable", "diameter_m", 0.0), "cable.diameter_m"),
    ("zero modulus", _mutate("cable", "youngs_modulus_pa", 0.0), "cable.youngs_modulus_pa"),
    ("nan density", _mutate("cable", "density_kg_per_m", float("nan")), "cable.density"),
    ("bad home shape", _mutate("solver", "home_pose", [0.0, 0.0, 8.9]), "solver.home_pose"),
    ("bad home type", _mutate("solver", "home_pose", "up"), "solver.home_pose"),
]


@pytest.mark.parametrize(
    ("mutate", "field"), [c[1:] for c in BAD_CONFIGS], ids=[c[0] for c in BAD_CONFIGS]
)
def test_from_dict_rejects_bad_config(mutate, field):
    cfg = mutate(copy.deepcopy(fast_config()))
    with pytest.raises(ValueError) as info:
        fc.Manipulator.from_dict(cfg)
    assert field in str(info.value)


TOML_BAD = [
    ("unknown key", "mass_kg = 213.0", "mass_kg = 213.0\ncolour = 3", "platform.colour"),
    ("wrong type", "mass_kg = 213.0", 'mass_kg = "213"', "platform.mass_kg"),
    ("negative mass", "mass_kg = 213.0", "mass_kg = -1.0", "platform.mass_kg"),
    ("zero diameter", "diameter_m = 0.008", "diameter_m = 0", "cable.diameter_m"),
    ("missing field", "density_kg_per_m = 0.5145\n", "", "cable.density_kg_per_m"),
    ("not toml", "[towers]", "[towers", ""),
]


@pytest.mark.parametrize(
    ("old", "new", "field"), [c[1:] for c in TOML_BAD], ids=[c[0] for c in TOML_BAD]
)
def test_from_toml_rejects_bad_file(tmp_path, old, new, field):
    assert old in TOML_TEXT
    path = tmp_path / "bad_config.toml"
    path.write_text(TOML_TEXT.replace(old, new))
    with pytest.raises(ValueError) as info:
        fc.Manipulator.from_toml(path)
    msg = str(info.value)
    assert field in msg
    assert "bad_config.toml" in msg


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"mass": -1.0}, "mass"),
        ({"cable_diameter": 0.0}, "diameter"),
        ({"youngs_modulus": -1.0}, "youngs_modulus"),
        ({"mass": "a lot"}, "mass"),
        ({"gravity": float("inf")}, "gravity"),
        ({"masss": 1.0}, "masss"),
        ({"home": [0.0, 0.0, 8.9]}, "home"),
        ({"towers": np.zeros((6, 3))}, "platform_points"),
    ],
)
def test_fast_model_rejects_bad_overrides(overrides, field):
    with pytest.raises(ValueError) as info:
        fc.fast_model(**overrides)
    assert field in str(info.value)


# ---------------------------------------------------------------------------
# Independent IK and FK
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("q", POSES, ids=POSE_IDS)
def test_line_ik_matches_numpy(robot, q):
    t, chord, l0 = line_statics(q)
    _, _, span, height, _ = cable_geometry(q)
    ik = robot.ik(q, "line")
    np.testing.assert_allclose(ik.lengths, l0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ik.tension, t, rtol=1e-10)
    np.testing.assert_allclose(ik.H, t * span / chord, rtol=1e-10)
    np.testing.assert_allclose(ik.V_A, t * height / chord, rtol=1e-10)
    np.testing.assert_allclose(ik.chord, chord, rtol=1e-14)
    np.testing.assert_allclose(ik.span, span, rtol=1e-14)
    np.testing.assert_allclose(ik.height, height, rtol=1e-14)


@pytest.mark.parametrize("q", POSES, ids=POSE_IDS)
def test_catenary_ik_matches_scipy(robot, q):
    l0, hh, va = scipy_catenary_ik(q)
    ik = robot.ik(q, "catenary")
    assert ik.status == 0
    np.testing.assert_allclose(ik.lengths, l0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ik.H, hh, rtol=1e-7)
    np.testing.assert_allclose(ik.V_A, va, rtol=1e-7, atol=1e-7 * np.abs(hh).max())
    # The catenary needs longer cables than the line (sag) at the same pose.
    assert np.all(l0 > line_statics(q)[2])


@pytest.mark.parametrize("q", POSES, ids=POSE_IDS)
def test_catenary_fk_matches_scipy(robot, q, rng):
    l0, _, _ = scipy_catenary_ik(q)
    # The IK's own lengths, and lengths off by up to 5 mm (a pose that is not q).
    for lengths in (l0, l0 + rng.uniform(-5e-3, 5e-3, 6)):
        pose, hh, va = scipy_catenary_fk(lengths, q)
        fk = robot.fk(lengths, "catenary")
        assert fk.converged
        np.testing.assert_allclose(fk.poses[:3], pose[:3], rtol=0, atol=1e-9)
        np.testing.assert_allclose(fk.poses[3:], pose[3:], rtol=0, atol=1e-9)
        np.testing.assert_allclose(fk.H, hh, rtol=1e-7)
        np.testing.assert_allclose(fk.V_A, va, rtol=1e-7, atol=1e-7 * np.abs(hh).max())
    np.testing.assert_allclose(scipy_catenary_fk(l0, q)[0], q, atol=1e-10)


@pytest.mark.parametrize("q", POSES, ids=POSE_IDS)
def test_line_fk_matches_scipy(robot, q, rng):
    lengths = line_statics(q)[2] + rng.uniform(-2e-3, 2e-3, 6)
    pose = scipy_line_fk(lengths, q)
    fk = robot.fk(lengths, "line", guess=q)
    np.testing.assert_allclose(fk.poses, pose, rtol=0, atol=1e-9)


def test_centre_pose_symmetry(robot):
    mg = MASS * G
    ik = robot.ik(CENTRE, "catenary")
    np.testing.assert_allclose(ik.V_A, mg / 6, rtol=1e-12)
    np.testing.assert_allclose(ik.H, ik.H[0], rtol=1e-12)
    np.testing.assert_allclose(ik.lengths, ik.lengths[0], rtol=1e-13)
    line = robot.ik(CENTRE, "line")
    np.testing.assert_allclose(line.V_A, mg / 6, rtol=1e-12)
    np.testing.assert_allclose(line.tension, line.tension[0], rtol=1e-12)
    print(
        f"centre: catenary H = {ik.H[0]:.6f} N, l0 = {ik.lengths[0]:.9f} m; "
        f"line T = {line.tension[0]:.6f} N, l0 = {line.lengths[0]:.9f} m"
    )


def test_weightless_cables_tend_to_line():
    light = fc.fast_model(cable_density=1e-9)
    for q in POSES:
        cat, lin = light.ik(q, "catenary"), light.ik(q, "line")
        np.testing.assert_allclose(cat.lengths, lin.lengths, rtol=0, atol=1e-9)
        np.testing.assert_allclose(cat.H, lin.H, rtol=1e-6)
        np.testing.assert_allclose(cat.V_A, lin.V_A, rtol=1e-6, atol=1e-6)
        fk_cat = light.fk(lin.lengths, "catenary", guess=q)
        fk_lin = light.fk(lin.lengths, "line", guess=q)
        np.testing.assert_allclose(fk_cat.poses, fk_lin.poses, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fk_lin.poses, q, rtol=0, atol=1e-10)


def test_line_model_error_at_centre(robot):
    """eps = FK_catenary(IK_line(q)) - q (eq. 28): the sag lifts the platform."""
    eps = robot.fk(robot.ik(CENTRE, "line").lengths, "catenary").poses - CENTRE
    print(f"line modeling error at the centre: eps = {eps} (eps_z = {eps[2] * 1e3:.4f} mm)")
    assert 0.01 < abs(eps[2]) < 0.10
    assert np.all(np.abs(eps[:2]) < 1e-9)
    assert np.all(np.abs(eps[3:]) < 1e-9)


# ---------------------------------------------------------------------------
# Round trips FK(IK(q)) = q
# ---------------------------------------------------------------------------
def _round_trip_report(robot, q, cable):
    ik = robot.ik(q, cable, on_error="mask")
    t0 = time.perf_counter()
    fk = robot.fk(ik.lengths[ik.ok], cable, on_error="mask")
    elapsed = time.perf_counter() - t0
    target = q[ik.ok]
    err = np.abs(fk.poses - target)
    pos_err = np.max(err[:, :3], axis=1)
    ang_err = np.max(err[:, 3:], axis=1)
    bad = ~fk.converged | ~(pos_err <= 1e-9) | ~(ang_err <= 1e-9)
    # Converged but wrong: the same rotation under other Euler angles (2 pi
    # shifts, or (alpha + pi, pi - beta, gamma + pi)), or another equilibrium.
    same_rotation = np.max(np.abs(rotation(fk.poses) - rotation(target)), axis=(1, 2)) <= 1e-9
    other_angles = fk.converged & (pos_err <= 1e-9) & (ang_err > 1e-9) & same_rotation
    info = {
        "ik_failed": int((~ik.ok).sum()),
        "fk_rows": len(target),
        "fk_not_converged": int((~fk.converged).sum()),
        "fk_status_counts": {int(c): int((fk.status == c).sum()) for c in np.unique(fk.status)},
        "fk_same_rotation_other_euler_angles": int(other_angles.sum()),
        "fk_other_equilibrium": int((fk.converged & bad & ~other_angles).sum()),
        "fk_bad": int(bad.sum()),
        "max_pos_err": float(np.nanmax(pos_err)),
        "max_ang_err": float(np.nanmax(ang_err)),
        "fk_seconds": round(elapsed, 3),
    }
    first_bad = target[bad][:1].tolist()
    return ik, fk, bad, info, first_bad


@pytest.mark.parametrize("cable", ["line", "catenary"])
def test_round_trip_default_workspace(robot, rng, cable):
    q = sample_workspace(rng, 10_000)
    ik, _, bad, info, first_bad = _round_trip_report(robot, q, cable)
    print(f"workspace round trip ({cable}): {info}")
    assert ik.ok.all(), f"IK failed inside the default workspace: {info}"
    assert not bad.any(), f"FK(IK(q)) != q: {info}; first bad q = {first_bad}"


@pytest.mark.parametrize("cable", ["line", "catenary"])
def test_round_trip_box(robot, rng, cable):
    q = sample_box(rng, 10_000)
    ik, _, bad, info, first_bad = _round_trip_report(robot, q, cable)
    # Only slack rows may fail in IK. The line model is slack exactly where its
    # tension (independent numpy) is non-positive. Sag tilts a catenary's pull
    # by up to about the cable's own weight, so the catenary's verdict may
    # differ from the line's only within that band of line tensions.
    assert set(np.unique(ik.status).tolist()) <= {0, 3}
    t_min = line_statics(q)[0].min(axis=1)
    slack = ~ik.ok
    info["ik_slack"] = int(slack.sum())
    info["slack_max_line_T"] = float(t_min[slack].max()) if slack.any() else None
    info["ok_min_line_T"] = float(t_min[ik.ok].min())
    print(f"box round trip ({cable}): {info}")
    if cable == "line":
        np.testing.assert_array_equal(slack, t_min <= 0)
    else:
        band = W * np.linalg.norm(TOWERS[:, None, :] - q[None, :, :3], axis=2).max()
        assert np.all(t_min[slack] < band)
        assert np.all(t_min[ik.ok] > -band)
    assert 0 < slack.sum() < 0.5 * len(q)
    assert not bad.any(), f"FK(IK(q)) != q: {info}; first bad q = {first_bad}"


@pytest.mark.parametrize("cable", ["line", "catenary"])
def test_round_trip_box_with_nearby_guess(robot, rng, cable):
    """The Newton core itself: FK from a start 1 mm / 1 mrad off the answer."""
    q = sample_box(rng, 10_000)
    ik = robot.ik(q, cable, on_error="mask")
    target = q[ik.ok]
    fk = robot.fk(ik.lengths[ik.ok], cable, guess=target + 1e-3, on_error="mask")
    assert fk.converged.all()
    np.testing.assert_allclose(fk.poses, target, rtol=0, atol=1e-9)


@pytest.mark.parametrize("cable", ["line", "catenary"])
def test_fk_default_start_on_circle_trajectory(robot, cable):
    """Every pose of the paper's circle trajectory, FK from the default start."""
    q = circle_trajectory()
    fk = robot.fk(robot.ik(q, cable).lengths, cable, on_error="mask")
    failed = np.flatnonzero(~fk.converged)
    print(f"circle ({cable}): {failed.size} of {len(q)} FK rows failed: {failed.tolist()}")
    assert failed.size == 0, f"first failing pose {q[failed[0]].tolist()}"
    np.testing.assert_allclose(fk.poses, q, rtol=0, atol=1e-9)


# Poses of the default workspace where FK from the default start failed (seed 1 draws).
HARD_WORKSPACE_POSES = [
    (
        "catenary",
        [
            1.6022885055038614,
            0.63104086894325384,
            8.625564560401676,
            0.033118944391874253,
            -0.083880322586260103,
            -0.0013899556856002658,
        ],
    ),
    (
        "line",
        [
            -0.16514587119859919,
            1.0338860651352881,
            9.268334569234117,
            0.054135496250910346,
            0.0086427947319405174,
            0.00023399959649541419,
        ],
    ),
    (
        "catenary",
        [
            1.595588879077142,
            1.2058590833780494,
            8.7,
            0.063285824233594842,
            -0.083489185754152428,
            -0.0026442576657497892,
        ],
    ),
]


@pytest.mark.parametrize(("cable", "q"), HARD_WORKSPACE_POSES)
def test_fk_default_start_known_workspace_poses(robot, cable, q):
    """Single poses inside the default workspace: FK(IK(q)) from the default start."""
    q = np.array(q)
    lengths = robot.ik(q, cable).lengths
    # The Newton core is fine from a nearby start...
    np.testing.assert_allclose(robot.fk(lengths, cable, guess=q + 1e-3).poses, q, atol=1e-9)
    # ...and so must be the default start.
    np.testing.assert_allclose(robot.fk(lengths, cable).poses, q, rtol=0, atol=1e-9)


def _catenary_verdict(robot, q):
    try:
        return robot.ik(q, "catenary")
    except fc.SlackCableError as exc:
        return exc


def test_catenary_slack_verdict_follows_the_catenary(robot):
    """The catenary IK's slack verdict must come from the catenary, not the line model.

    Start at a box pose where cable 2 (index 1) is nearly slack in the line
    model (line T = +0.04 N); the library's catenary IK solves it (H = 20.9 N,
    V_A = -113 N, l0 = 54 m on a 23 m chord: a deep loop). Move 2 mm on,
    continuing our own scipy catenary solution, to where the line tension is
    -11 N: the exact catenary changes continuously (every H still about 20 N
    or more; cable 2's l0 grows to 58.8 m). Whatever the library decides about
    such deep loops, its verdict must be the same at both poses (solved at
    both, matching scipy; or slack at both).
    """
    q_ok = np.array([2.688461, -2.98976, 8.828658, 0.093813, 0.017777, 0.048013])
    t_ok = line_statics(q_ok)[0]
    assert 0 < t_ok[1] < 0.1
    l0_ok, hh_ok, va_ok = scipy_catenary_ik(q_ok)  # seeded from the line model
    x = np.concatenate([hh_ok, va_ok, l0_ok])
    # Direction that lowers cable 2's line tension.
    grad = np.array([(line_statics(q_ok + 1e-7 * e)[0][1] - t_ok[1]) / 1e-7 for e in np.eye(6)])
    step = -grad / np.linalg.norm(grad)
    for s in np.linspace(2e-4, 2e-3, 10):
        q_bad = q_ok + s * step
        l0, hh, va = scipy_catenary_ik(q_bad, x)
        x = np.concatenate([hh, va, l0])
    assert line_statics(q_bad)[0][1] < -5.0
    assert hh.min() > 10.0 and hh_ok.min() > 10.0
    assert np.all(np.abs(hh - hh_ok) < 0.1 * hh_ok)  # the same branch, 2 mm away
    at_ok, at_bad = _catenary_verdict(robot, q_ok), _catenary_verdict(robot, q_bad)
    detail = (
        f"q_ok = {q_ok.tolist()} -> {at_ok!r}; q_bad = {q_bad.tolist()} -> {at_bad!r}; "
        f"exact catenary at q_bad: H = {hh.tolist()} N, V_A = {va.tolist()} N, l0 = {l0.tolist()} m"
    )
    assert isinstance(at_ok, fc.SlackCableError) == isinstance(at_bad, fc.SlackCableError), detail
    if not isinstance(at_ok, fc.SlackCableError):
        np.testing.assert_allclose(at_ok.lengths, l0_ok, atol=1e-9)
        np.testing.assert_allclose(at_bad.lengths, l0, atol=1e-9)


# ---------------------------------------------------------------------------
# Stiffness
# ---------------------------------------------------------------------------
def _fd_stiffness(robot, q, lengths, cable, h=1e-5):
    cols = [
        -(robot.wrench(q + h * e, lengths, cable) - robot.wrench(q - h * e, lengths, cable))
        / (2 * h)
        for e in np.eye(6)
    ]
    return np.column_stack(cols)


def _euler_rate_matrix(q):
    """omega = E [alpha', beta', gamma'] for R = Rz(gamma) Ry(beta) Rx(alpha)."""
    b, g = q[4], q[5]
    return np.column_stack(
        [
            [np.cos(g) * np.cos(b), np.sin(g) * np.cos(b), -np.sin(b)],
            [-np.sin(g), np.cos(g), 0.0],
            [0.0, 0.0, 1.0],
        ]
    )


@pytest.mark.parametrize("cable", ["catenary", "line"])
@pytest.mark.parametrize("q", POSES, ids=POSE_IDS)
def test_stiffness_matches_finite_differences(robot, q, cable):
    lengths = robot.ik(q, cable).lengths
    # q is an equilibrium of these lengths.
    assert np.abs(robot.wrench(q, lengths, cable)).max() < 1e-6 * robot.weight
    k = robot.stiffness(q, cable=cable)
    np.testing.assert_array_equal(k, robot.stiffness(q, cable, lengths=lengths))
    k_fd = _fd_stiffness(robot, q, lengths, cable)
    scale = np.abs(k).max()
    assert np.abs(k - k_fd).max() <= 1e-5 * scale
    big = np.abs(k) > 1e-3 * scale
    assert np.all(np.abs(k - k_fd)[big] <= 1e-5 * np.abs(k)[big])
    # Off equilibrium too (lengths 3 mm longer): K is still -dW/dq.
    longer = lengths + 3e-3
    k2 = robot.stiffness(q, cable, lengths=longer)
    k2_fd = _fd_stiffness(robot, q, longer, cable)
    assert np.abs(k2 - k2_fd).max() <= 1e-5 * np.abs(k2).max()


@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_stiffness_at_centre_symmetric_positive_definite(robot, cable):
    k = robot.stiffness(CENTRE, cable=cable)
    assert np.abs(k - k.T).max() <= 1e-10 * np.abs(k).max()
    eig = np.linalg.eigvalsh((k + k.T) / 2)
    print(f"centre stiffness eigenvalues ({cable}): {eig}")
    assert eig.min() > 0


@pytest.mark.parametrize("cable", ["catenary", "line"])
@pytest.mark.parametrize("q", POSES[1:], ids=POSE_IDS[1:])
def test_stiffness_is_a_hessian_at_equilibrium(robot, q, cable):
    """At an equilibrium the generalized stiffness T^T K (T maps q' to the twist) is
    the Hessian of the potential energy: symmetric, and positive definite if stable.
    K itself need not be symmetric when the Euler angles are not zero."""
    k = robot.stiffness(q, cable=cable)
    t = np.eye(6)
    t[3:, 3:] = _euler_rate_matrix(q)
    s = t.T @ k
    assert np.abs(s - s.T).max() <= 1e-9 * np.abs(s).max()
    assert np.linalg.eigvalsh((s + s.T) / 2).min() > 0


def _twist_pose(q, dx, dtheta):
    """The pose q moved by dx (m) and turned by the rotation vector dtheta (inertial frame)."""
    from scipy.spatial.transform import Rotation

    r = Rotation.from_euler("ZYX", [q[5], q[4], q[3]])
    gamma, beta, alpha = (Rotation.from_rotvec(dtheta) * r).as_euler("ZYX")
    return np.array([*(np.asarray(q[:3]) + dx), alpha, beta, gamma])


TILTED = [(q, name) for q, name in zip(POSES, POSE_IDS, strict=True) if np.any(q[3:] != 0)]


@pytest.mark.parametrize("cable", ["catenary", "line"])
@pytest.mark.parametrize("q", [q for q, _ in TILTED], ids=[name for _, name in TILTED])
def test_twist_stiffness_is_symmetric_and_the_wrench_rate_along_twists(robot, q, cable):
    """basis="twist": -dW/d(dx, dtheta), by central differences of the wrench
    along translations and small rotations (scipy's rotations, not ours), and
    symmetric at an equilibrium where the Euler-angle K is not."""
    lengths = robot.ik(q, cable).lengths
    k = robot.stiffness(q, cable, lengths=lengths, basis="twist")
    h = 1e-6
    cols = []
    for e in np.eye(6):
        dx, dth = e[:3] * h, e[3:] * h
        plus, minus = _twist_pose(q, dx, dth), _twist_pose(q, -dx, -dth)
        cols.append(
            -(robot.wrench(plus, lengths, cable) - robot.wrench(minus, lengths, cable)) / (2 * h)
        )
    k_fd = np.column_stack(cols)
    scale = np.abs(k).max()
    assert np.abs(k - k_fd).max() <= 1e-5 * scale
    assert np.abs(k - k.T).max() <= 1e-9 * scale
    euler = robot.stiffness(q, cable, lengths=lengths)
    assert np.abs(euler - euler.T).max() > 1e-6 * scale  # the Euler basis is not
    # translations are the same coordinates in both bases
    np.testing.assert_array_equal(k[:, :3], euler[:, :3])
    with pytest.raises(ValueError, match="basis"):
        robot.stiffness(q, cable, basis="quaternion")


def test_twist_stiffness_is_defined_where_the_euler_angles_are_not(robot):
    """Pitched a quarter turn (beta = pi/2, where the Euler angles' rate
    matrix is singular), basis="twist" is the same smooth function of the
    orientation as on either side of it (off any equilibrium: each cable
    0.1 % longer than its chord). K_euler E^-1, with E singular there, would
    be 13% off."""
    from scipy.spatial.transform import Rotation

    q = np.array([0.4, -0.3, 8.9, 0.2, np.pi / 2, -0.1])
    turned = Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).apply(np.array(robot.attachments))
    lengths = 1.001 * np.linalg.norm(robot.anchors - (q[:3] + turned), axis=1)
    pitch = np.array([0, 0, 0, 0, 1e-6, 0])
    k, above, below = (
        robot.stiffness(p, lengths=lengths, basis="twist") for p in (q, q + pitch, q - pitch)
    )
    scale = np.abs(k).max()
    assert np.abs(above - below).max() > 1e-7 * scale  # it does turn with the pitch
    assert np.abs(k - (above + below) / 2).max() < 1e-9 * scale


def test_stiffness_batch(robot):
    q = np.array(POSES)
    k = robot.stiffness(q)
    assert k.shape == (len(POSES), 6, 6)
    for i, p in enumerate(POSES):
        np.testing.assert_array_equal(k[i], robot.stiffness(p))
    w = robot.wrench(q, robot.ik(q).lengths)
    assert w.shape == (len(POSES), 6)


@pytest.mark.parametrize("name", ["fast-40m", "cogiro"])
def test_single_pose_stiffness_is_its_batch_of_one(name):
    # One pose (the model's own scratch state, no batch) gives the batch's
    # bits, with or without lengths, in both bases, and its errors as row 0.
    robot = fc.load_model(name)
    q = np.array(
        [0.2, -0.1, 8.9, 0.01, -0.02, 0.03]
        if name == "fast-40m"
        else [0.5, -0.3, 2.2, 0.02, -0.01, 0.03]
    )
    for cable in ("catenary", "line"):
        lengths = robot.ik(q, cable).lengths
        for basis in ("euler", "twist"):
            batch = robot.stiffness(q[None], cable, lengths=lengths[None], basis=basis)[0]
            np.testing.assert_array_equal(
                robot.stiffness(q, cable, lengths=lengths, basis=basis), batch
            )
            np.testing.assert_array_equal(robot.stiffness(q, cable, basis=basis), batch)
    with pytest.raises(ValueError, match="lengths") as err:
        robot.stiffness(q, lengths=np.full(robot.n_cables, -1.0))
    assert err.value.row == 0


# ---------------------------------------------------------------------------
# Batches, threads, trajectories
# ---------------------------------------------------------------------------
def _fields_equal(a, b, names):
    return all(np.array_equal(getattr(a, n), getattr(b, n), equal_nan=True) for n in names)


@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_batches_equal_single_calls_bit_for_bit(robot, rng, cable):
    q = sample_workspace(rng, 200)
    ik = robot.ik(q, cable)
    assert ik.lengths.shape == (200, 6)
    names = ("lengths", "H", "V_A", "span", "height", "chord", "iterations", "status")
    for i in range(len(q)):
        one = robot.ik(q[i], cable)
        assert one.lengths.shape == (6,)
        row = fc.IkResult(*(getattr(ik, n)[i] for n in fc.IkResult.__dataclass_fields__))
        assert _fields_equal(row, one, names), f"IK row {i} differs"
    fk = robot.fk(ik.lengths, cable, on_error="mask")
    guess = q + 1e-3
    fk_g = robot.fk(ik.lengths, cable, guess=guess)
    names = ("poses", "H", "V_A", "iterations", "status")
    for i in range(len(q)):
        one = robot.fk(ik.lengths[i], cable, on_error="mask")
        row = fc.FkResult(*(getattr(fk, n)[i] for n in fc.FkResult.__dataclass_fields__))
        assert _fields_equal(row, one, names), f"FK row {i} differs"
        one_g = robot.fk(ik.lengths[i], cable, guess=guess[i])
        row_g = fc.FkResult(*(getattr(fk_g, n)[i] for n in fc.FkResult.__dataclass_fields__))
        assert _fields_equal(row_g, one_g, names), f"FK row {i} (with guess) differs"


_THREAD_SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    import fastcable as fc
    q = np.load(sys.argv[1])
    robot = fc.fast_model()
    out = {}
    for cable in ("catenary", "line"):
        ik = robot.ik(q, cable, on_error="mask")
        fk = robot.fk(ik.lengths, cable, on_error="mask")
        fk_g = robot.fk(ik.lengths, cable, guess=q + 1e-3, on_error="mask")
        out.update({
            cable + "_lengths": ik.lengths, cable + "_H": ik.H, cable + "_V_A": ik.V_A,
            cable + "_fk": fk.poses, cable + "_fk_H": fk.H, cable + "_fk_it": fk.iterations,
            cable + "_fkg": fk_g.poses, cable + "_fkg_V_A": fk_g.V_A,
            cable + "_K": robot.stiffness(q[:50], cable, lengths=ik.lengths[:50]),
        })
    np.savez(sys.argv[2], **out)
    """
)


def test_results_independent_of_thread_count(tmp_path, rng):
    q = np.concatenate([sample_workspace(rng, 3000), sample_box(rng, 1000)])
    q_path = tmp_path / "q.npy"
    np.save(q_path, q)
    script = tmp_path / "run.py"
    script.write_text(_THREAD_SCRIPT)
    results = {}
    for threads in ("1", "3", None):
        env = dict(__import__("os").environ)
        env.pop("RAYON_NUM_THREADS", None)
        if threads is not None:
            env["RAYON_NUM_THREADS"] = threads
        out = tmp_path / f"out_{threads}.npz"
        subprocess.run([sys.executable, str(script), str(q_path), str(out)], env=env, check=True)
        results[threads] = np.load(out)
    base = results["1"]
    for threads in ("3", None):
        for key in base.files:
            assert np.array_equal(base[key], results[threads][key], equal_nan=True), (
                f"{key} differs between RAYON_NUM_THREADS=1 and {threads}"
            )


@pytest.mark.parametrize(
    ("cable", "trajectory"),
    [("catenary", "arc"), ("catenary", "line"), ("line", "line")],
)
def test_fk_sequence_along_trajectory(robot, cable, trajectory):
    q = arc_trajectory() if trajectory == "arc" else line_trajectory()
    lengths = robot.ik(q, cable).lengths
    independent = robot.fk(lengths, cable)
    seq = robot.fk(lengths, cable, sequence=True)
    assert seq.converged.all()
    np.testing.assert_allclose(seq.poses, independent.poses, rtol=0, atol=1e-10)
    np.testing.assert_allclose(seq.poses, q, rtol=0, atol=1e-9)
    print(
        f"{trajectory} trajectory ({cable}, {len(q)} rows): iterations "
        f"independent {int(independent.iterations.sum())}, sequence {int(seq.iterations.sum())}"
    )
    assert seq.iterations.sum() < independent.iterations.sum()
    # A sequence seeded with the first pose.
    seq_g = robot.fk(lengths, cable, guess=q[0], sequence=True)
    np.testing.assert_allclose(seq_g.poses, q, rtol=0, atol=1e-9)


# ---------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_invalid_poses_raise_value_error(robot, cable):
    for bad in ([0, 0, np.nan, 0, 0, 0], [0, 0, 8.4, np.inf, 0, 0]):
        with pytest.raises(ValueError, match="poses") as info:
            robot.ik(bad, cable)
        assert getattr(info.value, "argument", "poses") == "poses"
    with pytest.raises(ValueError, match="poses") as info:
        robot.ik([CENTRE, [0, 0, np.nan, 0, 0, 0]], cable)
    assert info.value.row == 1
    for shape in [(5,), (2, 7), (1, 6, 1), ()]:
        with pytest.raises(ValueError, match="poses"):
            robot.ik(np.zeros(shape) + 8.0, cable)
    with pytest.raises(ValueError, match="poses"):
        robot.ik("abc", cable)
    with pytest.raises(ValueError, match="poses"):
        robot.stiffness([0, 0, np.nan, 0, 0, 0], cable=cable)


@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_invalid_lengths_raise_value_error(robot, cable):
    good = robot.ik(CENTRE, cable).lengths
    for value in (np.nan, -good[0], 0.0, np.inf):
        lengths = good.copy()
        lengths[4] = value
        with pytest.raises(ValueError, match="lengths"):
            robot.fk(lengths, cable)
    for shape in [(5,), (3, 5), (2, 6, 1)]:
        with pytest.raises(ValueError, match="lengths"):
            robot.fk(np.full(shape, 21.8), cable)
    with pytest.raises(ValueError, match="lengths"):
        robot.wrench(CENTRE, [21.8, 21.8, 21.8], cable)


def test_invalid_guess_names_guess(robot):
    lengths = robot.ik(CENTRE).lengths
    with pytest.raises(ValueError, match="guess"):
        robot.fk(lengths, guess=np.zeros(5))
    with pytest.raises(ValueError, match="guess"):
        robot.fk(lengths, guess=[0, 0, np.nan, 0, 0, 0])


def test_invalid_cable_and_on_error(robot):
    lengths = robot.ik(CENTRE).lengths
    for call in (
        lambda: robot.ik(CENTRE, "foo"),
        lambda: robot.fk(lengths, "foo"),
        lambda: robot.stiffness(CENTRE, cable="foo"),
        lambda: robot.wrench(CENTRE, lengths, "foo"),
    ):
        with pytest.raises(ValueError, match="cable"):
            call()
    with pytest.raises(ValueError, match="on_error"):
        robot.ik(CENTRE, on_error="ignore")
    with pytest.raises(ValueError, match="on_error"):
        robot.fk(lengths, on_error="ignore")


@pytest.mark.parametrize("cable", ["catenary", "line"])
@pytest.mark.parametrize(
    "q",
    [
        [15.0, 0.0, 8.4, 0.0, 0.0, 0.0],
        [0.0, 0.0, 19.0, 0.0, 0.0, 0.0],
        [0.0, 12.0, 9.0, 0.0, 0.0, 0.0],
    ],
    ids=["x=15", "above-towers", "y=12"],
)
def test_far_pose_raises_slack_cable_error(robot, q, cable):
    t = line_statics(np.array(q))[0]
    assert t.min() < -100.0  # independently: no taut set of cables holds it
    with pytest.raises(fc.SlackCableError) as info:
        robot.ik(q, cable)
    exc = info.value
    assert isinstance(exc, ValueError)
    assert 0 <= exc.cable < 6
    assert exc.tension <= 0
    # The cable it names is one the line model says is the most compressed (ties allowed).
    assert t[exc.cable] <= t.min() + 1e-9 * abs(t.min())
    # In a batch, .row says which row failed.
    with pytest.raises(fc.SlackCableError) as info:
        robot.ik([CENTRE, POSES[1], q], cable)
    assert info.value.row == 2


def test_high_pose_below_towers_is_fine(robot):
    """(0, 0, 17.5): 0.5 m under the tower tops, taut (about 15 kN) but not slack."""
    ik = robot.ik([0.0, 0.0, 17.5, 0.0, 0.0, 0.0])
    assert np.all(ik.H > 1e4)
    t = line_statics(np.array([0.0, 0.0, 17.5, 0, 0, 0]))[0]
    np.testing.assert_allclose(robot.ik([0, 0, 17.5, 0, 0, 0], "line").tension, t, rtol=1e-10)


@pytest.mark.parametrize("cable", ["catenary", "line"])
def test_mask_marks_bad_rows_and_keeps_good_ones(robot, cable):
    q = np.array(
        [CENTRE, [0, 0, np.nan, 0, 0, 0], [15.0, 0, 8.4, 0, 0, 0], POSES[1], POSES[3]], dtype=float
    )
    ik = robot.ik(q, cable, on_error="mask")
    np.testing.assert_array_equal(ik.ok, [True, False, False, True, True])
    assert ik.status[1] != 0 and ik.status[2] != 0
    assert fc.STATUS[int(ik.status[1])] == "invalid input"
    assert fc.STATUS[int(ik.status[2])] == "slack cable"
    for i in (1, 2):
        assert np.all(np.isnan(ik.lengths[i])) and np.all(np.isnan(ik.H[i]))
    for i in (0, 3, 4):
        one = robot.ik(q[i], cable)
        assert np.array_equal(ik.lengths[i], one.lengths)
        assert np.array_equal(ik.H[i], one.H)
    lengths = np.array([ik.lengths[0], -ik.lengths[3], ik.lengths[3], ik.lengths[4]])
    fk = robot.fk(lengths, cable, on_error="mask")
    np.testing.assert_array_equal(fk.converged, [True, False, True, True])
    assert fk.status[1] != 0
    assert np.all(np.isnan(fk.poses[1]))
    for i in (0, 2, 3):
        assert np.array_equal(fk.poses[i], robot.fk(lengths[i], cable).poses)
    with pytest.raises(ValueError, match="lengths") as info:
        robot.fk(lengths, cable)
    assert info.value.row == 1


def test_rust_and_python_fast_defaults_agree(robot):
    """The Rust core's `Manipulator::fast` (for Rust users and the benches) is
    the package's data/models/fast-40m.toml, embedded in the core: the same robot."""
    from fastcable import _core

    native = _core.Model.fast()
    np.testing.assert_allclose(native.anchors, robot.towers, rtol=0, atol=1e-12)
    np.testing.assert_allclose(native.attachments, robot.attachments, rtol=0, atol=1e-15)
    q = np.array([1.0, -0.5, 9.0, 0.01, -0.02, 0.005])
    a = native.ik(q[None], "catenary", tolerance=1e-12, max_iterations=60, raise_errors=True)
    b = robot.ik(q, "catenary")
    np.testing.assert_allclose(a["lengths"][0], b.lengths, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("name", "cable"),
    [
        ("fast-40m", "catenary"),
        ("fast-40m", "line"),
        ("fast-500m", "catenary"),
        ("cogiro", "catenary"),
        ("cogiro", "line"),
    ],
)
def test_fk_tolerance_is_the_pose_accuracy(name, cable):
    """FK's tolerance is the accuracy of the answer's pose (m, rad): every
    answer lies within it of a tight solve; a tighter one takes at least as
    many iterations at every pose, and the loosest strictly fewer overall."""
    robot = fc.load_model(name)
    rng = np.random.default_rng(5)
    n = 400
    q = np.tile(np.asarray(robot.home), (n, 1))
    q[:, :3] += rng.uniform(-2.0, 2.0, (n, 3))
    q[:, 3:] += rng.uniform(-0.04, 0.04, (n, 3))
    ik = robot.ik(q, cable, on_error="mask")
    lengths = ik.lengths[ik.status == 0]
    assert len(lengths) > 0.7 * n
    tight = robot.fk(lengths, cable, tolerance=1e-13)
    tolerances = [1e-2, 1e-4, 1e-6, 1e-9, 1e-11]
    runs = [robot.fk(lengths, cable, tolerance=tol) for tol in tolerances]
    for tol, run in zip(tolerances, runs, strict=True):
        error = np.abs(run.poses - tight.poses).max(axis=1)
        assert error.max() <= tol, (tol, error.max())
    for loose, tighter in itertools.pairwise(runs):
        assert np.all(tighter.iterations >= loose.iterations)
    assert runs[0].iterations.mean() < runs[-1].iterations.mean()


def test_loaded_lengths_hold_a_payload_as_a_heavier_platform() -> None:
    """A downward force of dm g at the platform's origin (its centre of
    mass) is a heavier platform: the loaded IK is the IK of that robot; no
    wrench is the plain IK; a bad row is named."""
    robot = fc.fast_model()
    q = np.array([[0.3, -0.2, 8.6, 0.01, -0.02, 0.0], [1.0, 0.5, 9.0, 0.0, 0.03, -0.01]])
    plain = robot.ik(q, "catenary").lengths
    np.testing.assert_array_equal(robot.loaded_lengths(q, np.zeros((2, 6))), plain)
    dm = 40.0
    payload = np.tile([0.0, 0.0, -dm * robot.gravity, 0.0, 0.0, 0.0], (2, 1))
    heavier = fc.fast_model(mass=robot.mass + dm).ik(q, "catenary").lengths
    loaded = robot.loaded_lengths(q, payload)
    np.testing.assert_allclose(loaded, heavier, rtol=0, atol=1e-9)
    assert np.all(loaded < plain)  # tauter cables: more stretch, less sag, shorter l0
    np.testing.assert_array_equal(robot.loaded_lengths(q[1], payload[1]), loaded[1])
    # a lift of twice the weight asks every cable to push
    lift = np.tile([0.0, 0.0, 2.0 * robot.weight, 0.0, 0.0, 0.0], (2, 1))
    lift[0] = 0.0
    with pytest.raises(fc.SlackCableError) as err:
        robot.loaded_lengths(q, lift)
    assert err.value.row == 1
    with pytest.raises(ValueError, match="wrenches"):
        robot.loaded_lengths(q, payload[:1])


@pytest.mark.parametrize("depth", [20, 100_000])
def test_values_nested_past_any_field_are_refused(depth: int) -> None:
    """A value nested deeper than any field of the schema (a list in a list
    ...) is a ValueError, not a stack overflow or a RecursionError."""
    cfg = fast_config()
    value: list = []
    for _ in range(depth):
        value = [value]
    cfg["platform"]["mass_kg"] = value
    with pytest.raises(ValueError, match="nested"):
        fc.Manipulator.from_dict(cfg)


def test_other_real_numbers_are_read_as_doubles() -> None:
    from fractions import Fraction

    cfg = fast_config()
    cfg["platform"]["mass_kg"] = Fraction(426, 2)
    assert fc.Manipulator.from_dict(cfg).mass == 213.0
