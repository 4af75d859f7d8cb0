"""Import CASPR's single-body spatial models as fastcable configurations.

CASPR (github.com/darwinlau/CASPR) describes a robot in two XML files: the
bodies file (links, their joints, mass, centre of mass and inertia) and the
cables file (one or more cable sets, each cable with its force limits and
the points it is attached to). This module reads the models fastcable can
represent: one rigid link on a ``SPATIAL_EULER_XYZ`` joint to the base
(link 0), and ``cable_ideal`` cables of one segment from the base to the
link. Anything else raises ``ValueError`` naming the file and the element.

How CASPR's quantities map onto fastcable's (both with SI units):

* CASPR's link frame has its origin at the joint point P; fastcable's
  platform frame has its origin at the centre of mass G, with the same
  axes. A point given relative to the joint (``attachment_reference=
  "joint"``) is therefore moved by ``-com_location``; one given relative to
  the centre of mass (``"com"``) is kept. The subtraction is done in
  decimal arithmetic on the file's digits, so an attachment of the file
  becomes the nearest double to its exact decimal difference.
* CASPR's joint coordinates ``q = [x, y, z, a, b, g]`` place P at
  ``parent_location + [x, y, z]`` and rotate the link by
  ``R = Rx(a) @ Ry(b) @ Rz(g)``. fastcable's pose places G and uses
  ``R = Rz(gamma) @ Ry(beta) @ Rx(alpha)`` (docs/spec.md). The two rotation
  matrices are the same matrix, written with other angles: at zero
  rotation the angles coincide and the poses differ by the centre of mass
  only; in general :func:`pose_from_caspr` and :func:`pose_to_caspr`
  convert.
* CASPR's ``<inertia>`` gives Ixx, Iyy, Izz, Ixy, Ixz, Iyz, and CASPR builds
  the tensor ``[[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]`` from
  them: the off-diagonal numbers are the tensor's entries
  (``inertia_products="tensor"``, the default, the model CASPR simulates).
  Some files copy CAD products of inertia (+integral of x y dm) instead, the
  negatives of those entries; ``inertia_products="cad"`` reads them so.
  CoGiRo's file is one (see ``data/models/cogiro.toml``). With
  ``ref="joint"`` the tensor is moved to the centre of mass by the
  parallel-axis theorem, as CASPR does.
* ``force_min`` and ``force_max`` become ``tension_min_n`` and
  ``tension_max_n`` (an infinite ``force_max`` is no upper limit). CASPR's
  ideal cables are massless and rigid: their stiffness and weight, and any
  other ``[cable]`` key, come from the caller's ``cable`` mapping.
* Gravity is CASPR's 9.81 m/s^2; CASPR has no ground, so neither has the
  configuration. ``[solver] home_pose`` is the file's ``q_initial``,
  converted.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import Any, Literal, NoReturn

import numpy as np
import numpy.typing as npt

__all__ = ["caspr_config", "pose_from_caspr", "pose_to_caspr"]

Float = npt.NDArray[np.float64]
InertiaProducts = Literal["tensor", "cad"]

#: CASPR's gravitational acceleration (SystemModel.GRAVITY_CONSTANT), m/s^2.
CASPR_GRAVITY = 9.81
_JOINT = "SPATIAL_EULER_XYZ"


class _File:
    """One parsed CASPR XML file, with errors that name it and the element."""

    def __init__(self, path: str | Path, root_tag: str) -> None:
        self.path = Path(path)
        try:
            self.root = ET.parse(self.path).getroot()
        except ET.ParseError as exc:
            raise ValueError(f"{self.path}: not valid XML: {exc}") from None
        if self.root.tag != root_tag:
            self.fail(self.root, f"the root element must be <{root_tag}>")

    def fail(self, element: ET.Element | str, why: str) -> NoReturn:
        where = element if isinstance(element, str) else _describe(element)
        raise ValueError(f"{self.path}: {where}: {why}")

    def child(self, element: ET.Element, tag: str) -> ET.Element:
        found = element.find(tag)
        if found is None:
            self.fail(element, f"missing <{tag}>")
        return found

    def text(self, element: ET.Element, tag: str) -> str:
        node = self.child(element, tag)
        text = (node.text or "").strip()
        if not text:
            self.fail(node, "empty")
        return text

    def decimals(self, text: str, where: ET.Element | str, n: int) -> list[Decimal]:
        """``n`` numbers separated by blanks or commas, exactly as written."""
        parts = [p for p in re.split(r"[\s,;]+", text.strip().strip("[]")) if p]
        try:
            values = [Decimal(p) for p in parts]
        except InvalidOperation:
            values = []
        if len(values) != n or not all(v.is_finite() for v in values):
            self.fail(where, f"expected {n} finite numbers, got {text!r}")
        return values

    def number(self, element: ET.Element, tag: str) -> float:
        text = self.text(element, tag)
        try:
            return float(text)
        except ValueError:
            self.fail(self.child(element, tag), f"not a number: {text!r}")

    def vector(self, element: ET.Element, tag: str) -> list[Decimal]:
        return self.decimals(self.text(element, tag), self.child(element, tag), 3)


def _describe(element: ET.Element) -> str:
    """``<tag name="..." ...>``, the attributes that identify an element."""
    keys = ("num", "name", "id", "type", "ref", "attachment_reference")
    attrs = "".join(f' {k}="{element.attrib[k]}"' for k in keys if k in element.attrib)
    return f"<{element.tag}{attrs}>"


class _Body:
    """The one link of a CASPR bodies file, in CASPR's terms (joint frame)."""

    def __init__(self, path: str | Path) -> None:
        f = _File(path, "bodies_system")
        self.file = f
        links = f.child(f.root, "links")
        items = list(links)
        if len(items) != 1:
            f.fail(
                links,
                f"{len(items)} links; fastcable reads single-body models (one <link_rigid>)",
            )
        link = items[0]
        if link.tag != "link_rigid":
            f.fail(link, "unsupported link type (fastcable reads one <link_rigid>)")
        self.name = link.get("name", "")
        if link.get("num", "1").strip() != "1":
            f.fail(link, 'the only link must be num="1"')
        joint = f.child(link, "joint")
        kind = joint.get("type", "")
        if kind != _JOINT:
            f.fail(joint, f"unsupported joint type {kind!r} (fastcable reads {_JOINT})")
        q = joint.get("q_initial")
        if q is None:
            f.fail(joint, "missing attribute q_initial")
        self.q_digits = f.decimals(q, f"{_describe(joint)} q_initial", 6)
        self.q_initial = np.array(self.q_digits, dtype=np.float64)
        physical = f.child(link, "physical")
        self.mass = f.number(physical, "mass")
        if not (math.isfinite(self.mass) and self.mass > 0):
            f.fail(f.child(physical, "mass"), f"must be finite and > 0, got {self.mass!r}")
        self.com = f.vector(physical, "com_location")
        inertia = f.child(physical, "inertia")
        self.inertia_ref = inertia.get("ref", "")
        if self.inertia_ref not in ("com", "joint"):
            f.fail(inertia, 'ref must be "com" or "joint"')
        self.inertia_numbers = {
            k: f.number(inertia, k) for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
        }
        parent = f.child(link, "parent")
        if f.text(parent, "num") != "0":
            f.fail(parent, "the link's parent must be the base, <num>0</num>")
        self.parent_digits = f.vector(parent, "location")
        self.parent_location = np.array(self.parent_digits, dtype=np.float64)

    def home(self) -> Float:
        """``q_initial`` as a fastcable pose, its centre of mass summed in decimal.

        At zero rotation the centre of mass is ``parent + [x, y, z] + com``
        exactly: summing the file's digits before rounding gives the double
        nearest to it (``2.264``, not ``2.0 + 0.264 = 2.2640000000000002``).
        """
        q = self.q_initial
        pose = _from_caspr(self, q)
        digits = zip(self.parent_digits, self.q_digits[:3], self.com, strict=True)
        exact = np.array([float(p + x + c) for p, x, c in digits])
        com = np.array(self.com, dtype=np.float64)
        rotation = _rx(q[3]) @ _ry(q[4]) @ _rz(q[5])
        pose[:3] = exact + (rotation @ com - com)
        return pose

    def inertia(self, products: InertiaProducts) -> Float:
        """The inertia tensor about the centre of mass, link axes (kg m^2), (3, 3)."""
        if products not in ("tensor", "cad"):
            raise ValueError(f"inertia_products={products!r}: must be 'tensor' or 'cad'")
        n = self.inertia_numbers
        sign = 1.0 if products == "tensor" else -1.0
        xy, xz, yz = (sign * n[k] for k in ("Ixy", "Ixz", "Iyz"))
        tensor = np.array(
            [[n["Ixx"], xy, xz], [xy, n["Iyy"], yz], [xz, yz, n["Izz"]]], dtype=np.float64
        )
        if self.inertia_ref == "joint":
            r = np.array(self.com, dtype=np.float64)
            tensor = tensor - self.mass * (float(r @ r) * np.eye(3) - np.outer(r, r))
        return tensor


