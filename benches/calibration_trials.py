"""Calibration trials: every parameter of the FAST 40 m model at once.

Each seeded trial draws a truth from the default uncertainties
(``fastcable.uncertainty.UNCERTAINTY``: mass 1%, w 2%, EA 5%, anchors 5 mm,
attachments 2 mm, length offsets 2 mm), commands the nominal model's
catenary IK of ``--poses`` workspace poses, measures the truth's FK with
0.1 mm noise (and 0.2 mrad for full poses), and calibrates all 45 scalars
from the nominal model, with the uncertainties as the prior and without.
Printed per way, over the trials:

* the z-scores (error over reported standard deviation) of every scalar,
  and of those the data determine (``identifiable``): their spread and the
  fraction beyond 3 (a standard normal: 1 and 0.27%);
* the held-out position error of the identified model (40 new targets,
  against the noiseless truth; rows where its FK fails counted apart) and,
  every 10th trial, the paper's
  polynomial fitted to the same measurements;
* the time per calibration.

    python benches/calibration_trials.py --trials 100
    python benches/calibration_trials.py --trials 20 --full --no-data-only
"""

from __future__ import annotations

import argparse
import statistics
import time

import fastcable as fc
import numpy as np
from fastcable.calibration import calibrate
from fastcable.paper.compensation import polynomial_from_measurements
from fastcable.uncertainty import UNCERTAINTY, synthetic_measurements

NOISE_M = 1e-4
EVERY = ["mass", "w", "ea", "anchors", "attachments", "length_offsets"]


def trial(nom: fc.Manipulator, seed: int, n: int, full: bool, ways: dict[str, dict]) -> None:
    rng = np.random.default_rng(1000 + seed)
    syn = synthetic_measurements(nom, rng, n, full=full, noise_m=NOISE_M)
    truth, truth_of, offsets = syn.truth, syn.values, syn.offsets
    lengths, meas = syn.lengths, syn.measured
    q2 = fc.DEFAULT_WORKSPACE.sample(40, rng)
    c2 = nom.ik(q2, "catenary").lengths
    true2 = truth.fk(c2 + offsets, "catenary", guess=q2).poses[:, :3]
    for way, acc in ways.items():
        t0 = time.perf_counter()
        cal = calibrate(
            nom,
            lengths,
            meas,
            EVERY,
            prior=UNCERTAINTY if way == "prior" else None,
            orientation_scale_m=0.5,
        )
        acc["time"].append(time.perf_counter() - t0)
        for name in EVERY:
            z = np.ravel((np.asarray(cal.estimates[name]) - truth_of[name]) / cal.std[name])
            acc["z"] += list(z)
            acc["z_seen"] += list(z[np.ravel(cal.identifiable[name])])
        pred = cal.robot.fk(
            c2 + cal.estimates["length_offsets"], "catenary", guess=q2, on_error="mask"
        )
        err = pred.poses[:, :3] - true2
        ok = np.all(np.isfinite(err), axis=1)
        acc["failed"] += int(np.count_nonzero(~ok))
        acc["held"].append(float(np.sqrt(np.mean(np.sum(err[ok] ** 2, axis=1)))))
    if seed % 10 == 0:
        poly = polynomial_from_measurements(nom, lengths, meas)
        line = nom.ik(q2, "line")
        cmd = line.lengths + poly(line.span, line.height, line.H) + offsets
        reached = truth.fk(cmd, "catenary", guess=q2).poses[:, :3]
        err = reached - q2[:, :3]
        ways["prior"]["poly"].append(float(np.sqrt(np.mean(np.sum(err**2, axis=1)))))


def spread(z: list[float]) -> str:
    v = np.asarray(z)
    if v.size == 0:
        return "-"
    return f"{np.std(v):.2f} ({100 * np.mean(np.abs(v) > 3):.2f}% > 3, n = {v.size})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--poses", type=int, default=80, help="measured poses per trial")
    ap.add_argument("--full", action="store_true", help="measure full poses, not positions")
    ap.add_argument(
        "--no-data-only", action="store_true", help="skip the calibration without the prior"
    )
    args = ap.parse_args()
    nom = fc.fast_model()
    names = ["prior"] if args.no_data_only else ["prior", "data only"]
    ways = {
        w: {"z": [], "z_seen": [], "held": [], "time": [], "poly": [], "failed": 0} for w in names
    }
    for seed in range(args.trials):
        trial(nom, seed, args.poses, args.full, ways)
    what = "full poses" if args.full else "positions"
    print(f"FAST 40 m, every parameter, {args.trials} trials of {args.poses} {what}")
    print(
        "| | z spread, all scalars | z spread, identifiable | held-out RMS (median, max) "
        "| held-out FK failures | s / calibration (median, max) |"
    )
    print("|---|---|---|---|---|---|")
    for way, acc in ways.items():
        held = np.asarray(acc["held"]) * 1e3
        print(
            f"| {way} | {spread(acc['z'])} | {spread(acc['z_seen'])} "
            f"| {np.median(held):.3f} mm, {np.max(held):.3f} mm | {acc['failed']} "
            f"| {statistics.median(acc['time']):.2f} s, {max(acc['time']):.2f} s |"
        )
    poly = np.asarray(ways["prior"]["poly"]) * 1e3
    print(
        f"paper's polynomial fitted to the same measurements, held out: "
        f"{np.min(poly):.2f}-{np.max(poly):.2f} mm RMS ({poly.size} trials)"
    )


if __name__ == "__main__":
    main()
