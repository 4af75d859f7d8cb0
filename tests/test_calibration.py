"""Calibration from measured poses: synthetic truths (every parameter
perturbed by realistic amounts, 0.1 mm measurement noise), identified from
the nominal model; the covariance checked against the spread of the
estimates over seeded trials, the identified model on held-out poses, the
exact symmetries reported."""

from __future__ import annotations

import fastcable as fc
import numpy as np
import pytest
from fastcable.calibration import calibrate
from fastcable.parameters import general_config

NOISE_M = 1e-4


def synthetic(seed: int, n: int = 80, anchor_sd: float = 0.005):
    """A perturbed truth of the FAST 40 m model, commanded lengths and noisy positions."""
    nom = fc.fast_model()
    rng = np.random.default_rng(seed)
    m = nom.n_cables
    truth = fc.Manipulator.from_dict(
        general_config(
            nom,
            w=nom.w * (1 + rng.normal(0, 0.03)),
            ea=nom.ea * (1 + rng.normal(0, 0.05)),
            anchors=nom.towers + rng.normal(0, anchor_sd, (m, 3)),
        )
    )
    offsets = rng.normal(0, 0.002, m)
    q = fc.DEFAULT_WORKSPACE.sample(n, rng)
    lengths = nom.ik(q, "catenary").lengths
    exact = truth.fk(lengths + offsets, "catenary", guess=q).poses
    measured = exact.copy()
    measured[:, :3] += rng.normal(0, NOISE_M, (n, 3))
    return nom, truth, offsets, lengths, measured, rng


def test_general_config_is_the_same_robot() -> None:
    nom = fc.fast_model()
    same = fc.Manipulator.from_dict(general_config(nom))
    q = fc.DEFAULT_WORKSPACE.sample(20, np.random.default_rng(1))
    np.testing.assert_array_equal(same.ik(q).lengths, nom.ik(q).lengths)


def test_the_covariance_is_honest_and_the_model_predicts_held_out_poses() -> None:
    """The cables' weight and EA and every winch's offset, anchors surveyed:
    the estimates' spread over seeded trials against their standard deviations."""
    z: dict[str, list[float]] = {"w": [], "ea": [], "length_offsets": []}
    held = []
    for seed in range(24):
        nom, truth, offsets, lengths, measured, rng = synthetic(seed, anchor_sd=0.0)
        cal = calibrate(nom, lengths, measured[:, :3], ["w", "ea", "length_offsets"])
        assert cal.unidentifiable == [] and np.isfinite(cal.condition)
        truth_of = {"w": truth.w[0], "ea": truth.ea[0], "length_offsets": offsets}
        for name in z:
            est, sd = np.asarray(cal.estimates[name]), np.asarray(cal.std[name])
            # the well-determined ones (EA at this scale hardly is: its
            # stretch is about the noise; its std says so)
            well = sd < 0.3 * np.maximum(np.abs(est), 0.01)
            z[name] += list(((est - truth_of[name]) / sd)[well].ravel())
        assert cal.residual_mm < 2 * np.sqrt(3) * NOISE_M * 1e3
        # held-out poses: the identified model with its offsets against the truth
        q2 = fc.DEFAULT_WORKSPACE.sample(40, rng)
        c2 = nom.ik(q2, "catenary").lengths
        true2 = truth.fk(c2 + offsets, "catenary", guess=q2).poses[:, :3]
        pred2 = cal.robot.fk(c2 + cal.estimates["length_offsets"], "catenary", guess=q2)
        held.append(np.sqrt(np.mean(np.sum((pred2.poses[:, :3] - true2) ** 2, axis=1))))
    assert len(z["w"]) == 24 and len(z["length_offsets"]) == 24 * 6
    for name, values in z.items():
        v = np.array(values)
        if v.size >= 10:
            # a standard normal: its spread, and few beyond 3 sigma
            assert 0.75 < np.std(v) < 1.3, (name, np.std(v))
            assert np.mean(np.abs(v) > 3) <= 0.02, (name, np.sort(np.abs(v))[-5:])
    # held-out error at the noise level (below it: the truth there is noiseless)
    assert np.max(held) < NOISE_M * np.sqrt(3)


