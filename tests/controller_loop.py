"""A controller's zero-order hold written in Python over the ``Simulator``.

The reference for ``robot.simulate`` with a callable, whose loop runs in
Rust: each time of ``t`` reached under the last command and recorded, the
controller called with that state, its answer set by a run of no time (one
call into Rust for each interval and one to set each command). The tests
compare the two record for record; the dynamics bench times them side by
side.
"""

from __future__ import annotations

from collections.abc import Callable

import fastcable as fc
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Law = Callable[[float, Array, Array], Array]

#: The record's arrays the loop returns.
NAMES = ("poses", "velocities", "tension_platform", "tension_anchor", "energy")


def loop_in_python(
    robot: fc.Manipulator, t: Array, law: Law, start: Array, integrator: str
) -> dict[str, Array]:
    """The run of ``law`` on quasi-static catenary cables from rest at
    ``start`` (6,), its records' arrays by name (:data:`NAMES`)."""
    first = law(t[0], start, np.zeros(6))
    sim = fc._core.Simulator(
        robot._core,
        "catenary",
        start,
        np.zeros(6),
        first,
        segments=1,
        settle=False,
        **fc.dynamics._steps(None, None, None, integrator),
        start=float(t[0]),
        integrator=integrator,
    )
    zero = np.zeros((1, 6))
    records = [sim.run(t[:1], first[None, :], zero)]
    held = first
    for k in range(1, len(t)):
        records.append(sim.run(t[k : k + 1], held[None, :], zero))
        held = law(t[k], records[-1].poses[0], records[-1].velocities[0])
        sim.run(t[k : k + 1], held[None, :], zero)
    return {n: np.concatenate([getattr(r, n) for r in records]) for n in NAMES}
