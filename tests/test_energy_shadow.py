"""Issue 9: the energy checks' step-corrected energy E' = E - (dt/2) sum(m g v_z) is what PyBullet's
semi-implicit Euler conserves (validation.energy_checks.shadow_energy_record)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.validation.base import make_world, swing_energy
from swingbullet.validation.energy_checks import shadow_energy_record

RIGID_TOL = 1e-5  # share of the swing energy: E' of a rigid swing (measured ~1e-7 over 10 s)
STEP_END_MIN = 1e-3  # share: E at step ends oscillates by more than this at 240 Hz (measured 0.4 %)


@pytest.mark.parametrize("model,over", [("pendulum", {}), ("seated", {"swing.kind": "rod"})])
def test_rigid_swing_conserves_the_step_corrected_energy(model, over):
    world = make_world(model, **over)
    with world:
        e_swing = swing_energy(world, math.radians(10.0))
        rec, balance, drift = shadow_energy_record(world, 10.0)
    step_end = float(np.max(np.abs(rec.energy - rec.energy[0]))) / e_swing
    assert step_end > STEP_END_MIN  # the O(dt) oscillation the correction removes is there
    assert float(np.max(np.abs(balance))) / e_swing < RIGID_TOL


def test_correction_scales_with_the_step():
    """At 4x the rate E at step ends oscillates ~4x less: the correction is first order in dt."""
    out = []
    for hz in ("240", "960"):
        world = make_world("pendulum", **{"sim.physics_hz": hz})
        with world:
            e_swing = swing_energy(world, math.radians(10.0))
            rec, _, _ = shadow_energy_record(world, 5.0)
        out.append(float(np.max(np.abs(rec.energy - rec.energy[0]))) / e_swing)
    assert out[0] / out[1] == pytest.approx(4.0, rel=0.1)