def test_anchors_and_offsets_nearly_trade_off() -> None:
    """An anchor moved along its cable and the winch's offset by as much leave the
    platform nearly where it was: fitted together, the offsets' standard
    deviations are centimetres, not the tenth of a millimetre of the noise, and
    the estimates stay within them of the truth."""
    nom, _, offsets, lengths, measured, _ = synthetic(1)
    cal = calibrate(nom, lengths, measured[:, :3], ["anchors", "length_offsets"])
    assert np.all(cal.std["length_offsets"] > 0.005)
    z = (cal.estimates["length_offsets"] - offsets) / cal.std["length_offsets"]
    assert np.all(np.abs(z) < 3.5)
    assert cal.residual_mm < 2 * np.sqrt(3) * NOISE_M * 1e3
    assert cal.condition > 1e3


def test_mass_weight_and_stiffness_scale_together_unseen_from_positions() -> None:
    """Scaling the platform's mass, the cables' weight and their EA by one
    factor leaves every equilibrium where it was: positions cannot tell them
    apart, and the calibration says so (one combination of all three)."""
    nom, _, _, lengths, measured, _ = synthetic(3)
    cal = calibrate(nom, lengths, measured[:, :3], ["mass", "w", "ea"])
    assert len(cal.unidentifiable) == 1
    combo = cal.unidentifiable[0]
    assert set(combo) == {"mass", "w", "ea"}
    weights = np.abs(list(combo.values()))
    np.testing.assert_allclose(weights, 1 / np.sqrt(3), atol=0.05)
    assert not any(bool(cal.identifiable[p]) for p in ("mass", "w", "ea"))
    assert cal.condition == np.inf


def test_full_poses_and_bad_input() -> None:
    nom, _, _, lengths, measured, _ = synthetic(5, n=40)
    cal = calibrate(nom, lengths, measured, ["w", "length_offsets"])
    assert cal.residual_mrad is not None and cal.residual_mm < 5.0
    for args, match in (
        ((lengths[:, :5], measured), "lengths"),
        ((lengths, measured[:, :4]), "measured_poses"),
        ((lengths, measured), "params"),
    ):
        with pytest.raises(ValueError, match=match):
            calibrate(nom, *args, ["nonsense"] if match == "params" else ["w"])


def test_cli_writes_a_model_file_that_loads(tmp_path, capsys) -> None:
    from fastcable import cli

    nom, _, _, lengths, measured, _ = synthetic(0, anchor_sd=0.0)
    lpath, ppath, out = tmp_path / "L.csv", tmp_path / "P.csv", tmp_path / "calibrated.toml"
    np.savetxt(lpath, lengths, delimiter=",", header="l1,l2,l3,l4,l5,l6", comments="")
    np.savetxt(ppath, measured[:, :3], delimiter=",", header="x,y,z", comments="")
    argv = ["calibrate", "--lengths", str(lpath), "--poses", str(ppath), "-o", str(out)]
    assert cli.main(argv) == 0
    assert "residual" in capsys.readouterr().out
    robot = fc.Manipulator.from_toml(out)
    direct = calibrate(nom, lengths, measured[:, :3], ["w", "ea", "length_offsets"])
    np.testing.assert_allclose(robot.w, direct.robot.w, rtol=1e-12)
    np.testing.assert_allclose(
        robot.config["calibration"]["length_offsets_m"],
        direct.estimates["length_offsets"],
        rtol=1e-12,
    )
    # with the default uncertainties as the prior
    from fastcable.uncertainty import UNCERTAINTY

    assert cli.main([*argv, "--prior"]) == 0
    robot = fc.Manipulator.from_toml(out)
    posterior = calibrate(
        nom, lengths, measured[:, :3], ["w", "ea", "length_offsets"], prior=UNCERTAINTY
    )
    np.testing.assert_allclose(robot.w, posterior.robot.w, rtol=1e-12)
    assert robot.config["calibration"]["prior"] is True
    # rows that do not match
    np.savetxt(ppath, measured[:10, :3], delimiter=",")
    assert cli.main(argv) == 1


