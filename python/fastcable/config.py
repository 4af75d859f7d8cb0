"""Manipulator configuration: dicts and TOML files, checked field by field.

A configuration has the sections of ``data/models/fast-40m.toml`` (the FAST
similarity model, the paper's Table 1). Its cables are laid out in one of
three ways:

* the parametric FAST layout (eqs. 18-19), from ``platform.radius_m``,
  ``towers.radius_m`` and ``towers.height_m``;
* a ``[geometry]`` section with explicit ``towers`` (m x 3),
  ``platform_points`` (k x 3) and ``attachment`` (m indices);
* ``[[cables]]`` tables, one per cable in order, each with ``anchor_m`` and
  ``attachment_m`` and optionally any ``[cable]`` key for that cable (the
  schema of docs/spec.md, "General robots").

``[cable]`` holds the defaults of every cable: ``ea_n`` or ``diameter_m``
with ``youngs_modulus_pa``; ``weight_n_per_m`` or ``density_kg_per_m``;
``tension_min_n`` (default 0) and ``tension_max_n`` (default: none);
``pulley = { radius_m = r }`` (default: none; the anchor is then the
pulley's entry point). Unknown
keys, wrong types and impossible values raise ``ValueError`` naming the
field (and the file).
"""

from __future__ import annotations

import copy
import math
import numbers
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "FAST_OVERRIDES",
    "ResolvedConfig",
    "fast_config",
    "load_toml",
    "model_config",
    "model_names",
    "resolve",
    "write_toml",
]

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
    "tension_min": ("cable", "tension_min_n"),
    "tension_max": ("cable", "tension_max_n"),
    "damping": ("cable", "damping_n_s"),
}
_CABLE_KEYS = {
    "diameter_m",
    "density_kg_per_m",
    "youngs_modulus_pa",
    "ea_n",
    "weight_n_per_m",
    "tension_min_n",
    "tension_max_n",
    "pulley",
    "damping_n_s",
}
_ALLOWED: dict[str, set[str]] = {
    "model": {"name", "description", "source"},
    "platform": {"mass_kg", "radius_m", "inertia_kg_m2"},
    "towers": {"radius_m", "height_m"},
    "cable": _CABLE_KEYS,
    "environment": {"gravity_m_per_s2", "ground_z_m"},
    "solver": {"home_pose"},
    "geometry": {"towers", "platform_points", "attachment"},
    # Read by the study (fastcable.workspace.workspace_from_config), not the model.
    "workspace": {"radius_m", "bottom_m", "crown_radius_m", "thickness_m", "tilt_deg", "center_m"},
    # Written by `fastcable calibrate` (what it fitted, the winches' length
    # offsets to add to commanded lengths), not read by the model.
    "calibration": {"parameters", "length_offsets_m", "residual_mm", "measurements", "prior"},
}
#: Geometry beyond 1000 km is no cable robot (and its forces leave floating point).
MAX_COORDINATE_M = 1e6
#: Keyword overrides accepted by :func:`fastcable.fast_model`.
FAST_OVERRIDES = (
    *_SCALARS,
    "inertia",
    "pulley_radius",
    "home",
    "towers",
    "platform_points",
    "attachment",
)


