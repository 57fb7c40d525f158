"""A physics step too coarse for the motion is said, not left as a silent drift (issue 9's bad input).

The integrator residual of the energy budget (the energy change no logged force explains outside the joint
stops) is first order in the physics step; ``simulate`` and ``replay`` warn in one line when it exceeds
``DRIFT_WARN_SHARE`` of the muscles' positive work. Measured: the seated heuristic at 60 Hz runs 16 % of it
(amplitude 34.9 deg in 20 s against 26.1 at the default 960 Hz and at 1920 Hz).
"""

from __future__ import annotations

import math

from swingbullet.cli import main
from swingbullet.energy_budget import DRIFT_WARN_SHARE, drift_warning


def _budget(work: float, resid: float) -> dict[str, float]:
    return {"muscle_positive_work_J": work, "integrator_residual_J": resid}


def test_the_warning_is_a_share_of_the_muscles_positive_work():
    assert drift_warning(_budget(1000.0, -0.99 * DRIFT_WARN_SHARE * 1000.0)) is None
    said = drift_warning(_budget(1000.0, -1.01 * DRIFT_WARN_SHARE * 1000.0))
    assert said is not None and said.startswith("warning: ") and "\n" not in said
    assert "-50.5 J" in said and "5.1 %" in said and "raise sim.physics_hz" in said
    assert drift_warning(_budget(1000.0, +80.0)) is not None  # energy made up counts as well as energy lost
    assert drift_warning(_budget(0.5, 10.0)) is None  # an idle rider is not judged
    assert drift_warning(_budget(math.nan, 10.0)) is None and drift_warning({}) is None


def test_simulate_warns_at_a_coarse_step_and_not_at_the_default(tmp_path, capsys):
    assert main(["simulate", "--model", "seated", "--param", "sim.physics_hz=60", "--duration", "10",
                 "--out", str(tmp_path / "coarse")]) == 0
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if "too coarse for this motion" in ln]
    assert len(lines) == 1 and lines[0].startswith("warning: "), err
    assert main(["simulate", "--model", "seated", "--duration", "10", "--out", str(tmp_path / "default")]) == 0
    assert "too coarse" not in capsys.readouterr().err
