"""The fastest normal mode of a chain swing, and the physics step it needs (part of the physics layer).

A chain of n light links under the rider's weight has transverse modes up to
roughly 2 sqrt(3 T / (m_l L_l)) (tension T, link mass m_l and length L_l), so
the fastest grows about linearly with n. PyBullet integrates the chain with
semi-implicit Euler, which is stable only while omega dt stays below a bound
(2 for a free oscillator). This module computes the modes of the linearised
swing at rest, the rider's joints held (locked): with M the joint-space mass
matrix (``calculateMassMatrix``) and K the derivative of the gravity torques
(``calculateInverseDynamics`` at zero rate and acceleration, central
differences), omega^2 are the eigenvalues of K v = omega^2 M v over the pivot
and the chain hinges (scipy.linalg.eigh). The same linear analysis, for two
links, is what ``swingbullet validate``'s ``chain_modes`` check holds the
simulation against (e.g. Goldstein, Classical Mechanics, 3rd ed., ch. 6).

Measured (seated heuristic, 20 s, sim.muscles = bullet): stable at omega dt
0.52 (4 links, 240 Hz), 0.69 (8 links, 480 Hz), 0.73 (16 links, 960 Hz);
blew up at 1.37 (8 links, 240 Hz, after 8.4 s) and 1.45 (16 links, 480 Hz,
after 6.9 s). ``MAX_OMEGA_DT`` is set just above the stable runs.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from ._bullet import BulletClient, pb
from .errors import UserError

if TYPE_CHECKING:
    from .params import Params

MAX_OMEGA_DT = 0.75  # fastest chain mode (at rest) x physics step above which a chain is refused
_FD_STEP = 1e-6  # rad: central-difference step of the gravity stiffness


def passive_modes(client: BulletClient, body: int, passive: list[int]) -> np.ndarray:
    """Angular frequencies (rad/s, ascending) of the swing's small oscillations about its current state.

    ``passive``: joint indices that swing freely (pivot and chain hinges); every other movable
    joint is held where it is. The body should be at rest, hanging straight down.
    """
    movable = [j for j in range(client.getNumJoints(body)) if client.getJointInfo(body, j)[2] != pb.JOINT_FIXED]
    col = {j: k for k, j in enumerate(movable)}
    q = [client.getJointState(body, j)[0] for j in movable]
    idx = [col[j] for j in passive]
    mass = np.array(client.calculateMassMatrix(body, q))[np.ix_(idx, idx)]
    zero = [0.0] * len(q)
    stiff = np.zeros((len(idx), len(idx)))
    for c, k in enumerate(idx):
        qp, qm = list(q), list(q)
        qp[k] += _FD_STEP
        qm[k] -= _FD_STEP
        gp = np.array(client.calculateInverseDynamics(body, qp, zero, zero))
        gm = np.array(client.calculateInverseDynamics(body, qm, zero, zero))
        stiff[:, c] = ((gp - gm) / (2.0 * _FD_STEP))[idx]
    w2 = scipy.linalg.eigh(0.5 * (stiff + stiff.T), mass, eigvals_only=True)
    return np.sqrt(np.maximum(w2, 0.0))


def needed_rate(omega_max: float, control_hz: float) -> float:
    """The least physics rate (Hz, a whole multiple of ``control_hz``) with omega_max dt <= MAX_OMEGA_DT."""
    k = math.ceil(omega_max / MAX_OMEGA_DT / control_hz - 1e-9)
    return max(1, k) * control_hz


def check_chain(client: BulletClient, body: int, passive: list[int], params: "Params") -> float:
    """The fastest mode of the swing's ``passive`` joints, rad/s (0 with one: no chain hinge);
    UserError when ``sim.physics_hz`` cannot hold it."""
    if len(passive) < 2:  # a rod (or the pendulum): no chain hinge
        return 0.0
    omega = float(passive_modes(client, body, passive).max())
    physics_hz, control_hz = params.sim.physics_hz, params.sim.control_hz
    if omega / physics_hz > MAX_OMEGA_DT:
        need = needed_rate(omega, control_hz)
        links = params.swing.links if "swing" in params.sections else len(passive) - 1
        raise UserError(f"sim.physics_hz = {physics_hz:g} is too coarse for a chain of {links} links: its fastest mode "
                        f"({omega / (2 * math.pi):.0f} Hz) needs a physics step under {MAX_OMEGA_DT:g}/omega; set "
                        f"sim.physics_hz to at least {need:g}, or use fewer swing.links or swing.kind = rod")
    return omega


def check_upright(client: BulletClient, body: int, passive: list[int], params: "Params") -> None:
    """UserError when what hangs from the chain's lowest hinge (the lowest link, the seat and the rider in
    the start posture, at rest) has its centre of mass above that hinge: a rigid body hung below its
    centre of mass is an inverted pendulum, and it topples over the hinge until it hangs upside down.
    Measured (seated rider without arms, 20 s held still from 10 deg, each chain at the least rate
    check_chain allows): from 9 links the centre of mass (0.27 m above the seat) is above the lowest
    hinge; with 10-16 links the rider turns over (the lowest hinge at 135-270 deg after 20 s) and the
    energy balance is 0.19 / 0.59 / 5.7 / 12.5 % off at 10 / 12 / 14 / 16 links (the tumbling is
    integrated to first order in the step); with 8 links it stays 2.7 cm below, the seat tilts (53 deg
    at 20 s) and the balance is 0.06 %. With the hands on the chain (seated.arms = true) the lowest
    link runs from the grip to the seat: 16 links stay upright (2 deg) and within 0.006 %. Call at rest."""
    if len(passive) < 2:  # a rod: no hinge below the pivot
        return
    n = client.getNumJoints(body)
    hinge_z = {j: client.getLinkState(body, j, computeForwardKinematics=True)[4][2] for j in passive}
    low = min(passive, key=hinge_z.__getitem__)
    parent = [client.getJointInfo(body, j)[16] for j in range(n)]

    def hangs_from_low(j: int) -> bool:
        while j != -1:
            if j == low:
                return True
            j = parent[j]
        return False

    below = [j for j in range(n) if hangs_from_low(j)]
    mass = np.array([client.getDynamicsInfo(body, j)[0] for j in below])
    com_z = np.array([client.getLinkState(body, j, computeForwardKinematics=True)[0][2] for j in below])
    above = float(mass @ com_z / mass.sum()) - hinge_z[low]
    if above > 0.0:
        links = params.swing.links if "swing" in params.sections else len(passive) - 1
        raise UserError(f"swing.links = {links} makes the lowest link too short: the seat and rider hanging from "
                        f"the lowest hinge have their centre of mass {100 * above:.1f} cm above it, so they cannot hang upright "
                        f"from it and tip over it (an inverted pendulum); use fewer swing.links, a longer swing.length, or hands on the chain "
                        f"(seated.arms = true)")
