"""Robots of any number of cables: model files, tension limits, the distribution QP.

The line model's distribution is checked against the independent scipy
formulation of ``tests/reference.py`` (SLSQP, polished on its KKT system),
on the shipped 8-cable CoGiRo and on an 8-cable FAST of our own (the six
towers plus two at 90 and 270 degrees) with limits that bind.
"""

from __future__ import annotations

from pathlib import Path

import fastcable as fc
import numpy as np
import pytest
import reference as ref
from robots import heavy_ring

G = 9.81
SLACK = next(code for code, name in fc.STATUS.items() if name == "slack cable")
EA = 1.6e11 * np.pi * 0.008**2 / 4


def fast_plus_two(t_min: float = 0.0, t_max: float | None = None) -> dict:
    """FAST's six cables plus two towers at 90 and 270 deg, as [[cables]] tables."""
    robot = fc.fast_model()
    anchors = list(robot.towers)
    attachments = list(robot.attachments)
    for deg in (90.0, 270.0):
        a = np.deg2rad(deg)
        anchors.append(np.array([20 * np.cos(a), 20 * np.sin(a), 18.0]))
        attachments.append(np.array([0.5 * np.cos(a), 0.5 * np.sin(a), 0.0]))
    cable: dict = {"ea_n": EA, "density_kg_per_m": 0.5145, "tension_min_n": t_min}
    if t_max is not None:
        cable["tension_max_n"] = t_max
    return {
        "model": {"name": "fast-plus-two"},
        "platform": {"mass_kg": 213.0},
        "cable": cable,
        "environment": {"gravity_m_per_s2": G, "ground_z_m": 0.0},
        "solver": {"home_pose": [0.0, 0.0, 8.9, 0.0, 0.0, 0.0]},
        "cables": [
            {"anchor_m": b.tolist(), "attachment_m": a.tolist()}
            for b, a in zip(anchors, attachments, strict=True)
        ],
    }


def poses(rng: np.random.Generator, n: int, centre, radius: float, dz: float, tilt: float):
    """Random poses around ``centre`` (m, rad)."""
    q = np.tile(np.asarray(centre, dtype=float), (n, 1))
    q[:, :2] += rng.uniform(-radius, radius, (n, 2))
    q[:, 2] += rng.uniform(-dz, dz, n)
    q[:, 3:] += rng.uniform(-tilt, tilt, (n, 3))
    return q


def reference_line(robot: fc.Manipulator, q, distribution: str = "min_norm") -> dict:
    return ref.line_ik_distribution(
        robot.towers,
        robot.attachments,
        q,
        robot.mass,
        robot.gravity,
        robot.ea,
        robot.tension_min,
        robot.tension_max,
        distribution=distribution,
    )


def cogiro_fixed() -> fc.Manipulator:
    """CoGiRo with its cables fixed at the pulley entry points (the scipy
    references of the distribution know no pulleys)."""
    cfg, _ = fc.config.model_config("cogiro")
    del cfg["cable"]["pulley"]
    return fc.Manipulator.from_dict(cfg)


ROBOTS = {
    "cogiro": cogiro_fixed,
    # Unlimited, its min-norm tensions span about 190-1160 N over these
    # poses (line and catenary): both limits bind on some of them, and some
    # have no admissible distribution.
    "fast-plus-two": lambda: fc.Manipulator.from_dict(fast_plus_two(t_min=300.0, t_max=950.0)),
}
CENTRES = {"cogiro": (0.0, 0.0, 2.5, 0, 0, 0), "fast-plus-two": (0.0, 0.0, 8.9, 0, 0, 0)}
SPREAD = {"cogiro": (3.0, 1.0, 0.15), "fast-plus-two": (1.5, 0.4, 0.05)}


