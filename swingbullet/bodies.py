"""Body geometry: segment lengths, masses and inertias of the riders (SI units).

Standing stickman: report table 1 (relative masses are per limb; the planar model
lumps both legs and both arms into one segment each, which makes the masses sum
to 100 %). Seated rider: report table 5 (Plagenhoef et al. 1983). Inertias are
those of uniform rods (head: solid sphere).
"""

from __future__ import annotations

from dataclasses import dataclass

# Report table 1: relative mass (% of body mass, per limb) and relative length.
_STANDING_MASS = {"shank": 2 * 6.43, "thigh": 2 * 11.13, "torso": 46.02,
                  "upper_arm": 2 * 3.08, "forearm": 2 * 2.30, "head": 8.23}
_STANDING_LENGTH = {"shank": 44.0, "thigh": 48.0, "torso": 65.0, "upper_arm": 35.0,
                    "forearm": 30.0, "head": 5.0}  # head: radius
_STANDING_HEIGHT_UNITS = 44.0 + 48.0 + 65.0 + 2 * 5.0  # shank + thigh + torso + head diameter

# Report table 5 (Plagenhoef): % of height and % of mass, per leg.
_SEATED_LENGTH = {"trunk": 40.75, "thigh": 23.2, "shank": 24.7}
_SEATED_MASS = {"trunk": 63.36, "thigh": 2 * 10.5, "shank": 2 * 6.18}
# Arms (optional) take the standing table's arm shares out of the trunk.
_SEATED_ARM_MASS = {"upper_arm": 2 * 3.08, "forearm": 2 * 2.30}
_SEATED_ARM_LENGTH = {"upper_arm": 35.0 / _STANDING_HEIGHT_UNITS * 100, "forearm": 30.0 / _STANDING_HEIGHT_UNITS * 100}


@dataclass(frozen=True)
class Segment:
    """A rigid body segment: length along its axis (m), mass (kg)."""
    name: str
    length: float
    mass: float
    radius: float = 0.0  # for a sphere (head), m

    @property
    def inertia_transverse(self) -> float:
        """Moment of inertia about an axis through the COM, normal to the segment, kg m^2."""
        if self.radius > 0:
            return 0.4 * self.mass * self.radius ** 2
        return self.mass * self.length ** 2 / 12.0

    @property
    def inertia_axial(self) -> float:
        """Moment of inertia about the segment's own axis (thin rod: small), kg m^2."""
        if self.radius > 0:
            return 0.4 * self.mass * self.radius ** 2
        return 1e-3 * self.mass * self.length ** 2


def standing_segments(height: float, mass: float) -> dict[str, Segment]:
    """Report table 1 scaled to ``height`` (m) and ``mass`` (kg), masses normalised to sum to ``mass``."""
    total = sum(_STANDING_MASS.values())
    unit = height / _STANDING_HEIGHT_UNITS
    segs = {}
    for name, rel in _STANDING_MASS.items():
        m = mass * rel / total
        if name == "head":
            segs[name] = Segment(name, 2 * _STANDING_LENGTH[name] * unit, m, radius=_STANDING_LENGTH[name] * unit)
        else:
            segs[name] = Segment(name, _STANDING_LENGTH[name] * unit, m)
    return segs


def seated_segments(height: float, mass: float, arms: bool) -> dict[str, Segment]:
    """Report table 5 scaled to ``height`` and ``mass``; with ``arms`` the arm shares leave the trunk."""
    shares = dict(_SEATED_MASS)
    if arms:
        shares.update(_SEATED_ARM_MASS)
        shares["trunk"] -= sum(_SEATED_ARM_MASS.values())
    total = sum(shares.values())
    segs = {}
    for name, rel in shares.items():
        length_pct = _SEATED_LENGTH.get(name, _SEATED_ARM_LENGTH.get(name))
        segs[name] = Segment(name, height * length_pct / 100.0, mass * rel / total)
    return segs