def _cable_set(f: _File, cable_set: str | None) -> ET.Element:
    """The cable set chosen by id, else the file's ``default_cable_set``, else its only one."""
    sets = [s for s in f.root if s.tag == "cable_set"]
    ids = [s.get("id", "") for s in sets]
    wanted = cable_set if cable_set is not None else f.root.get("default_cable_set")
    if wanted is None:
        if len(sets) != 1:
            f.fail(f.root, f"no default_cable_set and {len(sets)} cable sets; pick one of {ids}")
        return sets[0]
    for s in sets:
        if s.get("id") == wanted:
            return s
    f.fail(f.root, f"no <cable_set id={wanted!r}> (the file has {ids})")


def _cable(f: _File, cable: ET.Element, com: list[Decimal]) -> dict[str, Any]:
    """One ``cable_ideal`` as a ``[[cables]]`` table (without its limits)."""
    reference = cable.get("attachment_reference", "")
    if reference not in ("joint", "com"):
        f.fail(cable, 'attachment_reference must be "joint" or "com"')
    points = [a for a in f.child(cable, "attachments") if a.tag == "attachment"]
    links = [f.text(a, "link") for a in points]
    if sorted(links) != ["0", "1"]:
        f.fail(
            cable,
            f"attachments on links {links}; fastcable reads one segment, "
            "from the base (link 0) to the platform (link 1)",
        )
    anchor = points[links.index("0")]
    attachment = points[links.index("1")]
    on_link = f.vector(attachment, "location")
    if reference == "joint":
        on_link = [p - c for p, c in zip(on_link, com, strict=True)]
    return {
        "anchor_m": [float(v) for v in f.vector(anchor, "location")],
        "attachment_m": [float(v) for v in on_link],
    }


