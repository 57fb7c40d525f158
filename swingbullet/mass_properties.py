"""Mass read-outs of a world's rider, from :class:`~swingbullet.world.SwingWorld`'s named link states.

Derived quantities (no PyBullet indices): the rider's moment of inertia about its centre
of mass, and how far any link has drifted out of the swing's plane. SI units.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .world import SwingWorld


def out_of_plane(world: "SwingWorld") -> float:
    """Largest |y| of any link COM, m (0 for an exactly planar model)."""
    return float(np.max(np.abs(world.link_states()[0][:, 1])))


def inertia_about_com(world: "SwingWorld") -> tuple[float, float, np.ndarray]:
    """Rider mass (kg), moment of inertia about its COM about y (kg m^2), COM (x, z) world, m."""
    pos, _, _, orn = world.link_states()
    mass, inertia_links, rider = world.link_masses, world.link_inertias, world.rider_mask
    m = mass * rider
    com = (m @ pos) / m.sum()
    inertia = 0.0
    for k in range(len(mass)):
        if not rider[k]:
            continue
        r = np.array(world.client.getMatrixFromQuaternion(orn[k])).reshape(3, 3)
        inertia += float((r @ np.diag(inertia_links[k]) @ r.T)[1, 1])
        d = pos[k] - com
        inertia += float(mass[k] * (d[0] ** 2 + d[2] ** 2))
    return float(m.sum()), inertia, np.array([com[0], com[2]])
