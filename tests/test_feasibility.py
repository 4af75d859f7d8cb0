"""Wrench feasibility: the margin of a pose's tensions inside their limits.

The line model's margin is checked against ``scipy.optimize.linprog`` (HiGHS)
on the same linear program written here, on both shipped models and on
rings of 12 and 24 cables; the
catenary's of the eight-cable robot against the max-margin program written
with scipy in ``reference.py`` (SLSQP, then Newton on its vertex); the
feasibility against IK's own verdict near the boundary, both cable models.
"""

from __future__ import annotations

import fastcable as fc
import numpy as np
import pytest
import reference as ref
from robots import heavy_ring
from scipy.optimize import linprog

G = 9.81


def cogiro_fixed() -> fc.Manipulator:
    """CoGiRo with its cables fixed at the pulley entry points (the tests' wrench
    matrix knows no pulleys)."""
    cfg, _ = fc.config.model_config("cogiro")
    del cfg["cable"]["pulley"]
    return fc.Manipulator.from_dict(cfg)


def fast_limited() -> fc.Manipulator:
    return fc.fast_model(tension_min=300.0, tension_max=1100.0)


ROBOTS = {"cogiro": cogiro_fixed, "fast-40m": fast_limited}
CENTRES = {"cogiro": (0.0, 0.0, 2.5, 0, 0, 0), "fast-40m": (0.0, 0.0, 8.9, 0, 0, 0)}
SPREAD = {"cogiro": (5.0, 1.5, 0.2), "fast-40m": (2.5, 0.6, 0.08)}


def poses(rng: np.random.Generator, n: int, centre, radius: float, dz: float, tilt: float):
    q = np.tile(np.asarray(centre, dtype=float), (n, 1))
    q[:, :2] += rng.uniform(-radius, radius, (n, 2))
    q[:, 2] += rng.uniform(-dz, dz, n)
    q[:, 3:] += rng.uniform(-tilt, tilt, (n, 3))
    return q


def linprog_margin(robot: fc.Manipulator, q, external=None) -> float:
    """max s subject to W T = m g e_z - external, t_min + s <= T <= t_max - s, by HiGHS."""
    w_mat, _ = ref.line_wrench_matrix(robot.towers, robot.attachments, q)
    m = robot.n_cables
    f = np.array([0, 0, robot.mass * robot.gravity, 0, 0, 0])
    if external is not None:
        f = f - np.asarray(external, dtype=float)
    lo, hi = robot.tension_min, robot.tension_max
    a_ub, b_ub = [], []
    for i in range(m):
        row = np.zeros(m + 1)
        row[i], row[m] = -1.0, 1.0  # -T_i + s <= -lo_i
        a_ub.append(row)
        b_ub.append(-lo[i])
        if np.isfinite(hi[i]):
            row = np.zeros(m + 1)
            row[i], row[m] = 1.0, 1.0  # T_i + s <= hi_i
            a_ub.append(row)
            b_ub.append(hi[i])
    c = np.zeros(m + 1)
    c[m] = -1.0
    res = linprog(
        c,
        A_ub=np.array(a_ub),
        b_ub=np.array(b_ub),
        A_eq=np.hstack([w_mat, np.zeros((6, 1))]),
        b_eq=f,
        bounds=[(None, None)] * (m + 1),
        method="highs",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )
    assert res.status == 0, res.message
    return float(res.x[m])


def reference_margin(robot: fc.Manipulator, q) -> float:
    """The catenary margin of a robot on fixed anchors by the scipy reference."""
    return float(
        ref.catenary_max_margin(
            robot.towers,
            robot.attachments,
            q,
            robot.mass,
            robot.gravity,
            robot.ea,
            robot.w,
            robot.tension_min,
            robot.tension_max,
        )["margin"]
    )