def _limits(f: _File, cable: ET.Element) -> tuple[float, float]:
    props = f.child(cable, "properties")
    low, high = f.number(props, "force_min"), f.number(props, "force_max")
    if not (math.isfinite(low) and low >= 0):
        f.fail(f.child(props, "force_min"), f"must be finite and >= 0, got {low!r}")
    if math.isnan(high) or high <= low:
        f.fail(f.child(props, "force_max"), f"must exceed force_min, got {high!r}")
    return low, high


_EA_KEYS = ("ea_n", "diameter_m", "youngs_modulus_pa")
_W_KEYS = ("weight_n_per_m", "density_kg_per_m")


def _check_cable_argument(cable: Mapping[str, Any]) -> dict[str, Any]:
    if not isinstance(cable, Mapping):
        raise ValueError(f"cable={cable!r}: must be a mapping of [cable] keys")
    keys = set(cable)
    if "ea_n" not in keys and not {"diameter_m", "youngs_modulus_pa"} <= keys:
        raise ValueError(
            "cable=: CASPR's ideal cables have no stiffness; give ea_n, "
            "or diameter_m with youngs_modulus_pa"
        )
    if not set(_W_KEYS) & keys:
        raise ValueError(
            "cable=: CASPR's ideal cables have no weight; give weight_n_per_m or density_kg_per_m"
        )
    clash = keys & {"tension_min_n", "tension_max_n"}
    if clash:
        raise ValueError(
            f"cable=: {sorted(clash)} come from the cables file's force_min and force_max; "
            "change them in the configuration this returns"
        )
    return dict(cable)


