"""Robots of the tests' own: redundant layouts with FAST's heavy cables."""

from __future__ import annotations

import fastcable as fc
import numpy as np


def heavy_ring(
    m: int,
    offset: float,
    dz: float,
    mass: float,
    limits: tuple[float, float] = (300.0, 1400.0),
) -> fc.Manipulator:
    """A redundant robot with FAST's heavy cables: m anchors on a 20 m circle
    at 18 m, attachments on the platform's 0.5 m circle turned by +-offset
    (rad) and raised by +-dz (m) in turn, a platform of `mass` (kg), tension
    `limits` (N)."""
    cables = []
    for i in range(m):
        theta = 2.0 * np.pi * i / m
        sign = 1.0 if i % 2 else -1.0
        a = theta + sign * offset
        cables.append(
            {
                "anchor_m": [20.0 * np.cos(theta), 20.0 * np.sin(theta), 18.0],
                "attachment_m": [0.5 * np.cos(a), 0.5 * np.sin(a), sign * dz],
            }
        )
    return fc.Manipulator.from_dict(
        {
            "model": {"name": f"heavy-ring-{m}"},
            "platform": {"mass_kg": mass},
            "cable": {
                "diameter_m": 0.008,
                "density_kg_per_m": 0.5145,
                "youngs_modulus_pa": 1.6e11,
                "tension_min_n": limits[0],
                "tension_max_n": limits[1],
            },
            "environment": {"gravity_m_per_s2": 9.81, "ground_z_m": 0.0},
            "solver": {"home_pose": [0.0, 0.0, 9.0, 0.0, 0.0, 0.0]},
            "cables": cables,
        }
    )
