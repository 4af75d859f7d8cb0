"""CASPR's model files read into fastcable, and model files written back.

The XML files in tests/data/caspr are CASPR's own (see its README.md). The
shipped CoGiRo and full-scale FAST models cite CASPR's files as sources, so
the import must reproduce them wherever both define a quantity.
"""

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import fastcable as fc
import numpy as np
import pytest
from fastcable import caspr

DATA = Path(__file__).parent / "data" / "caspr"
COGIRO = (DATA / "CoGiRo_bodies.xml", DATA / "CoGiRo_cables.xml")
IPANEMA = (DATA / "IPAnema_2_bodies.xml", DATA / "IPAnema_2_cables.xml")
FAST = (DATA / "FAST_bodies.xml", DATA / "FAST_cables.xml")

# CoGiRo_bodies.xml's centre of mass in the joint frame (m).
COGIRO_COM = np.array([-0.034, -0.013, 0.264])
# Test values for IPAnema 2's cables (CASPR's ideal cables have none): a
# light synthetic fibre rope, assumed.
IPANEMA_CABLE = {"ea_n": 1.0e5, "weight_n_per_m": 0.01}


def shipped_cable(name: str) -> dict[str, object]:
    """A shipped model's [cable] table without the limits CASPR's file gives."""
    cable = fc.load_model(name).config["cable"]
    del cable["tension_min_n"], cable["tension_max_n"]
    return cable


def rotation_caspr(a: float, b: float, g: float) -> np.ndarray:
    """CASPR's SPATIAL_EULER_XYZ rotation, Rx(a) Ry(b) Rz(g)."""
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
    return rx @ ry @ rz


@pytest.fixture(scope="module")
def cogiro_caspr() -> fc.Manipulator:
    """CASPR's CoGiRo with the shipped model's cables, products read as CAD's."""
    return fc.Manipulator.from_caspr(*COGIRO, cable=shipped_cable("cogiro"), inertia_products="cad")


# --- CoGiRo: CASPR's files against the shipped model ------------------------


def test_cogiro_geometry_mass_limits_equal_shipped(cogiro_caspr: fc.Manipulator) -> None:
    shipped = fc.load_model("cogiro")
    # Both files print 4 decimals (m); the import subtracts the centre of
    # mass in decimal, so the doubles are the same, not merely close.
    np.testing.assert_array_equal(cogiro_caspr.anchors, shipped.anchors)
    np.testing.assert_array_equal(cogiro_caspr.attachments, shipped.attachments)
    assert cogiro_caspr.mass == shipped.mass == 91.058
    np.testing.assert_array_equal(cogiro_caspr.tension_min, np.full(8, 100.0))
    np.testing.assert_array_equal(cogiro_caspr.tension_max, np.full(8, 5000.0))
    np.testing.assert_array_equal(cogiro_caspr.tension_min, shipped.tension_min)
    np.testing.assert_array_equal(cogiro_caspr.tension_max, shipped.tension_max)
    assert cogiro_caspr.gravity == shipped.gravity
    # The attachments are the joint-frame points of CoGiRo_cables.xml minus
    # the centre of mass: cable 1's (0.5032, -0.4928, 0.0).
    np.testing.assert_allclose(cogiro_caspr.attachments[0], [0.5032, -0.4928, 0.0] - COGIRO_COM)


def test_cogiro_inertia(cogiro_caspr: fc.Manipulator) -> None:
    shipped = fc.load_model("cogiro")
    assert shipped.inertia is not None and cogiro_caspr.inertia is not None
    # Read as CAD products of inertia (as the robot's description [D]
    # prints them), CASPR's numbers are the shipped tensor exactly.
    np.testing.assert_array_equal(cogiro_caspr.inertia, shipped.inertia)
    # Read as CASPR reads them (the tensor's entries), the diagonal agrees
    # and every product has the other sign.
    tensor = fc.Manipulator.from_caspr(*COGIRO, cable=shipped_cable("cogiro")).inertia
    assert tensor is not None
    np.testing.assert_array_equal(np.diag(tensor), [36.598, 35.982, 25.439])
    off = ~np.eye(3, dtype=bool)
    np.testing.assert_array_equal(tensor[off], -shipped.inertia[off])
    assert tensor[0, 1] == -0.453 and tensor[0, 2] == 3.012 and tensor[1, 2] == -1.539