class ResolvedConfig:
    """A checked configuration with its derived quantities (SI units).

    Attributes
    ----------
    towers : (m, 3) ndarray
        Anchor points B_i (m), inertial frame, one per cable.
    platform_points : (k, 3) ndarray
        Distinct platform points a_j (m), platform frame.
    attachment : (m,) ndarray of int
        0-based platform point of each cable.
    attachments : (m, 3) ndarray
        Each cable's platform point, ``platform_points[attachment]``.
    ea, w : (m,) ndarray
        Axial stiffness EA0 (N) and weight per unstrained metre (N/m) of
        each cable.
    tension_min, tension_max : (m,) ndarray
        Tension limits (N); ``inf`` for no upper limit.
    mass, gravity : float
        Platform mass (kg) and g (m/s^2).
    inertia : (3, 3) ndarray or None
        The platform's inertia about its centre of mass in platform axes
        (kg m^2), from ``platform.inertia_kg_m2`` ([Ixx, Iyy, Izz] or a
        symmetric 3x3); None without one (no dynamics).
    damping : (m,) ndarray
        Each cable's axial damping BA (N s), ``damping_n_s`` (default 0).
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
        defaults = raw.get("cable", {})
        geometry = raw.get("geometry")
        cables = raw.get("cables")
        if cables is not None:
            for other in ("geometry", "towers"):
                if other in raw:
                    self._fail(other, None, "give either [[cables]] or this section, not both")
            if "radius_m" in raw.get("platform", {}):
                self._fail("platform.radius_m", None, "the parametric layout needs no [[cables]]")
            self._cables(cables)
            props = [(f"cables[{i}]", {**defaults, **c}, c) for i, c in enumerate(cables)]
        elif geometry is None:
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
            self.towers = self._array("geometry", "towers", (-1, 3))
            if len(self.towers) < 6:
                self._fail(
                    "geometry.towers",
                    self.towers.tolist(),
                    "a 6-DOF platform needs at least 6 cables (rows)",
                )
            self.platform_points = self._array("geometry", "platform_points", (-1, 3))
            for name, a in (("towers", self.towers), ("platform_points", self.platform_points)):
                if np.any(np.abs(a) > MAX_COORDINATE_M):
                    self._fail(f"geometry.{name}", a.tolist(), "coordinates must be within +-1e6 m")
            m = len(self.towers)
            att = self._array("geometry", "attachment", (m,))
            if (
                np.any(att != np.round(att))
                or np.any(att < 0)
                or np.any(att >= len(self.platform_points))
            ):
                self._fail(
                    "geometry.attachment", att.tolist(), "must be indices of platform_points"
                )
            self.attachment = att.astype(np.int64)
        m = len(self.towers)
        if m < 6:
            self._fail("cables", m, "a 6-DOF platform needs at least 6 cables")
        for k in range(m):
            if np.any(np.all(self.towers[:k] == self.towers[k], axis=1)):
                field = f"cables[{k}].anchor_m" if cables is not None else "geometry.towers"
                self._fail(field, self.towers[k].tolist(), "two anchor points (towers) coincide")
        if cables is None:
            props = [("cable", dict(defaults), defaults)] * m
        self.attachments = self.platform_points[self.attachment]
        values = [self._cable_properties(where, merged, own) for where, merged, own in props]
        self.ea, self.w, self.tension_min, self.tension_max, self.pulley_radius, self.damping = (
            np.array(column, dtype=np.float64) for column in zip(*values, strict=True)
        )
        self.inertia = self._inertia()
        self.home = self._array("solver", "home_pose", (6,))
        self.ground = (
            self._number("environment", "ground_z_m")
            if "ground_z_m" in raw.get("environment", {})
            else -math.inf
        )

    def _cables(self, cables: object) -> None:
        """Anchors and attachments of ``[[cables]]`` tables."""
        if not isinstance(cables, list) or not all(isinstance(c, Mapping) for c in cables):
            self._fail("cables", cables, "must be a list of tables ([[cables]])")
            return
        towers: list[Float] = []
        points: list[Float] = []
        for i, c in enumerate(cables):
            for key in c:
                if key not in _CABLE_KEYS | {"anchor_m", "attachment_m"}:
                    self._fail(f"cables[{i}].{key}", c[key], "unknown field")
            for key, out in (("anchor_m", towers), ("attachment_m", points)):
                a = self._vector(c.get(key), f"cables[{i}].{key}")
                if np.any(np.abs(a) > MAX_COORDINATE_M):
                    self._fail(
                        f"cables[{i}].{key}", a.tolist(), "coordinates must be within +-1e6 m"
                    )
                out.append(a)
        self.towers = np.array(towers).reshape(-1, 3)
        self.platform_points = np.array(points).reshape(-1, 3)
        self.attachment = np.arange(len(points), dtype=np.int64)

    def _vector(self, v: object, field: str) -> Float:
        if v is None:
            self._fail(field, None, "missing")
        try:
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            self._fail(field, v, "must be an array of numbers")
            raise
        if a.shape != (3,):
            self._fail(field, v, "must have 3 coordinates")
        if not np.all(np.isfinite(a)):
            self._fail(field, v, "must be finite")
        return a

    def _cable_properties(
        self, where: str, merged: Mapping[str, Any], own: Mapping[str, Any]
    ) -> tuple[float, float, float, float, float, float]:
        """EA, w, the tension limits, the pulley radius and the damping of one cable: its own keys over the defaults."""

        def number(key: str, *, positive: bool = False, default: float | None = None) -> float:
            field = f"{where}.{key}" if key in own else f"cable.{key}"
            if key not in merged:
                if default is not None:
                    return default
                self._fail(field, None, "missing")
            return self._value(merged[key], field, positive=positive)

        # A cable's own keys decide how its EA (or w) is given; else the defaults'.
        ea_keys = own if {"ea_n", "diameter_m", "youngs_modulus_pa"} & set(own) else merged
        if "ea_n" in ea_keys:
            if {"diameter_m", "youngs_modulus_pa"} & set(ea_keys):
                self._fail(
                    f"{where}.ea_n",
                    ea_keys["ea_n"],
                    "give ea_n or diameter_m with youngs_modulus_pa, not both",
                )
            ea = number("ea_n", positive=True)
        else:
            d = number("diameter_m", positive=True)
            e = number("youngs_modulus_pa", positive=True)
            ea = e * math.pi * d * d / 4.0
            if not (math.isfinite(ea) and ea > 0):
                self._fail(
                    f"{where}.diameter_m and youngs_modulus_pa",
                    (d, e),
                    "give an axial stiffness E pi d^2 / 4 beyond floating point range",
                )
        w_keys = own if {"weight_n_per_m", "density_kg_per_m"} & set(own) else merged
        if "weight_n_per_m" in w_keys:
            if "density_kg_per_m" in w_keys:
                self._fail(
                    f"{where}.weight_n_per_m",
                    w_keys["weight_n_per_m"],
                    "give weight_n_per_m or density_kg_per_m, not both",
                )
            w = number("weight_n_per_m", positive=True)
        else:
            rho = number("density_kg_per_m", positive=True)
            w = rho * self.gravity
            if not (math.isfinite(w) and w > 0):
                self._fail(
                    f"{where}.density_kg_per_m and environment.gravity_m_per_s2",
                    (rho, self.gravity),
                    "give a weight rho g beyond floating point range",
                )
        t_min = number("tension_min_n", default=0.0)
        if t_min < 0:
            self._fail(f"{where}.tension_min_n", t_min, "must be >= 0")
        t_max = math.inf
        if "tension_max_n" in merged:
            t_max = number("tension_max_n", positive=True)
            if t_max <= t_min:
                self._fail(f"{where}.tension_max_n", t_max, "must exceed tension_min_n")
        radius = 0.0
        if "pulley" in merged:
            pulley = merged["pulley"]
            field = f"{where}.pulley" if "pulley" in own else "cable.pulley"
            if not isinstance(pulley, Mapping) or set(pulley) != {"radius_m"}:
                self._fail(field, pulley, "must be a table { radius_m = ... }")
            radius = self._value(pulley["radius_m"], f"{field}.radius_m")
            if radius < 0:
                self._fail(f"{field}.radius_m", radius, "must be >= 0")
        damping = number("damping_n_s", default=0.0)
        if damping < 0:
            field = f"{where}.damping_n_s" if "damping_n_s" in own else "cable.damping_n_s"
            self._fail(field, damping, "must be >= 0")
        return ea, w, t_min, t_max, radius, damping

    def _inertia(self) -> Float | None:
        """``platform.inertia_kg_m2`` as a symmetric positive definite 3x3, or None."""
        field = "platform.inertia_kg_m2"
        if "inertia_kg_m2" not in self.raw.get("platform", {}):
            return None
        v = self.raw["platform"]["inertia_kg_m2"]
        try:
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            self._fail(field, v, "must be [Ixx, Iyy, Izz] or a 3x3 array of numbers")
            raise
        if a.shape == (3,):
            a = np.diag(a)
        if a.shape != (3, 3):
            self._fail(field, v, "must be [Ixx, Iyy, Izz] or a 3x3 array of numbers")
        if not np.all(np.isfinite(a)):
            self._fail(field, v, "must be finite")
        if np.max(np.abs(a - a.T)) > 1e-9 * np.max(np.abs(a)):
            self._fail(field, v, "must be symmetric")
        if np.max(np.abs(a)) == 0 or np.min(np.linalg.eigvalsh((a + a.T) / 2)) <= 0:
            self._fail(field, v, "must be positive definite")
        out: Float = (a + a.T) / 2
        return out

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
        return self._value(v, field, positive=positive)

    def _value(self, v: Any, field: str, *, positive: bool = False) -> float:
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
        if section == "cables":
            continue  # a list of tables, checked cable by cable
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


def _plain(value: Any) -> Any:
    """``value`` with numpy arrays, numpy scalars and tuples as lists and Python numbers."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