def assert_scipys_maximum_with_the_ground(robot: fc.Manipulator, q) -> None:
    """The catenary margins at poses far outside the workspace (SciPy's
    below -250 N) are SciPy's SLSQP maximum with each cable clear of the
    ground, to 1e-5 N."""
    q = np.asarray(q, dtype=float)
    got = robot.wrench_feasible(q, "catenary")
    for p, margin in zip(q, got.margin, strict=True):
        args = (robot.towers, robot.attachments, p, robot.mass, robot.gravity, robot.ea, robot.w)
        limits = (robot.tension_min, robot.tension_max)
        want = ref.catenary_max_margin(*args, *limits, vertex=False, ground=robot.ground)["margin"]
        assert want < -250.0
        assert abs(margin - want) <= 1e-5, (margin, want)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_line_margin_matches_scipy_linprog(name: str) -> None:
    robot = ROBOTS[name]()
    q = poses(np.random.default_rng(5), 60, CENTRES[name], *SPREAD[name])
    got = robot.wrench_feasible(q, "line")
    want = np.array([linprog_margin(robot, p) for p in q])
    np.testing.assert_allclose(got.margin, want, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(got.feasible, got.margin >= 0)
    # both signs occur over these poses
    assert (want > 1.0).any() and (want < -1.0).any()


def ring(m: int) -> fc.Manipulator:
    """The many-cable family of ``benches/bench_many_cables.py``."""
    return heavy_ring(m, 0.3, 0.1, 40.0 * m, limits=(50.0, 5000.0))


@pytest.mark.parametrize("m", [12, 24])
def test_line_margin_of_many_cables_matches_scipy_linprog(m: int) -> None:
    robot = ring(m)
    q = poses(np.random.default_rng(m), 40, (0.0, 0.0, 8.5, 0, 0, 0), 1.0, 0.5, 0.03)
    got = robot.wrench_feasible(q, "line")
    want = np.array([linprog_margin(robot, p) for p in q])
    np.testing.assert_allclose(got.margin, want, rtol=0, atol=1e-6)


def test_line_margins_a_dense_tableau_missed() -> None:
    # Poses of the 24-cable ring where a simplex on the dense tableau of the
    # program's dual ended 0.001-2.2 N off the optimum (one at +inf).
    robot = ring(24)
    q = np.array(
        [
            [
                -0.12645379635426957,
                0.29569819925327234,
                8.006654387018765,
                -0.02469289647268292,
                0.005777688483188596,
                0.004364991758549777,
            ],
            [
                0.8377382717422068,
                -0.24093435836158617,
                8.448202873489143,
                0.002494161799670977,
                -0.0006260163803074349,
                0.02637811299524314,
            ],
            [
                -0.12905589027074016,
                -0.1465252312140286,
                8.38536245772033,
                0.004422661263956705,
                0.023136967516332436,
                0.014634316250944482,
            ],
            [
                -0.6626242781212541,
                -0.9057298080122875,
                8.403909727898357,
                -0.009774053632304585,
                -0.0007950993249484124,
                -0.015517163278942795,
            ],
            [
                -0.28586190502295805,
                0.5847273424880688,
                8.949305951787242,
                -0.016187261556824033,
                -0.00299541938444604,
                -0.001430916246966514,
            ],
            [
                -0.4949878206667555,
                -0.2898654028170029,
                8.819429539024435,
                0.004549072133669965,
                0.008867620623551564,
                0.012539388420436504,
            ],
        ]
    )
    got = robot.wrench_feasible(q, "line")
    want = np.array([linprog_margin(robot, p) for p in q])
    np.testing.assert_allclose(got.margin, want, rtol=0, atol=1e-6)


def reference_margin_or_face(robot: fc.Manipulator, q) -> tuple[float, bool]:
    """The scipy reference's catenary margin, and whether its optimum is a
    vertex; on a face (fewer limits active) SLSQP's optimum as it stands."""
    args = (
        robot.towers,
        robot.attachments,
        q,
        robot.mass,
        robot.gravity,
        robot.ea,
        robot.w,
        robot.tension_min,
        robot.tension_max,
    )
    try:
        return float(ref.catenary_max_margin(*args)["margin"]), True
    except RuntimeError:
        return float(ref.catenary_max_margin(*args, vertex=False)["margin"]), False


@pytest.mark.parametrize("m", [12, 24])
def test_catenary_margin_of_many_cables_matches_scipy(m: int) -> None:
    # Poses of the ring family whose optimum is a vertex and ones on a face,
    # where the program's vertices take turns (the steps then follow the
    # face's equality QP).
    robot = ring(m)
    q = poses(np.random.default_rng(100 + m), 16, (0.0, 0.0, 8.5, 0, 0, 0), 1.0, 0.5, 0.03)
    got = robot.wrench_feasible(q, "catenary")
    want, vertex = zip(*(reference_margin_or_face(robot, p) for p in q), strict=True)
    np.testing.assert_allclose(got.margin, want, rtol=0, atol=1e-6)
    assert any(vertex)


def test_catenary_margin_on_a_face_matches_slsqp() -> None:
    # Ring poses of 24 cables where the program's optimum is a face: the
    # reference finds no vertex, and the vertex steps alone cycle (the last
    # through three vertices).
    robot = ring(24)
    q = np.array(
        [
            [
                -0.8184939087617562,
                0.16066477197370133,
                8.613124677954215,
                0.026012125401934885,
                0.021621252385063024,
                -0.0067151682446669365,
            ],
            [
                0.7214028190953554,
                -0.505706519355785,
                8.312200150901573,
                -0.010311234491275221,
                -0.0013136843164636564,
                -0.02835257500619596,
            ],
            [
                0.8276753353463258,
                -0.04770585606249389,
                8.133261350368908,
                -0.0023480871581474487,
                0.002728287138708485,
                -0.012626808834230147,
            ],
            [
                -0.7566239159849466,
                -0.9002203280287318,
                8.551696309421684,
                0.003809768525962251,
                -0.0008669348718523956,
                -0.025891463041344084,
            ],
        ]
    )
    got = robot.wrench_feasible(q, "catenary")
    for p, margin in zip(q, got.margin, strict=True):
        want, vertex = reference_margin_or_face(robot, p)
        assert not vertex
        assert abs(margin - want) <= 1e-6, (margin, want)


def test_catenary_margin_of_eight_cables_matches_scipy() -> None:
    robot = cogiro_fixed()
    q = poses(np.random.default_rng(9), 24, CENTRES["cogiro"], *SPREAD["cogiro"])
    got = robot.wrench_feasible(q, "catenary")
    want = np.array([reference_margin(robot, p) for p in q])
    np.testing.assert_allclose(got.margin, want, rtol=0, atol=1e-6)
    # both signs occur: a margin below zero is how far the limits are missed
    assert (want > 1.0).any() and (want < -1.0).any()
    # the sag moves the margin off the line model's
    line = robot.wrench_feasible(q, "line").margin
    assert np.max(np.abs(got.margin - line)) > 1.0


def test_a_margin_reached_along_a_face_matches_scipy() -> None:
    # Far outside (two cables near their lower limit, the margin about -37 N)
    # the steps creep along a curved face of the feasible set before its
    # optimal vertex: a margin that has stopped moving for two steps is not
    # yet the optimum while the step's trust region holds it back.
    robot = cogiro_fixed()
    q = [
        4.143061421930346,
        4.885290827316874,
        3.8956770751777503,
        0.1496495526154,
        0.0439089660649,
        -0.0154469843332,
    ]
    got = robot.wrench_feasible(q, "catenary").margin
    want = reference_margin(robot, q)
    assert want < -30.0
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


def test_margins_whose_steps_cycled_by_the_floor_settle_in_a_box() -> None:
    # Far outside two heavy rings' workspaces (poses of
    # benches/answer_sweep.py): the weakest cable near its floor binds alone,
    # the dense program's optimum is a face whose vertices take turns, and
    # both SLPs ran out of steps. Boxed steps settle on the optimum.
    cases = [
        (
            heavy_ring(8, 0.3, 0.0, 213.0),
            np.array(
                [
                    [
                        1.8381619174498567,
                        -0.29371521320344796,
                        11.260906419597653,
                        0.005891541043606542,
                        0.021986829732780003,
                        -0.039069215118608724,
                    ],
                    [
                        -1.4209436245412947,
                        -2.158677129695663,
                        11.814043334105595,
                        0.015195737479643118,
                        0.0028541271098788124,
                        -0.01640883782113805,
                    ],
                    [
                        -2.454357821497075,
                        -0.8223505360411891,
                        11.446284156157976,
                        0.03859589082487817,
                        0.02064724992121371,
                        0.01432845150166899,
                    ],
                    [
                        -1.5741550132739954,
                        -2.645945145643796,
                        9.981128101255084,
                        -0.0016508183456968029,
                        0.046547786273389555,
                        -0.03019700794655583,
                    ],
                    [
                        0.0864844891114489,
                        -1.4098726523208966,
                        11.8049736848828,
                        0.03368781343300939,
                        -0.013738255131799139,
                        -0.012814203271528733,
                    ],
                ]
            ),
        ),
        (
            heavy_ring(12, 0.15, 0.1, 320.0),
            np.array(
                [
                    [
                        2.5822896717658264,
                        2.373714200654398,
                        10.879856796447406,
                        -0.030225865909088337,
                        0.008484405536696785,
                        -0.023932160375011814,
                    ],
                    [
                        -1.9321695950299873,
                        2.5409249609896056,
                        7.5145104446403135,
                        -0.021646461175952106,
                        -0.046755230829904806,
                        0.03360093081206576,
                    ],
                    [
                        2.534493481519818,
                        2.842282143877264,
                        6.896588106266444,
                        -0.026820261790147862,
                        -0.0263565846996639,
                        0.024726646934296062,
                    ],
                    [
                        -2.2375886636548707,
                        -2.4980085583709775,
                        11.791906112336683,
                        -0.02299856451331436,
                        -0.005035269453834493,
                        -0.04248891466098355,
                    ],
                    [
                        -2.6059049970956476,
                        -2.5447883406936516,
                        9.30042300231014,
                        0.020015100671572236,
                        -0.039375560081617515,
                        -0.00313990020111541,
                    ],
                ]
            ),
        ),
    ]
    for robot, q in cases:
        got = robot.wrench_feasible(q, "catenary")
        for p, margin in zip(q, got.margin, strict=True):
            want, _ = reference_margin_or_face(robot, p)
            assert want < -250.0
            assert abs(margin - want) <= 1e-6, (margin, want)


def test_margins_held_off_by_the_ground_match_scipy_with_a_ground() -> None:
    # Far outside two heavy rings' workspaces (poses of
    # benches/answer_sweep.py) the maximising distribution without the ground
    # sags a cable below it. Held above the ground, the margin is finite and
    # lower: scipy's SLSQP with each cable's lowest point as one more
    # inequality.
    cases = [
        (
            heavy_ring(8, 0.3, 0.0, 213.0),
            [
                [
                    2.8850120326573805,
                    1.1132519068841682,
                    9.902755657606898,
                    0.024603008547898958,
                    0.020051312229195012,
                    0.00379788268962801,
                ],
                [
                    -1.8562946375758906,
                    2.1776999914991673,
                    9.386476926723564,
                    -6.023610186990658e-05,
                    -0.01987655782011223,
                    0.01990885693910255,
                ],
                [
                    -0.6348794038266146,
                    2.95213937148867,
                    11.542472144251088,
                    0.005381737799886668,
                    -0.03794210825496023,
                    0.028184829709846065,
                ],
            ],
        ),
        (
            heavy_ring(12, 0.15, 0.1, 320.0),
            [
                [
                    1.8951846553799545,
                    -0.009280829640920807,
                    11.788150274728093,
                    0.01673146708126333,
                    0.035029956334893586,
                    -0.048946247485257256,
                ],
            ],
        ),
    ]
    for robot, q in cases:
        got = robot.wrench_feasible(np.array(q), "catenary")
        for p, margin in zip(q, got.margin, strict=True):
            args = (
                robot.towers,
                robot.attachments,
                p,
                robot.mass,
                robot.gravity,
                robot.ea,
                robot.w,
            )
            limits = (robot.tension_min, robot.tension_max)
            held = ref.catenary_max_margin(*args, *limits, vertex=False, ground=robot.ground)
            free = ref.catenary_max_margin(*args, *limits, vertex=False)
            assert free["margin"] > held["margin"] + 5.0
            assert abs(margin - held["margin"]) <= 1e-5, (margin, held["margin"])


def test_margins_a_linearisation_called_slack_reach_scipys_maximum() -> None:
    # Far outside the two heavy rings' workspaces (poses of
    # benches/answer_sweep.py), the first step program finds no step that
    # keeps every cable above its floor: its linearisation has no taut
    # distribution. The curves of sagging cables bend away from their
    # tangents, and one exists: SciPy's maximum, held above the ground.
    cases = [
        (
            heavy_ring(8, 0.3, 0.0, 213.0),
            [
                [
                    1.8374549530555335,
                    -2.271339030114447,
                    7.955503107507224,
                    0.022279195540504018,
                    0.040954808802646736,
                    0.0474433695797941,
                ],
                [
                    2.0242197910149784,
                    -2.721980879455077,
                    8.055970331119884,
                    0.017393594250018907,
                    0.028932247278797105,
                    0.0011725800589394014,
                ],
                [
                    1.3186791541057672,
                    -2.956785330859341,
                    9.70406679754997,
                    0.03428746212131838,
                    -0.017257868195120672,
                    -0.028979512821617703,
                ],
            ],
        ),
        (
            heavy_ring(12, 0.15, 0.1, 320.0),
            [
                [
                    2.5669034005933207,
                    -2.9294369550607873,
                    7.563523903638676,
                    -0.006851394904034379,
                    0.038004621062738705,
                    -0.04678621380634959,
                ],
                [
                    2.865169118075115,
                    -2.4272051202129292,
                    6.801942801525353,
                    -0.004958475451018865,
                    -0.003922026610262995,
                    0.04125638546699316,
                ],
                [
                    -2.7585460455765114,
                    2.3425909787425656,
                    10.162719325449885,
                    0.023983670545004845,
                    -0.042074261772250654,
                    -0.04963430870101535,
                ],
            ],
        ),
    ]
    for robot, q in cases:
        assert_scipys_maximum_with_the_ground(robot, q)


def test_margins_every_other_method_gave_up_on_reach_scipys_maximum() -> None:
    # Far outside two heavy rings' workspaces (rows of the seeded sweep of
    # benches/answer_sweep.py) every earlier method ran out of steps: the
    # SLP on the exact penalty function, in its trust region, settles on
    # the maximum SciPy's SLSQP finds with the ground among its limits.
    cases = [
        (
            heavy_ring(8, 0.3, 0.0, 213.0),
            [
                [
                    -1.946066276384646,
                    2.1790735340993193,
                    9.248767321494551,
                    0.043036101515873046,
                    -0.04202021648084713,
                    0.042403561179478244,
                ],
                [
                    2.7544658561846536,
                    -0.7835735334499148,
                    9.315669063127723,
                    0.04999967667212489,
                    -0.018618848158183175,
                    0.030002798690364138,
                ],
                [
                    -2.5664084068207393,
                    -0.00016305804828897763,
                    10.46458487569589,
                    0.03617964630106378,
                    -0.03268341156209431,
                    0.01614379472426722,
                ],
            ],
        ),
        (
            heavy_ring(12, 0.15, 0.1, 320.0),
            [
                [
                    -2.558622568016208,
                    -2.578042478584692,
                    11.213125766083916,
                    0.029342995116868317,
                    -0.032867431540630085,
                    -0.03121293059549335,
                ],
                [
                    -2.5954576770943825,
                    1.6395875882476094,
                    10.927359636467534,
                    -0.009781177645998021,
                    0.00411386131007585,
                    -0.03906472667143786,
                ],
                [
                    -0.36559073692581734,
                    2.9717988203271664,
                    11.150611953325123,
                    -0.04799438655747702,
                    0.004641472052243502,
                    -0.03836829728398791,
                ],
            ],
        ),
    ]
    for robot, q in cases:
        assert_scipys_maximum_with_the_ground(robot, q)


@pytest.mark.parametrize(
    ("robot", "q"),
    [
        (
            heavy_ring(8, 0.3, 0.0, 213.0),
            [
                [
                    -2.7648901846775287,
                    1.5314198865905888,
                    8.695297731397762,
                    -0.039529976070378316,
                    -0.027339071285167296,
                    -0.033202638028604556,
                ],
                [
                    -2.471922166294396,
                    2.138567850047795,
                    8.544914272104458,
                    0.001933290610528847,
                    -0.03181477139498476,
                    -0.04999552686467747,
                ],
                [
                    -0.6807004551616813,
                    -2.699805702798674,
                    9.073444685215726,
                    0.04876444808965828,
                    0.013435744397801555,
                    0.047082687704154774,
                ],
            ],
        ),
        (
            heavy_ring(12, 0.15, 0.1, 320.0),
            [
                [
                    -2.156916589599368,
                    -2.6826158188124696,
                    11.827343514938601,
                    0.025519634157257387,
                    -0.03596170228165744,
                    -0.0153053838280982,
                ],
                [
                    -1.6618948876069066,
                    -2.524447113239267,
                    10.434897927676793,
                    0.049062595493651176,
                    -0.02716604116614446,
                    -0.03714407707241112,
                ],
                [
                    -1.1796821523419359,
                    2.410401774422863,
                    11.915296114413993,
                    -0.044681989874106466,
                    -0.011957612736279433,
                    -0.04276675721215827,
                ],
            ],
        ),
    ],
    ids=["ring-8", "ring-12"],
)
def test_margins_stuck_off_the_equilibrium_start_again(robot: fc.Manipulator, q: list) -> None:
    # Rows of the rings' seeded sweeps where the penalty SLP from the line
    # model's optimum settles at a local minimum of the imbalance: from the
    # line model's optimum in a wider band (tauter cables), with a heavier
    # first penalty on ring-8, it reaches SciPy's maximum.
    assert_scipys_maximum_with_the_ground(robot, q)


def test_a_simplex_that_loses_its_way_is_a_rejected_step() -> None:
    # Rows of the 12-cable ring's sweeps on other seeds where the penalty
    # SLP's linear program failed close to the optimum: a rejected step (the
    # box halved) rather than the end of the method, which then reaches
    # SciPy's maximum.
    robot = heavy_ring(12, 0.15, 0.1, 320.0)
    q = np.array(
        [
            [
                -1.5581595978756342,
                1.6809729977149788,
                11.854441020913569,
                -0.014259207637446848,
                0.0258260583459462,
                -0.04534061505261122,
            ],
            [
                -2.6981136831756647,
                -2.961186262322639,
                9.806331454358872,
                0.030001451892422787,
                -0.04435165116306808,
                0.01230620148985754,
            ],
        ]
    )
    assert_scipys_maximum_with_the_ground(robot, q)


def test_a_suspended_platform_too_light_for_its_cables_has_margin_minus_inf() -> None:
    # Low in the corners of ring-12 (poses of benches/answer_sweep.py's
    # seeds 1-6), the line model holds the platform, but every catenary
    # clear of the ground pulls up more than it weighs. No method finds a
    # distribution, and the vertical balance bounds the tensions enough to
    # certify -inf; SciPy finds no taut distribution clear of the ground
    # from 12 starts. At the next pose it does (the margin there is one the
    # solvers still miss), and at two feasible ones beside them too.
    robot = heavy_ring(12, 0.15, 0.1, 320.0)
    none = [
        [-2.5462937, -2.10672983, 6.37869549, 0.04678299, -0.00991467, -0.04720509],
        [-2.73465288, 2.41301144, 6.3373314, -0.03284324, -0.04056677, 0.0469765],
        [-2.97390491, -2.97362256, 6.78907009, 0.04313966, 0.02249804, 0.03800749],
        [-2.76915792, -2.9068082, 6.84251326, 0.02685443, -0.01267985, -0.04540228],
    ]
    some = [
        [-2.40872026, -2.25642731, 7.17876892, 0.02901707, -0.04385504, -0.03346512],
        [0.0, 0.0, 9.0, 0.0, 0.0, 0.0],
        [-2.0, -1.8, 7.5, 0.03, -0.01, -0.04],
    ]
    got = robot.wrench_feasible(none, "catenary")
    assert np.all(got.margin == -np.inf)
    args = (robot.towers, robot.attachments)
    physics = (robot.mass, robot.gravity, robot.ea, robot.w, robot.ground)
    for p in none:
        assert ref.catenary_equilibrium_with_ground(*args, p, *physics, starts=12) is None
    for p in some:
        assert ref.catenary_equilibrium_with_ground(*args, p, *physics, starts=12) is not None


def test_margins_no_certificate_refuses_start_again_in_wider_bands() -> None:
    # Poses of benches/answer_sweep.py's seed 0 where a step program found
    # no taut step, no certificate confirmed it and every first start gave
    # up: the penalty SLP's restarts in wider bands find SciPy's maximum
    # (they were answered -inf).
    ring8 = heavy_ring(8, 0.3, 0.0, 213.0)
    assert_scipys_maximum_with_the_ground(
        ring8,
        [
            [
                -1.648595479577079,
                -2.471052783239303,
                8.035778885196585,
                0.017272503665016398,
                -0.04446750094133663,
                -0.04305804861543477,
            ],
            [
                0.4761236353257421,
                2.9628210111970708,
                8.401324673166686,
                -0.0443261636275778,
                -0.016948319589396833,
                0.03581816671477876,
            ],
        ],
    )
    ring12 = heavy_ring(12, 0.15, 0.1, 320.0)
    assert_scipys_maximum_with_the_ground(
        ring12,
        [
            [
                -1.9745518402022473,
                -2.9341548123928365,
                7.215565530739992,
                0.0433213361624812,
                -0.016779612416856306,
                0.04715311661305674,
            ],
            [
                -2.659950961954367,
                1.7196126105913263,
                10.580483057044974,
                0.004244541072183472,
                -0.020262051919797432,
                -0.04996224050999577,
            ],
        ],
    )


def test_margins_start_again_inside_the_pieces_the_certificate_left_open() -> None:
    # Poses of benches/answer_sweep.py's seed 0 where no method's starts
    # found a distribution and the vertical balance's branch and bound
    # could not separate one piece of the cables' curves from the load:
    # the penalty SLP from that piece's middle finds SciPy's maximum.
    assert_scipys_maximum_with_the_ground(
        heavy_ring(8, 0.3, 0.0, 213.0),
        [
            [
                -1.5482744282227443,
                2.5982230948945872,
                9.729687432847696,
                -0.04467740134090904,
                -0.0032217795495313867,
                0.009091227366090061,
            ],
            [
                -2.6142631913433205,
                -1.834225789952261,
                8.544392623007777,
                -0.005627435698459429,
                -0.0330059111178424,
                0.019215247783536324,
            ],
            [
                -1.7097518052959406,
                2.8472454488583616,
                6.34009161762631,
                -0.02112531275689891,
                0.002842566550490165,
                0.020880699252186913,
            ],
            [
                2.703239912475319,
                0.5362227628360676,
                10.42741747942841,
                -0.0407386755954419,
                0.03879867045382562,
                -0.010143004975346592,
            ],
            [
                -1.3462549749021115,
                2.767473172094456,
                8.13789792336585,
                -0.02918020250681366,
                -0.019707138409529534,
                -0.016279143210223168,
            ],
        ],
    )


def test_margins_start_again_from_the_deepest_branch_and_bound() -> None:
    # A pose of benches/answer_sweep.py's seed 5 where neither the first
    # branch and bound's open piece nor any other start found a
    # distribution: the deeper branch and bound leaves open the pieces
    # from which the penalty SLP finds SciPy's maximum.
    assert_scipys_maximum_with_the_ground(
        heavy_ring(8, 0.3, 0.0, 213.0),
        [
            [
                -2.3984733012760096,
                -2.5797389362972427,
                6.36750096236757,
                0.0048978702948784675,
                -0.02610101729757083,
                0.026367827713962844,
            ]
        ],
    )


def test_wide_margin_sweeps_of_heavy_rings_answer_every_row() -> None:
    # benches/answer_sweep.py's margin sweeps of the two heavy rings, 2000
    # seeded poses each, most far outside the workspace: every row gets its
    # margin (the 2*10^4-row sweeps of the bench leave 9 and 2 rows "not
    # converged"), none raises.
    for robot in (heavy_ring(8, 0.3, 0.0, 213.0), heavy_ring(12, 0.15, 0.1, 320.0)):
        rng = np.random.default_rng(0)
        q = np.tile([0.0, 0.0, 9.0, 0.0, 0.0, 0.0], (2000, 1))
        q[:, :3] += rng.uniform(-1.0, 1.0, (2000, 3)) * 3.0
        q[:, 3:] += rng.uniform(-0.05, 0.05, (2000, 3))
        status = robot.wrench_feasible(q, "catenary", on_error="mask").status
        assert np.all(status == 0), np.count_nonzero(status)


@pytest.mark.parametrize(
    ("name", "cable"),
    [
        ("cogiro", "line"),
        ("fast-40m", "line"),
        ("fast-40m", "catenary"),
        ("cogiro", "catenary"),
        ("cogiro-pulleys", "catenary"),
    ],
)
def test_feasible_exactly_where_ik_succeeds(name: str, cable: str) -> None:
    robot = fc.load_model("cogiro") if name == "cogiro-pulleys" else ROBOTS[name]()
    key = "cogiro" if name.startswith("cogiro") else name
    # the catenary's tower-end tensions leave FAST a smaller feasible set
    spread = (1.5, 0.4, 0.03) if cable == "catenary" and key == "fast-40m" else SPREAD[key]
    q = poses(np.random.default_rng(11), 10_000, CENTRES[key], *spread)
    ws = robot.wrench_feasible(q, cable, on_error="mask")
    ik = robot.ik(q, cable, on_error="mask")
    # every row has its margin, the redundant catenary's SLP included
    assert np.all(ws.status == 0)
    clear = np.abs(ws.margin) > 1e-6  # ties at the boundary go either way
    assert np.array_equal(ws.feasible[clear], ik.status[clear] == 0)
    # near the boundary: a good share of both verdicts
    assert 0.1 < ws.feasible.mean() < 0.9
    if cable == "catenary" and robot.n_cables == 6:
        # the catenary's margin is that of its own tensions: at the tower end
        # the tension exceeds the platform end's by about the cable's weight
        ok = ik.status == 0
        t_b = np.hypot(ik.H[ok], ik.V_A[ok] + robot.w * ik.lengths[ok])
        t_a = ik.tension[ok]
        lo, hi = robot.tension_min, robot.tension_max
        want = np.minimum(np.min(t_a - lo, axis=1), np.min(hi - np.maximum(t_a, t_b), axis=1))
        np.testing.assert_allclose(ws.margin[ok], want, rtol=1e-9, atol=1e-6)


def test_single_poses_masks_and_infinite_margins() -> None:
    robot = fast_limited()
    one = robot.wrench_feasible([0.0, 0.0, 8.9, 0, 0, 0])
    assert one.margin.shape == () and bool(one.feasible) and one.status == 0
    bad = robot.wrench_feasible([[np.nan, 0, 8.9, 0, 0, 0], [0, 0, 8.9, 0, 0, 0]], on_error="mask")
    assert bad.status[0] != 0 and np.isnan(bad.margin[0]) and not bad.feasible[0]
    assert bad.status[1] == 0 and bad.feasible[1]
    with pytest.raises(ValueError, match="poses"):
        robot.wrench_feasible([np.nan, 0, 8.9, 0, 0, 0])
    # a pose no catenary holds (a cable would push): -inf, not an error
    far = robot.wrench_feasible([6.0, 0.0, 8.9, 0, 0, 0], "catenary")
    assert far.margin == -np.inf and not far.feasible
    # CoGiRo's cables without upper limits, and six more pulling from below
    # (mirrored about z = 2.5 m): internal forces raise every tension without
    # bound, for the line model and the catenary alike; the suspended robot
    # alone has none
    cfg, _ = fc.config.model_config("cogiro")
    del cfg["cable"]["tension_max_n"], cfg["cable"]["pulley"]
    suspended = fc.Manipulator.from_dict(cfg)
    cfg["environment"]["ground_z_m"] = -100.0
    for c in cfg["cables"][:6]:
        x, y, z = c["anchor_m"]
        cfg["cables"].append({**c, "anchor_m": [x, y, 5.0 - z]})
    opposed = fc.Manipulator.from_dict(cfg)
    for cable in ("line", "catenary"):
        assert opposed.wrench_feasible([0.0, 0.0, 2.5, 0, 0, 0], cable).margin == np.inf
        assert np.isfinite(suspended.wrench_feasible([0.0, 0.0, 2.5, 0, 0, 0], cable).margin)


@pytest.mark.parametrize("name", ["fast-40m", "cogiro-pulleys"])
def test_a_single_pose_is_its_batch_of_one(name: str) -> None:
    # The single-pose call (the model's own scratch state, no batch) gives
    # the batch's values, types and errors, under the weight or a set of
    # wrenches, with every field read in any order.
    robot = fc.load_model("cogiro") if name == "cogiro-pulleys" else fast_limited()
    key = "cogiro" if name.startswith("cogiro") else name
    q = poses(np.random.default_rng(13), 12, CENTRES[key], *SPREAD[key])
    fields = ("feasible", "margin", "status", "worst")
    for cable in ("line", "catenary"):
        for wrench in (None, [WIND, PULL, LIFT]):
            batch = robot.wrench_feasible(q, cable, wrench=wrench, on_error="mask")
            for i, p in enumerate(q):
                if batch.status[i] != 0:
                    with pytest.raises((ValueError, RuntimeError)):
                        robot.wrench_feasible(p, cable, wrench=wrench)
                    continue
                one = robot.wrench_feasible(p, cable, wrench=wrench)
                for f in fields[::-1] if i % 2 else fields:
                    got, want = getattr(one, f), getattr(batch, f)[i]
                    assert type(got) is type(want) and got.shape == ()
                    assert got == want or (np.isnan(got) and np.isnan(want)), (cable, f, got, want)
                assert one == robot.wrench_feasible(
                    [p], cable, wrench=wrench, on_error="raise"
                ).__class__(*(getattr(batch, f)[i] for f in fields))
    with pytest.raises(ValueError, match="poses") as err:
        robot.wrench_feasible(np.array([np.nan, 0, 2.5, 0, 0, 0]))
    assert err.value.row == 0


#: Wind on the platform: 120 N along x, 75 N along -y, with a moment of
#: 9 N m about z; a downward pull of 10 kg, and a lift of as much.
WIND = [120.0, -75.0, 0.0, 0.0, 0.0, 9.0]
PULL = [0.0, 0.0, -98.1, 0.0, 0.0, 0.0]
LIFT = [0.0, 0.0, 98.1, 0.0, 0.0, 0.0]


@pytest.mark.parametrize("name", list(ROBOTS))
def test_external_wrenches_and_sets_of_them(name: str) -> None:
    robot = ROBOTS[name]()
    q = poses(np.random.default_rng(3), 40, CENTRES[name], *SPREAD[name])
    # the line model against linprog with the same external wrench
    got = robot.wrench_feasible(q, "line", wrench=WIND)
    want = np.array([linprog_margin(robot, p, WIND) for p in q])
    np.testing.assert_allclose(got.margin, want, rtol=0, atol=1e-6)
    assert np.max(np.abs(got.margin - robot.wrench_feasible(q, "line").margin)) > 1.0
    # a downward pull is a heavier platform, for both cable models
    cfg = robot.config
    cfg["platform"]["mass_kg"] = robot.mass + 10.0
    heavier = fc.Manipulator.from_dict(cfg)
    for cable in ("line", "catenary"):
        pulled = robot.wrench_feasible(q, cable, wrench=PULL, on_error="mask")
        same = heavier.wrench_feasible(q, cable, on_error="mask")
        ok = np.isfinite(same.margin)
        np.testing.assert_array_equal(ok, np.isfinite(pulled.margin))
        np.testing.assert_allclose(pulled.margin[ok], same.margin[ok], rtol=1e-9, atol=1e-7)
    # a set of wrenches: the smallest margin of the single ones, and which
    # (the wind or the lift, depending on the pose)
    loads = [WIND, LIFT]
    both = robot.wrench_feasible(q, "catenary", wrench=loads, on_error="mask")
    single = np.stack(
        [robot.wrench_feasible(q, "catenary", wrench=w, on_error="mask").margin for w in loads]
    )
    np.testing.assert_array_equal(both.margin, np.min(single, axis=0))
    np.testing.assert_array_equal(both.worst, np.argmin(single, axis=0))
    assert set(both.worst.tolist()) == {0, 1}
    np.testing.assert_array_equal(both.feasible, both.margin >= 0)
    for bad in ([1.0, 2.0], [[np.nan, 0, 0, 0, 0, 0]], np.zeros((0, 6))):
        with pytest.raises(ValueError, match="wrench"):
            robot.wrench_feasible(q[0], "line", wrench=bad)