def caspr_config(
    bodies_xml: str | Path,
    cables_xml: str | Path,
    cable: Mapping[str, Any],
    *,
    cable_set: str | None = None,
    name: str | None = None,
    inertia_products: InertiaProducts = "tensor",
) -> dict[str, Any]:
    """A fastcable configuration from a CASPR bodies file and cables file.

    Parameters
    ----------
    bodies_xml : str or Path
        CASPR's ``*_bodies.xml``: one ``<link_rigid>`` with a
        ``SPATIAL_EULER_XYZ`` joint to the base.
    cables_xml : str or Path
        CASPR's ``*_cables.xml``: ``<cable_ideal>`` cables, each attached
        once to the base (link 0, its anchor) and once to the link (link 1).
    cable : mapping
        The ``[cable]`` table (docs/spec.md): at least the stiffness
        (``ea_n`` in N, or ``diameter_m`` in m with ``youngs_modulus_pa``
        in Pa) and the weight (``weight_n_per_m`` in N/m or
        ``density_kg_per_m`` in kg/m), which CASPR's ideal cables lack; any
        other ``[cable]`` key but the tension limits (``pulley``,
        ``damping_n_s``).
    cable_set : str, optional
        The id of the ``<cable_set>`` to read; by default the file's
        ``default_cable_set`` (or its only set).
    name : str, optional
        ``[model] name``; by default the bodies file's name without
        ``_bodies.xml``.
    inertia_products : {"tensor", "cad"}
        How to read ``Ixy``, ``Ixz``, ``Iyz``: as the tensor's off-diagonal
        entries, as CASPR does ("tensor"), or as CAD products of inertia,
        the entries' negatives ("cad").

    Returns
    -------
    dict
        The configuration: ``[model]``, ``[platform]`` (``mass_kg``,
        ``inertia_kg_m2`` (3, 3) about the centre of mass), ``[cable]``
        (``cable`` and the tension limits when every cable shares them),
        ``[environment]`` (CASPR's gravity, no ground), ``[solver]``
        (``home_pose``, the file's ``q_initial`` converted, (6,)) and one
        ``[[cables]]`` table per cable in the file's order (``anchor_m``
        (3,) in the base frame, ``attachment_m`` (3,) in the platform frame
        about the centre of mass, and their own limits otherwise).

    Raises
    ------
    ValueError
        For a file fastcable cannot read (naming the file and the element),
        and for a ``cable`` mapping without stiffness or weight or with
        tension limits.

    Examples
    --------
    >>> config = caspr_config(
    ...     "CoGiRo_bodies.xml", "CoGiRo_cables.xml",
    ...     cable={"ea_n": 8.2051e5, "weight_n_per_m": 0.62784},
    ... )  # doctest: +SKIP
    """
    defaults = _check_cable_argument(cable)
    body = _Body(bodies_xml)
    f = _File(cables_xml, "cables")
    chosen = _cable_set(f, cable_set)
    cables: list[dict[str, Any]] = []
    limits: list[tuple[float, float]] = []
    for element in chosen:
        if element.tag != "cable_ideal":
            f.fail(element, "unsupported cable type (fastcable reads <cable_ideal> cables)")
        cables.append(_cable(f, element, body.com))
        limits.append(_limits(f, element))
    if not cables:
        f.fail(chosen, "no cables")
    # Limits every cable shares go to [cable], as in a written model file.
    lows, highs = zip(*limits, strict=True)
    for key, column in (("tension_min_n", lows), ("tension_max_n", highs)):
        shared = len(set(column)) == 1
        for table, value in zip(cables, column, strict=True):
            if not shared and math.isfinite(value):
                table[key] = value
        if shared and math.isfinite(column[0]):
            defaults[key] = column[0]
    stem = body.file.path.name.removesuffix(".xml").removesuffix("_bodies")
    set_id = chosen.get("id", "")
    return {
        "model": {
            "name": stem if name is None else name,
            "description": f"{body.name or stem}, imported from CASPR (cable set {set_id!r})",
            "source": (
                f"CASPR model files {body.file.path.name} and {f.path.name}, "
                f"cable set {set_id!r} (github.com/darwinlau/CASPR)"
            ),
        },
        "platform": {
            "mass_kg": body.mass,
            "inertia_kg_m2": body.inertia(inertia_products).tolist(),
        },
        "cable": defaults,
        "environment": {"gravity_m_per_s2": CASPR_GRAVITY},
        "solver": {"home_pose": body.home().tolist()},
        "cables": cables,
    }


