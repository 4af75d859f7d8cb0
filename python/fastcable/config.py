"""Manipulator configuration: dicts and TOML files, checked field by field.

A configuration has the sections of ``data/fast.toml`` (the embedded FAST
similarity model, the paper's Table 1). The parametric FAST layout (eqs.
18-19) is built from ``platform.radius_m``, ``towers.radius_m`` and
``towers.height_m``; a ``[geometry]`` section with explicit ``towers`` (6x3),
``platform_points`` (kx3) and ``attachment`` (6 indices) replaces it for any
other six-cable layout. Unknown keys, wrong types and impossible values raise
``ValueError`` naming the field (and the file).
"""

from __future__ import annotations

import copy
import math
import numbers
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["FAST_OVERRIDES", "ResolvedConfig", "fast_config", "load_toml", "resolve"]

Float = npt.NDArray[np.float64]

# field -> (section, key): every leaf a configuration may hold.
_SCALARS: dict[str, tuple[str, str]] = {
    "mass": ("platform", "mass_kg"),
    "platform_radius": ("platform", "radius_m"),
    "tower_radius": ("towers", "radius_m"),
    "tower_height": ("towers", "height_m"),
    "cable_diameter": ("cable", "diameter_m"),
    "cable_density": ("cable", "density_kg_per_m"),
    "youngs_modulus": ("cable", "youngs_modulus_pa"),
    "gravity": ("environment", "gravity_m_per_s2"),
    "ground": ("environment", "ground_z_m"),
}
_ALLOWED: dict[str, set[str]] = {
    "platform": {"mass_kg", "radius_m"},
    "towers": {"radius_m", "height_m"},
    "cable": {"diameter_m", "density_kg_per_m", "youngs_modulus_pa"},
    "environment": {"gravity_m_per_s2", "ground_z_m"},
    "solver": {"home_pose"},
    "geometry": {"towers", "platform_points", "attachment"},
}
#: Geometry beyond 1000 km is no cable robot (and its forces leave floating point).
MAX_COORDINATE_M = 1e6
#: Keyword overrides accepted by :func:`fastcable.fast_model`.
FAST_OVERRIDES = (*_SCALARS, "home", "towers", "platform_points", "attachment")


class ResolvedConfig:
    """A checked configuration with its derived quantities (SI units).

    Attributes
    ----------
    towers : (6, 3) ndarray
        Tower points B_i (m), inertial frame.
    platform_points : (k, 3) ndarray
        Platform points a_j (m), platform frame.
    attachment : (6,) ndarray of int
        0-based platform point of each cable.
    ea, w : (6,) ndarray
        Axial stiffness EA0 = E pi d^2 / 4 (N) and weight per unstrained metre
        rho g (N/m) of each cable.
    mass, gravity : float
        Platform mass (kg) and g (m/s^2).
    home : (6,) ndarray
        FK's default starting pose.
    ground : float
        Height of the ground (m); catenary IK refuses poses whose cables
        would sag below it. ``-inf`` when the configuration has none.
    raw : dict
        The configuration as given, sections and keys.
    """

    def __init__(self, raw: dict[str, Any], source: str) -> None:
        self.raw = raw
        self.source = source
        get = self._number
        self.mass = get("platform", "mass_kg", positive=True)
        self.gravity = get("environment", "gravity_m_per_s2", positive=True)
        d = get("cable", "diameter_m", positive=True)
        rho = get("cable", "density_kg_per_m", positive=True)
        e = get("cable", "youngs_modulus_pa", positive=True)
        ea = e * math.pi * d * d / 4.0
        if not (math.isfinite(ea) and ea > 0):
            self._fail(
                "cable.diameter_m and cable.youngs_modulus_pa",
                (d, e),
                "give an axial stiffness E pi d^2 / 4 beyond floating point range",
            )
        if not (math.isfinite(rho * self.gravity) and rho * self.gravity > 0):
            self._fail(
                "cable.density_kg_per_m and environment.gravity_m_per_s2",
                (rho, self.gravity),
                "give a weight rho g beyond floating point range",
            )
        self.ea = np.full(6, ea)
        self.w = np.full(6, rho * self.gravity)
        self.home = self._array("solver", "home_pose", (6,))
        self.ground = (
            self._number("environment", "ground_z_m")
            if "ground_z_m" in raw.get("environment", {})
            else -math.inf
        )
        geometry = raw.get("geometry")
        if geometry is None:
            ra = self._within(get("platform", "radius_m", positive=True), "platform.radius_m")
            rb = self._within(get("towers", "radius_m", positive=True), "towers.radius_m")
            hb = self._within(get("towers", "height_m"), "towers.height_m")
            i = np.arange(6)
            self.towers = np.stack(
                [rb * np.cos(i * np.pi / 3), rb * np.sin(i * np.pi / 3), np.full(6, hb)], axis=1
            )
            j = np.arange(1, 4)
            a = (4 * j - 3) * np.pi / 6
            self.platform_points = np.stack([ra * np.cos(a), ra * np.sin(a), np.zeros(3)], axis=1)
            self.attachment = np.array([0, 0, 1, 1, 2, 2], dtype=np.int64)
        else:
            self.towers = self._array("geometry", "towers", (6, 3))
            self.platform_points = self._array("geometry", "platform_points", (-1, 3))
            for name, a in (("towers", self.towers), ("platform_points", self.platform_points)):
                if np.any(np.abs(a) > MAX_COORDINATE_M):
                    self._fail(f"geometry.{name}", a.tolist(), "coordinates must be within +-1e6 m")
            att = self._array("geometry", "attachment", (6,))
            if (
                np.any(att != np.round(att))
                or np.any(att < 0)
                or np.any(att >= len(self.platform_points))
            ):
                self._fail(
                    "geometry.attachment", att.tolist(), "must be indices of platform_points"
                )
            self.attachment = att.astype(np.int64)

    def _within(self, x: float, field: str) -> float:
        if abs(x) > MAX_COORDINATE_M:
            self._fail(field, x, "must be within +-1e6 m")
        return x

    def _fail(self, field: str, value: object, why: str) -> None:
        raise ValueError(f"{self.source}: field {field} = {value!r}: {why}")

    def _number(self, section: str, key: str, *, positive: bool = False) -> float:
        field = f"{section}.{key}"
        try:
            v = self.raw[section][key]
        except KeyError:
            self._fail(field, None, "missing")
            raise  # unreachable: _fail raises
        if isinstance(v, np.ndarray) and v.ndim == 0:
            v = v.item()
        if isinstance(v, bool | np.bool_) or not isinstance(v, numbers.Real):
            self._fail(field, v, "must be a number")
        try:
            x = float(v)
        except OverflowError:
            self._fail(field, v, "must be finite")
            raise
        if not math.isfinite(x) or (positive and x <= 0):
            self._fail(field, v, "must be finite and > 0" if positive else "must be finite")
        return x

    def _array(self, section: str, key: str, shape: tuple[int, ...]) -> Float:
        field = f"{section}.{key}"
        try:
            v = self.raw[section][key]
        except KeyError:
            self._fail(field, None, "missing")
            raise
        try:
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            self._fail(field, v, "must be an array of numbers")
            raise
        ok = a.ndim == len(shape) and all(s in (-1, n) for s, n in zip(shape, a.shape, strict=True))
        if not ok or a.size == 0:
            self._fail(field, v, f"must have shape {shape}".replace("-1", "k"))
        if not np.all(np.isfinite(a)):
            self._fail(field, v, "must be finite")
        return a