def test_side_by_side_with_the_papers_polynomial_fitted_to_the_same_data() -> None:
    """The same measurements, two ways to command a target: the calibrated exact
    model (its catenary IK, less the identified offsets) against the paper's
    polynomial fitted to them on the nominal line model; the truth's FK judges."""
    from fastcable.paper.compensation import polynomial_from_measurements

    nom, truth, offsets, lengths, measured, rng = synthetic(2, anchor_sd=0.0)
    cal = calibrate(nom, lengths, measured[:, :3], ["w", "ea", "length_offsets"])
    poly = polynomial_from_measurements(nom, lengths, measured[:, :3])
    q = fc.DEFAULT_WORKSPACE.sample(60, rng)
    exact = cal.robot.ik(q, "catenary").lengths - cal.estimates["length_offsets"]
    line = nom.ik(q, "line")
    compensated = line.lengths + poly(line.span, line.height, line.H)
    err = {}
    for name, cmd in (("calibrated", exact), ("polynomial", compensated), ("line", line.lengths)):
        reached = truth.fk(cmd + offsets, "catenary", guess=q).poses
        err[name] = np.sqrt(np.mean(np.sum((reached - q)[:, :3] ** 2, axis=1)))
    # the fitted polynomial removes most of the line model's error, the calibration
    # leaves only what the noise allows
    assert err["polynomial"] < 0.5 * err["line"]
    assert err["calibrated"] < NOISE_M < err["polynomial"]


def z_scores_are_standard(values: list[float]) -> None:
    """A standard normal's spread, and few beyond 3 sigma."""
    v = np.asarray(values)
    assert 0.75 < np.std(v) < 1.3, np.std(v)
    assert np.mean(np.abs(v) > 3) <= 0.02, np.sort(np.abs(v))[-5:]


def test_each_cable_its_own_weight() -> None:
    """Six cables of six weights (3% each), the platform's mass known: each cable's w
    and each winch's offset identified from positions, their covariance honest."""
    nom = fc.fast_model()
    z: list[float] = []
    for seed in range(24):
        rng = np.random.default_rng(100 + seed)
        truth = fc.Manipulator.from_dict(
            general_config(nom, w=nom.w * (1 + rng.normal(0, 0.03, 6)))
        )
        offsets = rng.normal(0, 0.002, 6)
        q = fc.DEFAULT_WORKSPACE.sample(80, rng)
        lengths = nom.ik(q, "catenary").lengths
        measured = truth.fk(lengths + offsets, "catenary", guess=q).poses[:, :3]
        measured = measured + rng.normal(0, NOISE_M, measured.shape)
        cal = calibrate(nom, lengths, measured, ["w_per_cable", "length_offsets"])
        assert cal.unidentifiable == [] and np.asarray(cal.estimates["w_per_cable"]).shape == (6,)
        z += list((cal.estimates["w_per_cable"] - truth.w) / cal.std["w_per_cable"])
        z += list((cal.estimates["length_offsets"] - offsets) / cal.std["length_offsets"])
    z_scores_are_standard(z)
    with pytest.raises(ValueError, match="w_per_cable"):
        calibrate(nom, lengths, measured, ["w", "w_per_cable"])


def test_attachments_from_full_poses() -> None:
    """The platform's cable points (2 mm each) and the offsets from measured full
    poses (0.1 mm, 0.2 mrad: one noise level through the 0.5 m orientation scale)."""
    nom = fc.fast_model()
    z: list[float] = []
    for seed in range(12):
        rng = np.random.default_rng(200 + seed)
        truth = fc.Manipulator.from_dict(
            general_config(nom, attachments=nom.attachments + rng.normal(0, 0.002, (6, 3)))
        )
        offsets = rng.normal(0, 0.002, 6)
        q = fc.DEFAULT_WORKSPACE.sample(80, rng)
        lengths = nom.ik(q, "catenary").lengths
        measured = truth.fk(lengths + offsets, "catenary", guess=q).poses.copy()
        measured[:, :3] += rng.normal(0, NOISE_M, (80, 3))
        measured[:, 3:] += rng.normal(0, 2 * NOISE_M, (80, 3))
        cal = calibrate(
            nom, lengths, measured, ["attachments", "length_offsets"], orientation_scale_m=0.5
        )
        assert cal.unidentifiable == [] and bool(np.all(cal.identifiable["attachments"]))
        z += list(
            ((cal.estimates["attachments"] - truth.attachments) / cal.std["attachments"]).ravel()
        )
    z_scores_are_standard(z)


