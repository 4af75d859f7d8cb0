"""Manipulator configurations: dicts and TOML model files.

A configuration has the sections of a model file (the schema of
docs/spec.md, "General robots"; ``data/models/fast-40m.toml`` is the FAST
similarity model of the paper's Table 1). It is checked field by field and
read into a model by the core's schema reader (:func:`resolve`); unknown
keys, wrong types and impossible values raise ``ValueError`` naming the
field (and the file or dict). This module reads and writes the files and
applies :func:`fastcable.fast_model`'s keyword overrides.
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from fastcable import _core

__all__ = [
    "FAST_OVERRIDES",
    "fast_config",
    "load_toml",
    "model_config",
    "model_names",
    "resolve",
    "write_toml",
]

# fast_model's scalar overrides: name -> (section, key).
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


def resolve(raw: Mapping[str, Any], source: str = "config") -> _core.ModelFile:
    """Check a configuration and read it into a model.

    Parameters
    ----------
    raw : mapping
        The configuration's sections (numpy arrays and scalars allowed).
    source : str
        What it came from (a file's path, "config dict"), named in errors.

    Returns
    -------
    fastcable._core.ModelFile
        The core model (with its ``anchors`` and ``attachments``) and its
        arrays: ``platform_points``, ``attachment``, the per-cable ``ea``, ``w``, ``tension_min``,
        ``tension_max``, ``pulley_radius`` and ``damping``, ``mass``,
        ``gravity``, ``ground``, ``home`` and ``inertia``.

    Raises
    ------
    ValueError
        Naming ``source`` and the first section or field that is unknown,
        missing, of the wrong type or of an impossible value.
    """
    try:
        return _core.read_model(_plain(raw))
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None
    except RecursionError:
        raise ValueError(f"{source}: values nested deeper than any model's") from None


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
