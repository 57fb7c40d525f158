"""Checks of a user's URDF file (``--urdf``) before anything is loaded or written.

The same rules as the parameters (:mod:`swingbullet.params`): every number finite,
masses in [0, :data:`~swingbullet.params.MAX_MASS_KG`] kg (0 is PyBullet's fixed
base), inertia diagonals in [0, :data:`MAX_INERTIA`] kg m^2, and a joint's
``<limit lower upper>`` in order and in range (a prismatic joint within
+-:data:`~swingbullet.params.MAX_LENGTH_M` m, a revolute one within
+-:data:`MAX_ANGLE_RAD`). Given the parameters, every joint of the model's own URDF
that the file has must have the same type (a fixed length joint cannot pump). Each failure is one
:class:`~swingbullet.errors.UserError` line naming the file, the link or joint and
the value.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import UserError
from .params import MAX_LENGTH_M, MAX_MASS_KG

if TYPE_CHECKING:
    from .params import Params

MAX_INERTIA = MAX_MASS_KG * MAX_LENGTH_M ** 2  # kg m^2: the heaviest mass at the longest length
MAX_ANGLE_RAD = 2 * math.pi  # rad: a revolute joint's stops lie within one turn either way
MAX_URDF_BYTES = 16 << 20  # a swingbullet URDF is a few KiB


def check_urdf(path: str | Path | None, params: "Params | None" = None) -> None:
    """Refuse a missing, malformed or physically impossible URDF file; UserError with one line.

    ``params``: the parameters of the world it replaces; its joints must have the model's joint types.
    """
    if path is None:
        return
    p = Path(path)
    from .input_files import check_input_file
    check_input_file(p, "URDF file", "give the path of a URDF file (`swingbullet urdf` writes one)",
                     max_bytes=MAX_URDF_BYTES)
    try:
        root = ET.parse(p).getroot()
    except ET.ParseError as exc:
        raise UserError(f"URDF file {p} is not well-formed XML ({exc}): fix or regenerate it "
                        f"with `swingbullet urdf`") from None
    if root.tag != "robot":
        raise UserError(f"URDF file {p} has no <robot> root element: it is not a URDF")
    fix = "fix it or regenerate it with `swingbullet urdf --param ...`"
    for elem in root.iter():
        for attr, text in elem.attrib.items():
            if attr in ("name", "filename", "link", "type", "rgba") or not _numeric(text):
                continue
            if any(not math.isfinite(float(x)) for x in text.split()):
                raise UserError(f"URDF file {p}: <{elem.tag} {attr}=\"{text}\"> {_owner(root, elem)} is not "
                                f"finite; {fix}")
    for link in root.iter("link"):
        name = link.get("name", "?")
        for mass in link.iter("mass"):
            v = float(mass.get("value", "0")) if _numeric(mass.get("value", "0")) else math.nan
            if not 0 <= v <= MAX_MASS_KG:
                raise UserError(f"URDF file {p}: link {name} has mass {mass.get('value')!r}; a mass must be in "
                                f"[0, {MAX_MASS_KG:g}] kg; {fix}")
        for inertia in link.iter("inertia"):
            for key in ("ixx", "iyy", "izz"):
                raw = inertia.get(key, "0")
                v = float(raw) if _numeric(raw) else math.nan
                if not 0 <= v <= MAX_INERTIA:
                    raise UserError(f"URDF file {p}: link {name} has inertia {key} = {raw!r}; it must be in "
                                    f"[0, {MAX_INERTIA:g}] kg m^2; {fix}")
    for joint in root.iter("joint"):
        kind = joint.get("type", "")
        top, unit = (MAX_LENGTH_M, "m") if kind == "prismatic" else (MAX_ANGLE_RAD, "rad")
        for limit in joint.iter("limit"):
            lo, hi = limit.get("lower"), limit.get("upper")
            if lo is not None and hi is not None and _numeric(lo) and _numeric(hi) and float(lo) > float(hi):
                raise UserError(f"URDF file {p}: joint {joint.get('name', '?')} has limit lower {lo} > "
                                f"upper {hi}; {fix}")
            for raw in (lo, hi):
                if kind in ("prismatic", "revolute") and raw is not None and _numeric(raw) and abs(float(raw)) > top:
                    raise UserError(f"URDF file {p}: {kind} joint {joint.get('name', '?')} has limit {raw}; its "
                                    f"limits must be within +-{top:g} {unit}; {fix}")
    if params is not None:
        _check_joint_types(p, root, params, fix)


def _check_joint_types(p: Path, root: ET.Element, params: "Params", fix: str) -> None:
    """Every joint of the model's own URDF (built from ``params``) that the file has: the same type."""
    from .riders import get_rider
    model = ET.fromstring(get_rider(params.model).build(params).urdf)
    theirs = {j.get("name"): j.get("type") for j in root.iter("joint")}
    for joint in model.iter("joint"):
        name, need = joint.get("name"), joint.get("type")
        if name in theirs and theirs[name] != need:
            raise UserError(f"URDF file {p}: joint {name} is {theirs[name]!r}, but the {params.model} model needs "
                            f"a {need} joint there (it drives or swings on it); {fix}")


def _numeric(text: str) -> bool:
    """True when ``text`` is one or more whitespace-separated numbers (nan and inf included)."""
    try:
        return bool(text.split()) and all(float(x) is not None for x in text.split())
    except ValueError:
        return False


def _owner(root: ET.Element, elem: ET.Element) -> str:
    """'in link X' / 'in joint X' for ``elem`` (the element itself when it is one)."""
    for kind in ("link", "joint"):
        for owner in root.iter(kind):
            if owner is elem or any(e is elem for e in owner.iter()):
                return f"in {kind} {owner.get('name', '?')}"
    return ""
