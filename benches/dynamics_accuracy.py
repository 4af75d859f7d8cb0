"""The integrator's accuracy against its tolerances, and the steps it takes.

    python benches/dynamics_accuracy.py

FAST 40 m kicked 1 mm in x and z from rest, 5 s, lumped cables of 10
segments and quasi-static catenary cables (with the implicit integrator,
then the trigonometric one): at each (rtol, atol), the steps
taken (rejected), and the largest error of the platform's position over the
run against a run at rtol 1e-9 and atol 1e-12, in metres and as a share of
the motion (the largest displacement from the start). The table of the
dynamics guide.
"""

from __future__ import annotations

import fastcable as fc
import numpy as np

TOLERANCES = ((1e-3, 1e-6), (1e-4, 1e-7), (1e-5, 1e-8), (1e-6, 1e-9))
TRIGONOMETRIC = ((3e-2, 3e-5), (2e-2, 2e-5), (1e-2, 1e-5), (1e-3, 1e-6), (1e-4, 1e-7))


def main() -> None:
    robot = fc.fast_model()
    pose = robot.home
    lengths = robot.ik(pose).lengths
    kick = pose + np.array([1e-3, 0, 1e-3, 0, 0, 0])
    t = np.linspace(0.0, 5.0, 501)
    held = np.tile(lengths, (len(t), 1))
    cases = (
        ("lumped", 10, "implicit", TOLERANCES),
        ("catenary", None, "implicit", TOLERANCES),
        ("catenary", None, "trigonometric", TRIGONOMETRIC),
    )
    for cable, segments, integrator, tolerances in cases:
        exact = robot.simulate(
            t, held, cable, initial=kick, segments=segments, rtol=1e-9, atol=1e-12
        )
        motion = np.max(np.linalg.norm(exact.poses[:, :3] - kick[:3], axis=1))
        print(
            f"{cable}, {integrator} ({exact.steps} steps at rtol 1e-9, atol 1e-12; "
            f"a {motion * 1e3:.2f} mm motion)"
        )
        for rtol, atol in tolerances:
            sim = robot.simulate(
                t,
                held,
                cable,
                initial=kick,
                segments=segments,
                rtol=rtol,
                atol=atol,
                integrator=integrator,  # type: ignore[arg-type]
            )
            err = np.max(np.linalg.norm(sim.poses[:, :3] - exact.poses[:, :3], axis=1))
            print(
                f"  rtol {rtol:g}, atol {atol:g}: {sim.steps} steps ({sim.rejected} rejected), "
                f"error {err * 1e6:.3g} um, {100 * err / motion:.3g}% of the motion"
            )


if __name__ == "__main__":
    main()
