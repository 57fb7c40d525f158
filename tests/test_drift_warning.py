"""A physics step too coarse for the motion is said, not left as a silent drift (issue 9's bad input).

``simulate`` and ``replay`` warn in one line (and summary.json's ``step_warning`` holds it) when the run's
``sim.physics_hz`` is below the rider's default, at which its motion is checked converged, or when the energy
budget's integrator residual exceeds ``DRIFT_WARN_SHARE`` of the muscles' positive work (swingbullet.step_checks).
Measured: the seated heuristic at 60 Hz runs 15.5 % of it (amplitude 34.9 deg in 20 s against 26.1 at the
default 960 Hz); the standing one at 60 Hz only 1.1 %, but loses a quarter of its amplitude (76.9 deg against
103.0): the rate sign catches it.
"""

from __future__ import annotations

import json
import math

from swingbullet.cli import main
from swingbullet.step_checks import DRIFT_WARN_SHARE, energy_drift, step_warning


def _budget(work: float, resid: float) -> dict[str, float]:
    return {"muscle_positive_work_J": work, "integrator_residual_J": resid}


def _meta(model: str, hz: float) -> dict:
    return {"model": model, "parameters": {"sim": {"physics_hz": hz}}}


def test_the_energy_sign_is_a_share_of_the_muscles_positive_work():
    assert energy_drift(_budget(1000.0, -0.99 * DRIFT_WARN_SHARE * 1000.0)) is None
    said = energy_drift(_budget(1000.0, -1.01 * DRIFT_WARN_SHARE * 1000.0))
    assert said is not None and "-50.5 J" in said and "5.1 %" in said
    assert energy_drift(_budget(1000.0, +80.0)) is not None  # energy made up counts as well as energy lost
    assert energy_drift(_budget(0.5, 10.0)) is None  # an idle rider is not judged
    assert energy_drift(_budget(math.nan, 10.0)) is None and energy_drift({}) is None


def test_one_line_for_the_rate_the_energy_or_both():
    quiet = _budget(1000.0, 1.0)
    assert step_warning(_meta("seated", 960.0), quiet) is None and step_warning(_meta("seated", 3840.0), quiet) is None
    rate = step_warning(_meta("standing", 300.0), quiet)
    assert rate.startswith("warning: sim.physics_hz = 300 is below the standing rider's default 600 Hz")
    both = step_warning(_meta("seated", 60.0), _budget(1000.0, -200.0))
    assert "below the seated rider's default 960 Hz" in both and "20.0 %" in both and "\n" not in both
    assert "raise sim.physics_hz" in both
    assert step_warning(_meta("no_such_rider", 1.0), quiet) is None  # an unknown model: no rate sign
    assert step_warning({}, None) is None


def test_simulate_warns_at_a_coarse_step_and_not_at_the_default(tmp_path, capsys):
    for model in ("seated", "standing"):
        out = tmp_path / f"{model}60"
        assert main(["simulate", "--model", model, "--param", "sim.physics_hz=60", "--duration", "10",
                     "--out", str(out)]) == 0
        err = capsys.readouterr().err
        lines = [ln for ln in err.splitlines() if ln.startswith("warning: sim.physics_hz = 60 is below")]
        assert len(lines) == 1, err
        assert json.loads((out / "summary.json").read_text())["step_warning"] == lines[0]
    out = tmp_path / "default"
    assert main(["simulate", "--model", "seated", "--duration", "10", "--out", str(out)]) == 0
    assert "warning" not in capsys.readouterr().err
    assert json.loads((out / "summary.json").read_text())["step_warning"] is None


def test_the_api_logs_the_same_line(caplog):
    import logging

    import swingbullet as sb
    with caplog.at_level(logging.WARNING, logger="swingbullet"):
        sb.simulate(model="seated", duration=5, params={"sim.physics_hz": 60})
    said = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(said) == 1 and said[0].startswith("warning: sim.physics_hz = 60 is below"), said
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="swingbullet"):
        sb.simulate(model="seated", duration=5)
    assert not [r for r in caplog.records if r.levelno == logging.WARNING]