def _rx(a: Float) -> Float:
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(*a.shape, 3, 3)


def _ry(a: Float) -> Float:
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(*a.shape, 3, 3)


def _rz(a: Float) -> Float:
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=-1).reshape(*a.shape, 3, 3)


def _poses(values: npt.ArrayLike, what: str) -> Float:
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != 6:
        raise ValueError(f"{what}: must have shape (6,) or (..., 6), got {a.shape}")
    return a


def _from_caspr(body: _Body, q: Float) -> Float:
    rotation = _rx(q[..., 3]) @ _ry(q[..., 4]) @ _rz(q[..., 5])
    com = np.array(body.com, dtype=np.float64)
    centre = body.parent_location + q[..., :3] + rotation @ com
    # The same matrix as Rz(gamma) @ Ry(beta) @ Rx(alpha), beta in [-pi/2, pi/2].
    r = rotation
    alpha = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    beta = np.arctan2(-r[..., 2, 0], np.hypot(r[..., 2, 1], r[..., 2, 2]))
    gamma = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    # + 0.0 turns the -0.0 of arctan2(-0.0, x) into 0.0.
    out: Float = np.concatenate([centre, np.stack([alpha, beta, gamma], axis=-1) + 0.0], axis=-1)
    return out


def pose_from_caspr(bodies_xml: str | Path, q: npt.ArrayLike | None = None) -> Float:
    """fastcable poses of CASPR joint coordinates, for the model of ``bodies_xml``.

    Parameters
    ----------
    bodies_xml : str or Path
        The CASPR bodies file (its centre of mass and parent location).
    q : array_like, (6,) or (..., 6), optional
        CASPR's ``[x, y, z, a, b, g]`` (m, rad): the joint point P at
        ``parent_location + [x, y, z]``, the rotation
        ``Rx(a) @ Ry(b) @ Rz(g)``. By default the file's ``q_initial``.

    Returns
    -------
    ndarray, (6,) or (..., 6)
        ``[x, y, z, alpha, beta, gamma]`` (m, rad): the centre of mass and
        the same rotation as ``Rz(gamma) @ Ry(beta) @ Rx(alpha)``, with
        ``beta`` in [-pi/2, pi/2].
    """
    body = _Body(bodies_xml)
    return body.home() if q is None else _from_caspr(body, _poses(q, "q"))


def pose_to_caspr(bodies_xml: str | Path, poses: npt.ArrayLike) -> Float:
    """CASPR joint coordinates of fastcable poses, for the model of ``bodies_xml``.

    The inverse of :func:`pose_from_caspr` (for CASPR angles with ``b`` in
    (-pi/2, pi/2), which CASPR's other Euler angles describe as well).

    Parameters
    ----------
    bodies_xml : str or Path
        The CASPR bodies file (its centre of mass and parent location).
    poses : array_like, (6,) or (..., 6)
        fastcable poses ``[x, y, z, alpha, beta, gamma]`` (m, rad).

    Returns
    -------
    ndarray, (6,) or (..., 6)
        CASPR's ``[x, y, z, a, b, g]`` (m, rad), ``b`` in [-pi/2, pi/2].
    """
    body = _Body(bodies_xml)
    p = _poses(poses, "poses")
    r = _rz(p[..., 5]) @ _ry(p[..., 4]) @ _rx(p[..., 3])
    com = np.array(body.com, dtype=np.float64)
    joint = p[..., :3] - r @ com - body.parent_location
    a = np.arctan2(-r[..., 1, 2], r[..., 2, 2])
    b = np.arctan2(r[..., 0, 2], np.hypot(r[..., 1, 2], r[..., 2, 2]))
    g = np.arctan2(-r[..., 0, 1], r[..., 0, 0])
    out: Float = np.concatenate([joint, np.stack([a, b, g], axis=-1) + 0.0], axis=-1)
    return out