_NUMBER = r"[+-]?(?:inf|nan|[0-9][0-9_]*(?:\.[0-9_]*)?(?:[eE][+-]?[0-9_]+)?|true|false)"
#: An array of numbers as tomli_w writes it, one element and its comma a line.
_ARRAY = re.compile(rf"\[\n((?:[ ]*{_NUMBER},\n)+)[ ]*\]")


def _one_line(match: re.Match[str]) -> str:
    items = [line.strip().removesuffix(",") for line in match.group(1).splitlines()]
    return "[" + ", ".join(items) + "]"


def write_toml(config: Mapping[str, Any], path: str | Path) -> None:
    """Write a configuration as a model file that :func:`load_toml` reads back.

    Parameters
    ----------
    config : mapping
        A configuration (the schema of docs/spec.md, "General robots"),
        such as ``Manipulator.config``. numpy arrays and scalars are
        written as TOML arrays and numbers.
    path : str or Path
        The file to write (replaced if it exists).

    Notes
    -----
    Every float is written with its shortest repr, so reading the file
    back gives the same doubles and the same robot. Comments of a file the
    configuration came from are not kept (the dict has none).
    """
    import tomli_w

    plain = _plain(config)
    text = tomli_w.dumps(plain)
    # tomli_w puts every array element on a line of its own; a vector reads
    # better on one. Strings are written on one line, so "[" then a newline
    # only opens an array, and the check below keeps the compact text only
    # where it reads back as the same data.
    compact = _ARRAY.sub(_one_line, text)
    if tomllib.loads(compact) == tomllib.loads(text):
        text = compact
    Path(path).write_text(text, encoding="utf-8")