@pytest.mark.parametrize("name", list(ROBOTS))
@pytest.mark.parametrize("distribution", ["min_norm", "closest_to_mean"])
def test_line_distribution_matches_scipy(name: str, distribution: str) -> None:
    robot = ROBOTS[name]()
    rng = np.random.default_rng(7)
    q = poses(rng, 40, CENTRES[name], *SPREAD[name])
    ik = robot.ik(q, cable="line", distribution=distribution, on_error="mask")
    checked = active = 0
    for i in range(len(q)):
        try:
            want = reference_line(robot, q[i], distribution)
        except ValueError:
            assert ik.status[i] == SLACK, f"row {i}: feasible here, not in scipy"
            continue
        assert ik.status[i] == 0, f"row {i}: status {ik.status[i]}"
        np.testing.assert_allclose(ik.lengths[i], want["lengths"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(ik.tension[i], want["tension"], rtol=1e-9, atol=1e-6)
        np.testing.assert_array_equal(ik.active[i], want["active"])
        checked += 1
        active += int(np.any(want["active"] != 0))
    assert checked >= 15
    if name == "fast-plus-two":
        assert active >= 5, "the test must reach poses where limits bind"


@pytest.mark.parametrize("name", list(ROBOTS))
def test_line_fk_inverts_redundant_ik(name: str) -> None:
    """FK(IK(q)) = q for m = 8: the equilibrium of the lengths the QP chose."""
    robot = ROBOTS[name]()
    rng = np.random.default_rng(11)
    q = poses(rng, 300, CENTRES[name], *SPREAD[name])
    ik = robot.ik(q, cable="line", on_error="mask")
    ok = ik.status == 0
    assert ok.sum() > 100
    fk = robot.fk(ik.lengths[ok], cable="line", guess=q[ok])
    np.testing.assert_allclose(fk.poses, q[ok], rtol=0, atol=1e-9)
    np.testing.assert_allclose(fk.H * robot.n_cables, ik.H[ok] * robot.n_cables, rtol=1e-6)


def test_distribution_holds_the_platform_within_limits() -> None:
    robot = ROBOTS["fast-plus-two"]()
    q = poses(np.random.default_rng(3), 200, CENTRES["fast-plus-two"], *SPREAD["fast-plus-two"])
    ik = robot.ik(q, cable="line", on_error="mask")
    bound = (ik.status == 0) & np.any(ik.active != 0, axis=1)
    assert bound.sum() >= 10
    t = ik.tension[bound]
    assert np.all(t >= robot.tension_min - 1e-9) and np.all(t <= robot.tension_max + 1e-9)
    at_limit = np.where(ik.active[bound] > 0, robot.tension_max, robot.tension_min)
    sel = ik.active[bound] != 0
    np.testing.assert_allclose(t[sel], at_limit[sel], rtol=1e-12)
    # Those lengths hold the platform exactly there.
    fk = robot.fk(ik.lengths[bound], cable="line", guess=q[bound])
    np.testing.assert_allclose(fk.poses, q[bound], atol=1e-9)


def test_no_admissible_distribution_names_a_cable() -> None:
    robot = fc.Manipulator.from_dict(fast_plus_two(t_min=50.0, t_max=300.0))
    q = np.array([0.0, 0.0, 8.9, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        reference_line(robot, q)
    with pytest.raises(fc.SlackCableError) as info:
        robot.ik(q, cable="line")
    assert 0 <= info.value.cable < 8
    masked = robot.ik(np.stack([q, q]), cable="line", on_error="mask")
    assert np.all(masked.status == SLACK) and np.all(np.isnan(masked.lengths))


def test_six_cables_check_their_limits() -> None:
    """m = 6: the one distribution either fits the limits or the pose is refused."""
    ok = fc.fast_model()
    q = np.array([0.0, 0.0, 8.4, 0.0, 0.0, 0.0])
    t = ok.ik(q, cable="line").tension
    cfg = fc.config.fast_config()
    cfg["cable"]["tension_max_n"] = float(t.max()) * 0.99
    with pytest.raises(fc.SlackCableError):
        fc.Manipulator.from_dict(cfg).ik(q, cable="line")
    cfg["cable"]["tension_max_n"] = float(t.max()) * 1.01
    np.testing.assert_array_equal(
        fc.Manipulator.from_dict(cfg).ik(q, cable="line").lengths, ok.ik(q, cable="line").lengths
    )


def reference_catenary(robot: fc.Manipulator, q, distribution: str) -> dict:
    return ref.catenary_ik_distribution(
        robot.towers,
        robot.attachments,
        q,
        robot.mass,
        robot.gravity,
        robot.ea,
        robot.w,
        robot.tension_min,
        robot.tension_max,
        distribution=distribution,
    )


@pytest.mark.parametrize("name", list(ROBOTS))
@pytest.mark.parametrize("distribution", ["min_norm", "closest_to_mean"])
def test_catenary_distribution_matches_scipy(name: str, distribution: str) -> None:
    """The KKT point of the distribution on Irvine's equations: lengths to 1e-8 m."""
    robot = ROBOTS[name]()
    q = poses(np.random.default_rng(5), 24, CENTRES[name], *SPREAD[name])
    ik = robot.ik(q, cable="catenary", distribution=distribution, on_error="mask")
    checked = active = 0
    for i in range(len(q)):
        try:
            want = reference_catenary(robot, q[i], distribution)
        except ValueError:
            assert ik.status[i] == SLACK, f"row {i}: feasible here, not in scipy"
            continue
        assert ik.status[i] == 0, f"row {i}: status {ik.status[i]}"
        np.testing.assert_allclose(ik.lengths[i], want["lengths"], rtol=0, atol=1e-8)
        np.testing.assert_allclose(ik.H[i], want["H"], rtol=1e-7)
        np.testing.assert_array_equal(ik.active[i], want["active"])
        checked += 1
        active += int(np.any(want["active"] != 0))
    assert checked >= 6
    if name == "fast-plus-two" or distribution == "closest_to_mean":
        assert active >= 2, "the test must reach poses where limits bind"


@pytest.mark.parametrize("cable", ["line", "catenary"])
def test_fk_from_the_default_start_finds_the_pose(cable: str) -> None:
    """FK(IK(q)) = q for CoGiRo with no guess: the least-squares line seed
    keeps FK on the pose's equilibrium, 3 m off-centre and 8.6 deg tilted."""
    robot = fc.load_model("cogiro")  # with its pulleys
    q = poses(np.random.default_rng(2), 1000, CENTRES["cogiro"], 3.0, 1.0, 0.15)
    ik = robot.ik(q, cable=cable)
    fk = robot.fk(ik.lengths, cable=cable)
    np.testing.assert_allclose(fk.poses, q, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_catenary_fk_inverts_redundant_ik(name: str) -> None:
    """FK(IK(q)) = q for m = 8 with sag, from the default start and from a guess."""
    robot = ROBOTS[name]()
    q = poses(np.random.default_rng(13), 300, CENTRES[name], *SPREAD[name])
    ik = robot.ik(q, cable="catenary", on_error="mask")
    ok = ik.status == 0
    assert ok.sum() > 50
    fk = robot.fk(ik.lengths[ok], cable="catenary", guess=q[ok])
    np.testing.assert_allclose(fk.poses[:, :3], q[ok, :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(fk.poses[:, 3:], q[ok, 3:], rtol=0, atol=1e-9)
    np.testing.assert_allclose(fk.H, ik.H[ok], rtol=1e-7)


def test_catenary_fk_of_eight_cables_is_an_equilibrium() -> None:
    """FK for m = 8 with sag: the net wrench at the answer vanishes."""
    robot = fc.load_model("cogiro")  # with its pulleys
    q = np.array([0.3, -0.2, 2.4, 0.01, 0.0, -0.02])
    lengths = robot.ik(q, cable="line").lengths
    fk = robot.fk(lengths, cable="catenary", guess=q)
    w = robot.wrench(fk.poses, lengths, cable="catenary")
    assert np.abs(w[:3]).max() < 1e-8 * robot.weight
    # Sag lowers the platform a little below the line model's pose.
    assert 0 < q[2] - fk.poses[2] < 0.05


def test_model_files_and_names() -> None:
    # every shipped model is a file of data/models, FAST 40 m among them
    files = sorted(p.stem for p in (Path(fc.__file__).parent / "data" / "models").glob("*.toml"))
    assert fc.models() == files and {"fast-40m", "fast-500m", "cogiro"} <= set(files)
    assert not list((Path(fc.__file__).parent / "data").glob("*.toml"))
    np.testing.assert_array_equal(fc.load_model("fast-40m").towers, fc.fast_model().towers)
    cogiro = fc.load_model("cogiro")
    assert cogiro.n_cables == 8 and cogiro.attachments.shape == (8, 3)
    np.testing.assert_allclose(cogiro.tension_min, 100.0)
    np.testing.assert_allclose(cogiro.tension_max, 5000.0)
    with pytest.raises(ValueError, match="cogiro"):
        fc.load_model("no-such-robot")


def test_per_cable_keys_override_the_defaults() -> None:
    cfg = fast_plus_two()
    cfg["cables"][7]["ea_n"] = 2 * EA
    cfg["cables"][3]["tension_max_n"] = 900.0
    robot = fc.Manipulator.from_dict(cfg)
    assert robot.ea[7] == 2 * EA and robot.ea[0] == EA
    assert robot.tension_max[3] == 900.0 and np.isinf(robot.tension_max[0])


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda c: c["cables"][2].update(pulley={"radius": 0.1}), "cables[2].pulley"),
        (lambda c: c["cables"][2].update(pulley={"radius_m": -0.1}), "cables[2].pulley.radius_m"),
        (lambda c: c["cables"][1].update(ea_n=1e6, diameter_m=0.008), "cables[1].ea_n"),
        (lambda c: c["cables"][1].update(diameter_m=0.008), "youngs_modulus_pa"),
        (lambda c: c["cables"][0].pop("anchor_m"), "cables[0].anchor_m"),
        (lambda c: c["cables"][4].update(anchor_m=[1.0, 2.0]), "cables[4].anchor_m"),
        (
            lambda c: c["cables"][5].update(anchor_m=c["cables"][0]["anchor_m"]),
            "cables[5].anchor_m",
        ),
        (lambda c: c["cables"][6].update(colour="red"), "cables[6].colour"),
        (lambda c: c["cable"].update(tension_max_n=10.0), "tension_max_n"),
        (lambda c: c.update(cables=c["cables"][:5]), "cables"),
    ],
)
def test_bad_cable_tables_name_the_field(edit, field: str) -> None:
    cfg = fast_plus_two(t_min=50.0)
    edit(cfg)
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        fc.Manipulator.from_dict(cfg)


def test_the_guide_model_file_example_loads() -> None:
    """The guide's model file, completed with CoGiRo's other seven cables, is a valid model."""
    import re
    import tomllib
    from pathlib import Path

    guide = (Path(__file__).parents[1] / "docs" / "guide" / "models.md").read_text()
    block = re.search(r"```toml\n(.*?)```", guide, re.S)
    assert block is not None
    example = tomllib.loads(block.group(1))
    cogiro, _ = fc.config.model_config("cogiro")
    example["cables"] = example["cables"][:1] + cogiro["cables"][1:]
    robot = fc.Manipulator.from_dict(example)
    assert robot.n_cables == 8 and robot.tension_max[0] == 4000.0 and robot.pulley_radius[0] == 0.05


def test_catenary_ik_answers_where_its_linearised_steps_said_slack() -> None:
    # Near the edge of a heavy 8-cable ring's workspace (poses of
    # benches/answer_sweep.py, margins of 1.1 to 1.5 N), the SQP's
    # linearised steps found no admissible distribution and IK refused the
    # pose as slack, while the margin's distribution is admissible. IK
    # answers there, SciPy's distribution.
    robot = heavy_ring(8, 0.3, 0.0, 213.0)
    q = np.array(
        [
            [
                1.7354852895160577,
                0.34101294032394147,
                7.334720375948161,
                0.0054923659120623,
                0.022929017286818523,
                -0.0038899256326417886,
            ],
            [
                -0.4237758402314249,
                -2.1793962910937217,
                9.982102435973863,
                -0.037235747708754145,
                -0.02496946413325342,
                -0.04369078071566517,
            ],
            [
                1.702888225297767,
                -0.6959892815538746,
                6.639919197090616,
                0.015345303931084145,
                0.02041899764095785,
                -0.010594174786404321,
            ],
        ]
    )
    assert np.all(robot.wrench_feasible(q, "catenary").margin > 1.0)
    ik = robot.ik(q, cable="catenary")
    for i, p in enumerate(q):
        want = reference_catenary(robot, p, "min_norm")
        np.testing.assert_allclose(ik.lengths[i], want["lengths"], rtol=0, atol=1e-8)


def test_catenary_ik_takes_shorter_steps_near_the_edge() -> None:
    # A heavy 12-cable ring, margins of 0.6 and 1.2 N (poses of
    # benches/answer_sweep.py): the SQP restarted from the margin's
    # admissible distribution left it with full steps, and its next
    # linearised limits admitted nothing. Shorter steps reach SciPy's
    # distribution.
    robot = heavy_ring(12, 0.15, 0.1, 320.0)
    q = np.array(
        [
            [
                1.705306178799536,
                -1.1754071643975783,
                7.376015828621136,
                0.03335443175795461,
                -0.01252840887972362,
                0.01616968506376773,
            ],
            [
                -1.0971950496110916,
                -0.9150778580725796,
                7.0388184849091315,
                0.01235536233830044,
                -0.01972614588442057,
                0.02931585558694132,
            ],
        ]
    )
    assert np.all(robot.wrench_feasible(q, "catenary").margin > 0.5)
    ik = robot.ik(q, cable="catenary")
    for i, p in enumerate(q):
        want = reference_catenary(robot, p, "min_norm")
        np.testing.assert_allclose(ik.lengths[i], want["lengths"], rtol=0, atol=1e-8)