def test_cogiro_what_only_one_side_defines(cogiro_caspr: fc.Manipulator) -> None:
    shipped = fc.load_model("cogiro")
    # CASPR starts at q_initial, the joint point at z = 2.0 m: the centre of
    # mass 0.264 m above it. The shipped file's home is its own choice.
    np.testing.assert_array_equal(cogiro_caspr.home, [-0.034, -0.013, 2.264, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(shipped.home, [0.0, 0.0, 2.5, 0.0, 0.0, 0.0])
    # CASPR has no ground; the shipped model's base frame is on the floor.
    assert cogiro_caspr.ground == -math.inf and shipped.ground == 0.0


@pytest.mark.parametrize("cable", ["line", "catenary"])
def test_cogiro_ik_equals_shipped(cogiro_caspr: fc.Manipulator, cable: str) -> None:
    shipped = fc.load_model("cogiro")
    poses = np.array(
        [
            shipped.home,
            cogiro_caspr.home,
            [1.5, -1.0, 2.0, 0.05, -0.03, 0.2],
            [-2.0, 1.5, 3.0, -0.04, 0.06, -0.1],
        ]
    )
    a = cogiro_caspr.ik(poses, cable=cable)
    b = shipped.ik(poses, cable=cable)
    assert np.all(a.ok)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(a.tension, b.tension)


# --- Poses: CASPR's joint coordinates and fastcable's -------------------------


def test_zero_rotation_is_a_shift_by_the_centre_of_mass() -> None:
    q = np.array([0.7, -1.2, 2.5, 0.0, 0.0, 0.0])
    pose = caspr.pose_from_caspr(COGIRO[0], q)
    np.testing.assert_allclose(pose[:3], q[:3] + COGIRO_COM, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(pose[3:], 0.0)


QS = np.array(
    [
        [0.5, -0.3, 2.0, 0.3, 0.0, 0.0],
        [0.0, 0.0, 2.0, 0.0, 0.25, 0.0],
        [-1.0, 0.8, 2.5, 0.2, -0.3, 0.7],
        [2.0, 1.0, 3.0, -0.5, 0.4, -2.5],
    ]
)


def test_poses_place_the_platform_where_caspr_does(cogiro_caspr: fc.Manipulator) -> None:
    # CASPR puts an attachment b (joint frame) at q[:3] + Rx Ry Rz b; the
    # converted pose must put fastcable's attachment there too. The line
    # model's chords and heights are |B - A| and z_B - z_A at that A.
    joint_points = cogiro_caspr.attachments + COGIRO_COM
    no_pulley = cogiro_caspr.config
    del no_pulley["cable"]["pulley"]
    robot = fc.Manipulator.from_dict(no_pulley).without_limits()
    ik = robot.ik(caspr.pose_from_caspr(COGIRO[0], QS), cable="line")
    for q, chord, height in zip(QS, ik.chord, ik.height, strict=True):
        points = q[:3] + joint_points @ rotation_caspr(*q[3:]).T
        np.testing.assert_allclose(
            chord, np.linalg.norm(robot.anchors - points, axis=1), atol=1e-12
        )
        np.testing.assert_allclose(height, robot.anchors[:, 2] - points[:, 2], atol=1e-12)


def test_pose_conversion_round_trips() -> None:
    poses = caspr.pose_from_caspr(COGIRO[0], QS)
    assert poses.shape == QS.shape
    np.testing.assert_allclose(caspr.pose_to_caspr(COGIRO[0], poses), QS, rtol=0, atol=1e-14)
    # A pure rotation about one axis has the same angle in both conventions.
    np.testing.assert_allclose(poses[0, 3:], [0.3, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(poses[1, 3:], [0.0, 0.25, 0.0], atol=1e-15)
    # Rotations about several axes have other angles: the orders differ.
    assert not np.allclose(poses[2, 3:], QS[2, 3:], atol=1e-3)


def test_default_q_is_q_initial() -> None:
    np.testing.assert_array_equal(caspr.pose_from_caspr(IPANEMA[0]), [0.0, 0.0, 3.5, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        caspr.pose_from_caspr(COGIRO[0], [0.0, 0.0, 2.0])


# --- IPAnema 2 and FAST --------------------------------------------------------


@pytest.mark.parametrize("cable", ["line", "catenary"])
def test_ipanema_solves_at_q_initial(cable: str) -> None:
    robot = fc.Manipulator.from_caspr(*IPANEMA, cable=IPANEMA_CABLE)
    assert robot.n_cables == 8 and robot.mass == 10.0
    # The joint points lie 0.25 m and 0.75 m above the joint, the centre of
    # mass 0.5 m: the attachments are 0.25 m below and above it.
    np.testing.assert_array_equal(robot.attachments[0], [-0.65, 0.125, -0.25])
    np.testing.assert_array_equal(robot.attachments[4], [-0.75, 0.10, 0.25])
    np.testing.assert_array_equal(robot.tension_max, np.full(8, 200.0))
    home = caspr.pose_from_caspr(IPANEMA[0])
    np.testing.assert_array_equal(robot.home, home)
    ik = robot.ik(home, cable=cable)
    assert np.all(ik.tension >= 0.0) and np.all(ik.tension <= 200.0)
    # The four upper cables hold the 10 kg platform (symmetric pose).
    np.testing.assert_allclose(ik.tension[:4], ik.tension[0])


def test_ipanema_cable_sets() -> None:
    default = fc.Manipulator.from_caspr(*IPANEMA, cable=IPANEMA_CABLE)
    original = fc.Manipulator.from_caspr(*IPANEMA, cable=IPANEMA_CABLE, cable_set="original")
    other = fc.Manipulator.from_caspr(*IPANEMA, cable=IPANEMA_CABLE, cable_set="IROS_CASPR_2016")
    np.testing.assert_array_equal(default.anchors, original.anchors)
    np.testing.assert_array_equal(other.anchors[0], [-2.0, 3.0, 5.0])
    np.testing.assert_array_equal(other.attachments[0], [0.65, 0.125, -0.25])
    assert "IROS_CASPR_2016" in other.config["model"]["description"]
    with pytest.raises(ValueError, match=r"IPAnema_2_cables\.xml.*'nope'.*IROS_CASPR_2016"):
        fc.Manipulator.from_caspr(*IPANEMA, cable=IPANEMA_CABLE, cable_set="nope")


def test_fast_equals_shipped_full_scale_model() -> None:
    robot = fc.Manipulator.from_caspr(*FAST, cable=shipped_cable("fast-500m"))
    shipped = fc.load_model("fast-500m")
    np.testing.assert_array_equal(robot.anchors, shipped.anchors)
    np.testing.assert_array_equal(robot.attachments, shipped.attachments)
    assert robot.mass == shipped.mass
    np.testing.assert_array_equal(robot.tension_min, shipped.tension_min)
    np.testing.assert_array_equal(robot.tension_max, shipped.tension_max)
    a = robot.ik(shipped.home, cable="catenary")
    b = shipped.ik(shipped.home, cable="catenary")
    np.testing.assert_array_equal(a.lengths, b.lengths)
    # CASPR's inertia is its own placeholder (10^4 kg m^2 about every axis).
    assert robot.inertia is not None
    np.testing.assert_array_equal(robot.inertia, 1.0e4 * np.eye(3))


def test_fast_at_q_initial() -> None:
    robot = fc.Manipulator.from_caspr(*FAST, cable=shipped_cable("fast-500m"))
    home = caspr.pose_from_caspr(FAST[0])
    np.testing.assert_array_equal(home, [0.0, 0.0, 100.0, 0.0, 0.0, 0.0])
    # The heavy catenaries hold the cabin within CASPR's 120 kN - 1.2 MN.
    ik = robot.ik(home, cable="catenary")
    assert np.all(ik.tension >= 1.2e5) and np.all(ik.tension <= 1.2e6)
    # Straight cables at q_initial carry less than CASPR's own force_min:
    # 30 t over six cables rising at 30 degrees is ~98 kN each.
    with pytest.raises(fc.SlackCableError):
        robot.ik(home, cable="line")
    line = robot.without_limits().ik(home, cable="line")
    assert np.all((line.tension > 9.0e4) & (line.tension < 1.2e5))


# --- What the importer refuses ---------------------------------------------------


def edited(tmp_path: Path, source: Path, old: str, new: str, count: int = 1) -> Path:
    text = source.read_text(encoding="utf-8")
    assert old in text
    out = tmp_path / source.name
    out.write_text(text.replace(old, new, count), encoding="utf-8")
    return out


def test_more_than_one_link(tmp_path: Path) -> None:
    text = COGIRO[0].read_text(encoding="utf-8")
    link = re.search(r"<link_rigid.*?</link_rigid>", text, re.S)
    assert link is not None
    bodies = tmp_path / "two_bodies.xml"
    bodies.write_text(text.replace(link.group(0), link.group(0) * 2), encoding="utf-8")
    with pytest.raises(ValueError, match=r"two_bodies\.xml: <links>: 2 links"):
        fc.Manipulator.from_caspr(bodies, COGIRO[1], cable=IPANEMA_CABLE)


def test_other_joint_type(tmp_path: Path) -> None:
    bodies = edited(tmp_path, COGIRO[0], "SPATIAL_EULER_XYZ", "SPATIAL_QUATERNION")
    with pytest.raises(
        ValueError, match=r"CoGiRo_bodies\.xml: <joint type=\"SPATIAL_QUATERNION\">: unsupported"
    ):
        fc.Manipulator.from_caspr(bodies, COGIRO[1], cable=IPANEMA_CABLE)


def test_other_cable_type(tmp_path: Path) -> None:
    cables = edited(tmp_path, COGIRO[1], "cable_ideal", "cable_linear_spring", count=2)
    with pytest.raises(
        ValueError, match=r"CoGiRo_cables\.xml: <cable_linear_spring name=\"cable 1\""
    ):
        fc.Manipulator.from_caspr(COGIRO[0], cables, cable=IPANEMA_CABLE)


def test_cable_of_several_segments(tmp_path: Path) -> None:
    extra = "<attachment><link>1</link><location>0 0 0</location></attachment>\n</attachments>"
    cables = edited(tmp_path, COGIRO[1], "</attachments>", extra)
    with pytest.raises(ValueError, match=r"<cable_ideal name=\"cable 1\".*links \['0', '1', '1'\]"):
        fc.Manipulator.from_caspr(COGIRO[0], cables, cable=IPANEMA_CABLE)


def test_missing_and_malformed_elements(tmp_path: Path) -> None:
    bodies = edited(tmp_path, COGIRO[0], "<mass>91.058</mass>", "")
    with pytest.raises(ValueError, match=r"CoGiRo_bodies\.xml: <physical>: missing <mass>"):
        fc.Manipulator.from_caspr(bodies, COGIRO[1], cable=IPANEMA_CABLE)
    bodies = edited(tmp_path, COGIRO[0], "-0.034 -0.013 0.264", "-0.034 -0.013")
    with pytest.raises(ValueError, match=r"<com_location>: expected 3 finite numbers"):
        fc.Manipulator.from_caspr(bodies, COGIRO[1], cable=IPANEMA_CABLE)
    cables = edited(tmp_path, COGIRO[1], "<force_max>5000</force_max>", "<force_max>50</force_max>")
    with pytest.raises(ValueError, match=r"CoGiRo_cables\.xml: <force_max>: must exceed force_min"):
        fc.Manipulator.from_caspr(COGIRO[0], cables, cable=IPANEMA_CABLE)
    broken = tmp_path / "broken.xml"
    broken.write_text("<bodies_system><links>", encoding="utf-8")
    with pytest.raises(ValueError, match=r"broken\.xml: not valid XML"):
        fc.Manipulator.from_caspr(broken, COGIRO[1], cable=IPANEMA_CABLE)
    with pytest.raises(ValueError, match=r"CoGiRo_cables\.xml: <cables.*root element"):
        fc.Manipulator.from_caspr(COGIRO[1], COGIRO[1], cable=IPANEMA_CABLE)


def test_cable_argument() -> None:
    with pytest.raises(ValueError, match=r"cable=.*ea_n"):
        fc.Manipulator.from_caspr(*COGIRO, cable={"weight_n_per_m": 0.6})
    with pytest.raises(ValueError, match=r"cable=.*weight_n_per_m"):
        fc.Manipulator.from_caspr(*COGIRO, cable={"ea_n": 1e6})
    with pytest.raises(ValueError, match=r"cable=.*force_min"):
        fc.Manipulator.from_caspr(*COGIRO, cable={**IPANEMA_CABLE, "tension_max_n": 1.0})
    with pytest.raises(ValueError, match="inertia_products"):
        fc.Manipulator.from_caspr(*COGIRO, cable=IPANEMA_CABLE, inertia_products="cda")  # type: ignore[arg-type]
    # Diameter, density and modulus are another way to give the cable.
    robot = fc.Manipulator.from_caspr(
        *COGIRO,
        cable={"diameter_m": 0.004, "density_kg_per_m": 0.064, "youngs_modulus_pa": 1e11},
    )
    np.testing.assert_allclose(robot.ea, 1e11 * np.pi * 0.004**2 / 4)


def test_per_cable_limits_stay_per_cable(tmp_path: Path) -> None:
    cables = edited(
        tmp_path, COGIRO[1], "<force_max>5000</force_max>", "<force_max>4000</force_max>"
    )
    config = caspr.caspr_config(COGIRO[0], cables, cable=IPANEMA_CABLE)
    assert config["cable"]["tension_min_n"] == 100.0
    assert "tension_max_n" not in config["cable"]
    assert [c["tension_max_n"] for c in config["cables"]] == [4000.0] + [5000.0] * 7
    robot = fc.Manipulator.from_dict(config)
    np.testing.assert_array_equal(robot.tension_max, [4000.0] + [5000.0] * 7)


def test_joint_and_com_references(tmp_path: Path, cogiro_caspr: fc.Manipulator) -> None:
    # The inertia about the joint point (ref="joint") is moved to the centre
    # of mass by the parallel-axis theorem: give CoGiRo's tensor about P.
    tensor = fc.Manipulator.from_caspr(*COGIRO, cable=IPANEMA_CABLE).inertia
    assert tensor is not None
    r = COGIRO_COM
    about_p = tensor + 91.058 * ((r @ r) * np.eye(3) - np.outer(r, r))
    tree = ET.parse(COGIRO[0])
    inertia = tree.getroot().find("links/link_rigid/physical/inertia")
    assert inertia is not None
    inertia.set("ref", "joint")
    entries = {
        "Ixx": (0, 0),
        "Iyy": (1, 1),
        "Izz": (2, 2),
        "Ixy": (0, 1),
        "Ixz": (0, 2),
        "Iyz": (1, 2),
    }
    for key, (i, j) in entries.items():
        node = inertia.find(key)
        assert node is not None
        node.text = repr(float(about_p[i, j]))
    bodies = tmp_path / "joint_bodies.xml"
    tree.write(bodies)
    moved = fc.Manipulator.from_caspr(bodies, COGIRO[1], cable=IPANEMA_CABLE).inertia
    np.testing.assert_allclose(moved, tensor, rtol=0, atol=1e-12)
    # Attachments given about the centre of mass (attachment_reference="com")
    # are kept as they are.
    tree = ET.parse(COGIRO[1])
    for element, a in zip(
        tree.getroot().iter("cable_ideal"), cogiro_caspr.attachments, strict=True
    ):
        element.set("attachment_reference", "com")
        location = element.find("attachments/attachment[2]/location")
        assert location is not None
        location.text = " ".join(repr(float(v)) for v in a)
    cables = tmp_path / "com_cables.xml"
    tree.write(cables)
    robot = fc.Manipulator.from_caspr(COGIRO[0], cables, cable=IPANEMA_CABLE)
    np.testing.assert_array_equal(robot.attachments, cogiro_caspr.attachments)


# --- Model files written back -------------------------------------------------


def robots() -> list[tuple[str, fc.Manipulator]]:
    out = [(name, fc.load_model(name)) for name in fc.models()]
    out.append(
        ("fast_model(mass=250, pulley_radius=0.15)", fc.fast_model(mass=250.0, pulley_radius=0.15))
    )
    out.append(("caspr CoGiRo", fc.Manipulator.from_caspr(*COGIRO, cable=shipped_cable("cogiro"))))
    out.append(("caspr IPAnema 2", fc.Manipulator.from_caspr(*IPANEMA, cable=IPANEMA_CABLE)))
    out.append(("caspr FAST", fc.Manipulator.from_caspr(*FAST, cable=shipped_cable("fast-500m"))))
    return out


@pytest.mark.parametrize(("name", "robot"), robots(), ids=[n for n, _ in robots()])
def test_to_toml_round_trips(tmp_path: Path, name: str, robot: fc.Manipulator) -> None:
    path = tmp_path / "model.toml"
    robot.to_toml(path)
    back = fc.Manipulator.from_toml(path)
    assert back.config == robot.config
    poses = robot.home + np.array([[0.0] * 6, [0.02, -0.01, 0.01, 0.01, -0.005, 0.02]])
    for cable in ("line", "catenary"):
        a = robot.without_limits().ik(poses, cable=cable)
        b = back.without_limits().ik(poses, cable=cable)
        np.testing.assert_array_equal(a.lengths, b.lengths)
        np.testing.assert_array_equal(a.tension, b.tension)
    np.testing.assert_array_equal(back.tension_max, robot.tension_max)
    if robot.inertia is not None:
        np.testing.assert_array_equal(back.inertia, robot.inertia)


def test_to_toml_writes_numpy_values_and_one_line_vectors(tmp_path: Path) -> None:
    config = fc.load_model("cogiro").config
    config["platform"]["mass_kg"] = np.float64(91.5)
    config["solver"]["home_pose"] = np.array([0.0, 0.0, 2.4, 0.0, 0.0, 0.0])
    config["cables"][0]["anchor_m"] = tuple(config["cables"][0]["anchor_m"])
    path = tmp_path / "model.toml"
    fc.Manipulator.from_dict(config).to_toml(path)
    text = path.read_text(encoding="utf-8")
    assert "home_pose = [0.0, 0.0, 2.4, 0.0, 0.0, 0.0]\n" in text
    assert "crown_radius_m = inf\n" in text
    back = fc.Manipulator.from_toml(path)
    assert back.mass == 91.5
    np.testing.assert_array_equal(back.home, [0.0, 0.0, 2.4, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(back.anchors, fc.load_model("cogiro").anchors)