EVERY = ["mass", "w", "ea", "anchors", "attachments", "length_offsets"]


@pytest.mark.slow
@pytest.mark.parametrize("full", [False, True], ids=["positions", "full poses"])
def test_every_parameter_at_once_over_100_trials(full: bool) -> None:
    """Every parameter perturbed by realistic amounts at once (the survey's and the
    catalogue's uncertainties, drawn from the prior the calibration is given), 80
    measured poses a trial: over 100 seeded trials the errors of all 45 scalars, and
    of those the data determine, are standard normal in units of the reported
    standard deviations; held-out poses land at the noise level; and the paper's
    polynomial fitted to the same measurements leaves far more."""
    from fastcable.paper.compensation import polynomial_from_measurements
    from fastcable.uncertainty import UNCERTAINTY, synthetic_measurements

    nom = fc.fast_model()
    z_all: list[float] = []
    z_seen: list[float] = []
    held, poly_err = [], []
    for seed in range(100):
        rng = np.random.default_rng(1000 + seed)
        syn = synthetic_measurements(nom, rng, 80, full=full, noise_m=NOISE_M)
        truth, truth_of, offsets = syn.truth, syn.values, syn.offsets
        lengths, measured = syn.lengths, syn.measured
        cal = calibrate(nom, lengths, measured, EVERY, prior=UNCERTAINTY, orientation_scale_m=0.5)
        assert cal.residual_mm < 2 * np.sqrt(3) * NOISE_M * 1e3
        for name in EVERY:
            z = np.ravel((np.asarray(cal.estimates[name]) - truth_of[name]) / cal.std[name])
            z_all += list(z)
            z_seen += list(z[np.ravel(cal.identifiable[name])])
        q2 = fc.DEFAULT_WORKSPACE.sample(40, rng)
        c2 = nom.ik(q2, "catenary").lengths
        true2 = truth.fk(c2 + offsets, "catenary", guess=q2).poses[:, :3]
        pred2 = cal.robot.fk(c2 + cal.estimates["length_offsets"], "catenary", guess=q2)
        held.append(np.sqrt(np.mean(np.sum((pred2.poses[:, :3] - true2) ** 2, axis=1))))
        if seed % 10 == 0:
            # side by side: each way's command for targets, judged by the truth
            poly = polynomial_from_measurements(nom, lengths, measured)
            line = nom.ik(q2, "line")
            reached = truth.fk(
                line.lengths + poly(line.span, line.height, line.H) + offsets,
                "catenary",
                guess=q2,
            ).poses[:, :3]
            poly_err.append(np.sqrt(np.mean(np.sum((reached - q2[:, :3]) ** 2, axis=1))))
    assert len(z_all) == 100 * 45
    # the prior alone would give standard z-scores too: the data must determine some
    assert len(z_seen) >= 100 * (12 if full else 3)
    z_scores_are_standard(z_all)
    z_scores_are_standard(z_seen)
    assert np.max(held) < NOISE_M * np.sqrt(3)
    assert np.min(poly_err) > 10 * np.max(held)


def test_a_prior_needs_every_fitted_parameter() -> None:
    nom, _, _, lengths, measured, _ = synthetic(0, n=20, anchor_sd=0.0)
    with pytest.raises(ValueError, match="prior"):
        calibrate(nom, lengths, measured[:, :3], ["w", "length_offsets"], prior={"w": 0.02})
    with pytest.raises(ValueError, match="prior"):
        calibrate(nom, lengths, measured[:, :3], ["w"], prior={"w": -1.0})