def _check_keys(raw: Mapping[str, Any], source: str) -> None:
    for section, body in raw.items():
        if section not in _ALLOWED:
            raise ValueError(f"{source}: unknown section {section!r} (known: {sorted(_ALLOWED)})")
        if not isinstance(body, Mapping):
            raise ValueError(f"{source}: section {section!r} must be a table")
        for key in body:
            if key not in _ALLOWED[section]:
                raise ValueError(
                    f"{source}: unknown field {section}.{key} (known: {sorted(_ALLOWED[section])})"
                )


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a configuration TOML file (checked by :func:`resolve`)."""
    p = Path(path)
    try:
        with p.open("rb") as f:
            return tomllib.load(f)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{p}: not valid TOML: {exc}") from None


def fast_config() -> dict[str, Any]:
    """The embedded FAST similarity model (a fresh copy)."""
    text = resources.files("fastcable").joinpath("data/fast.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def resolve(raw: Mapping[str, Any], source: str = "config") -> ResolvedConfig:
    """Check a configuration dict and derive the model's arrays."""
    _check_keys(raw, source)
    return ResolvedConfig(copy.deepcopy(dict(raw)), source)


def with_overrides(raw: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Apply :func:`fastcable.fast_model` keyword overrides to a configuration."""
    out = copy.deepcopy(raw)
    for name, value in overrides.items():
        if name in _SCALARS:
            section, key = _SCALARS[name]
            out.setdefault(section, {})[key] = value
        elif name in ("home", "towers", "platform_points", "attachment"):
            try:
                values = np.asarray(value, dtype=float)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(
                    f"override {name} = {value!r}: must be an array of numbers"
                ) from None
            if name == "home":
                out.setdefault("solver", {})["home_pose"] = values.tolist()
            else:
                out.setdefault("geometry", {})[name] = values.tolist()
        else:
            raise ValueError(f"unknown override {name!r} (known: {', '.join(FAST_OVERRIDES)})")
    geometry = out.get("geometry")
    if geometry is not None and set(geometry) != {"towers", "platform_points", "attachment"}:
        missing = {"towers", "platform_points", "attachment"} - set(geometry)
        raise ValueError(f"explicit geometry also needs {sorted(missing)}")
    return out
