"""Issue 9: the chain's fastest mode (swingbullet.chain_modes), the up-front refusal of a rate that
cannot hold it, and the muscles' other bad inputs (one line, exit 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.chain_modes import MAX_OMEGA_DT, needed_rate, passive_modes
from swingbullet.constants import G
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

from hardening_helpers import one_line_failure

MODE_TOL = 1e-3  # relative: linearised pivot mode vs the compound-pendulum formula


def test_rod_mode_is_the_compound_pendulum():
    """One passive joint (a rod): omega^2 = M g d / I_pivot, with d and I_pivot from the link states."""
    with SwingWorld(load_params("standing", overrides={"swing.kind": "rod"})) as world:
        world.reset(0.0)
        assert world.chain_omega == 0.0  # no chain hinge: nothing to check
        pos, _, _, _ = world.link_states()
        m, inertia = world.link_masses, world.link_inertias[:, 1]  # every link unrotated at rest
        x, z = pos[:, 0], world.pivot_height - pos[:, 2]
        d = float(m @ z) / float(m.sum())
        i_pivot = float(np.sum(inertia + m * (x ** 2 + z ** 2)))
        pivot = world._joint_index["pivot"]
        omega = passive_modes(world.client, world.body, [pivot])
    assert omega[-1] == pytest.approx(math.sqrt(float(m.sum()) * G * d / i_pivot), rel=MODE_TOL)


def test_modes_grow_with_links_and_rate_needed():
    """More, shorter links: a faster top mode; needed_rate is the least multiple of the control rate."""
    omegas = []
    for links in (2, 4, 8):
        with SwingWorld(load_params("seated", overrides={"swing.links": str(links), "sim.physics_hz": "960"})) as w:
            omegas.append(w.chain_omega)
    assert omegas[0] < omegas[1] < omegas[2]
    hz = needed_rate(omegas[2], 60.0)
    assert hz % 60.0 == 0 and omegas[2] / hz <= MAX_OMEGA_DT < omegas[2] / (hz - 60.0)


@pytest.mark.parametrize("argv,match", [
    (["--model", "seated", "--links", "16", "--param", "sim.physics_hz=480"], "at least 960"),
    (["--model", "seated", "--links", "10", "--param", "sim.physics_hz=1200"], "tip over it"),
    (["--model", "standing", "--swing", "rod", "--links", "3"], "needs a chain"),
    (["--model", "standing", "--links", "4"], "swing.links"),
    (["--model", "seated", "--param", "sim.muscles=implicit"], "sim.muscles must be one of"),
    (["--model", "pendulum", "--param", "sim.physics_hz=60"], "too coarse for the implicit muscles"),
])
def test_bad_physics_refused_in_one_line(argv, match, tmp_path, capsys):
    out = tmp_path / "sim"
    one_line_failure(capsys, ["simulate", *argv, "--duration", "0.5", "--out", str(out)], match=match)
    assert not out.exists()


def test_long_chain_runs_at_the_rate_it_asks_for():
    """The rate the refusal names is accepted and stays stable under pumping."""
    from swingbullet.controllers import make_controller
    from swingbullet.episode import run_episode
    with SwingWorld(load_params("seated", overrides={"swing.links": "8", "sim.physics_hz": "480"})) as world:
        rec = run_episode(world, make_controller("heuristic", world), 6.0, energy=False)
    assert rec.ok and np.all(np.isfinite(rec.theta))


def test_rider_hangs_upright_from_the_lowest_hinge_or_is_refused():
    """The seated rider's centre of mass is 0.27 m above the seat: 8 links (lowest hinge 0.30 m above it)
    hang, 9 (0.26 m) are refused; hands on the chain make the lowest link run from the grip, so 16 hang."""
    from swingbullet.errors import UserError
    with SwingWorld(load_params("seated", overrides={"swing.links": "8", "sim.physics_hz": "480"})):
        pass
    with pytest.raises(UserError, match=r"centre of mass 0\.\d cm above it"):
        SwingWorld(load_params("seated", overrides={"swing.links": "9", "sim.physics_hz": "600"}))
    with SwingWorld(load_params("seated", overrides={"swing.links": "16", "seated.arms": "true",
                                                     "sim.physics_hz": "1560"})):
        pass
