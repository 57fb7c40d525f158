"""``swingbullet model``: runs a model, writes CSV + PNGs, refuses bad input with exit 2 and no files."""

from __future__ import annotations

import csv
import json
import math

import pytest

from swingbullet import analytic
from swingbullet.cli import main
from swingbullet.theory import MODELS


def test_list_names_every_model_with_units(capsys):
    assert main(["model", "--list"]) == 0
    out = capsys.readouterr().out
    for name in MODELS:
        assert f"{name}:" in out
    assert "delta=0.1" in out and "[m]" in out and "[deg]" in out


def test_run_writes_csv_and_plots(tmp_path):
    out = tmp_path / "run"
    rc = main(["model", "pendulum_adaptive", "--out", str(out), "--param", "switch_time=0",
               "--param", "gamma=0", "--param", "duration=4", "--param", "theta0_deg=5",
               "--param", "sample_hz=1000"])
    assert rc == 0
    for name in ("trajectory.csv", "summary.json", "angle_velocity.png", "energy.png", "drive_overlay.png",
                 "power.png"):
        assert (out / name).stat().st_size > 0
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {"t_s", "theta_rad", "theta_dot_rad_s", "energy_J", "length_m", "drive_power_W"} <= set(rows[0])
    assert float(rows[-1]["t_s"]) == pytest.approx(4.0)
    # the written trajectory is the physics: first half-cycle peak follows the exact map (1e-4)
    peak = max(abs(float(r["theta_rad"])) for r in rows if 0.5 < float(r["t_s"]) < 2.2)
    assert peak == pytest.approx(analytic.standing_half_cycle(math.radians(5), 3.5, 2.5), rel=1e-4)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["parameters"]["switch_time"] == 0.0
    assert len(summary["events_s"]["stand_s"]) >= 2


@pytest.mark.parametrize("argv,needle", [
    (["model", "nope"], "unknown model"),
    (["model", "barbell", "--param", "nosuch=1"], "unknown parameter"),
    (["model", "barbell", "--param", "arm=abc"], "must be a number"),
    (["model", "barbell", "--param", "arm=-1"], "must be positive"),
    (["model", "barbell", "--param", "drive=banana"], "must be one of"),
    (["model", "barbell", "--param", "arm"], "KEY=VALUE"),
    (["model", "pendulum_adaptive", "--param", "l_squat=1"], "longer than"),
    (["model", "pendulum_history"], "history file"),
])
def test_bad_input_exit_2_and_nothing_written(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    assert main(argv + ["--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
    assert not out.exists()


def test_missing_out_is_user_error(capsys):
    assert main(["model", "barbell"]) == 2
    assert "--out" in capsys.readouterr().err