#: The name of the FAST 40 m similarity model among the shipped ones.
FAST_MODEL = "fast-40m"


def model_names() -> list[str]:
    """The names of the shipped models, the files of ``data/models``."""
    shipped = resources.files("fastcable").joinpath("data/models")
    return sorted(
        p.name.removesuffix(".toml") for p in shipped.iterdir() if p.name.endswith(".toml")
    )


def model_config(name: str) -> tuple[dict[str, Any], str]:
    """A shipped model's configuration (a fresh copy) and its source name."""
    known = model_names()
    if not isinstance(name, str) or name not in known:
        raise ValueError(f"unknown model {name!r} (shipped: {', '.join(known)})")
    path = f"data/models/{name}.toml"
    text = resources.files("fastcable").joinpath(path).read_text(encoding="utf-8")
    return tomllib.loads(text), path


def fast_config() -> dict[str, Any]:
    """The FAST 40 m similarity model's configuration (a fresh copy)."""
    return model_config(FAST_MODEL)[0]


def resolve(raw: Mapping[str, Any], source: str = "config") -> ResolvedConfig:
    """Check a configuration dict and derive the model's arrays."""
    _check_keys(raw, source)
    return ResolvedConfig(copy.deepcopy(dict(raw)), source)


def with_overrides(raw: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Apply :func:`fastcable.fast_model` keyword overrides to a configuration."""
    out = copy.deepcopy(raw)
    for name, value in overrides.items():
        if name == "ground" and value is None:
            # No ground: catenary IK then accepts any sag.
            out.get("environment", {}).pop("ground_z_m", None)
        elif name == "inertia":
            if value is None:
                out.get("platform", {}).pop("inertia_kg_m2", None)
            else:
                out.setdefault("platform", {})["inertia_kg_m2"] = np.asarray(value, float).tolist()
        elif name == "pulley_radius":
            out.setdefault("cable", {})["pulley"] = {"radius_m": value}
        elif name in _SCALARS:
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
