"""`swingbullet simulate` and `params` as a user runs them: outputs, bad input, blow-ups."""

from __future__ import annotations

import csv
import json

import pytest

from swingbullet.cli import main


def test_simulate_writes_outputs(tmp_out):
    rc = main(["simulate", "--model", "pendulum", "--controller", "bangbang", "--duration", "4",
               "--out", str(tmp_out), "--gif"])
    assert rc == 0
    for name in ("trajectory.csv", "summary.json", "angle.png", "energy.png", "animation.gif"):
        assert (tmp_out / name).stat().st_size > 0, name
    summary = json.loads((tmp_out / "summary.json").read_text())
    for key in ("model", "parameters", "max_amplitude_deg", "peaks_deg", "pumps", "initial_energy_J",
                "final_energy_J", "positive_work_J", "negative_work_J"):
        assert key in summary, key
    assert summary["complete"] is True
    assert summary["max_amplitude_deg"] > 15.0
    with open(tmp_out / "trajectory.csv") as fh:
        header = next(csv.reader(fh))
    for col in ("t_s", "theta_rad", "theta_dot_rad_s", "energy_J", "length_q_m", "length_tau_N", "length_work_J"):
        assert col in header, col


@pytest.mark.parametrize("args", [
    ["--model", "standing", "--swing", "rod", "--controller", "heuristic"],
    ["--model", "seated", "--links", "3", "--theta0", "0", "--controller", "heuristic"],
])
def test_simulate_humanoids(tmp_out, args):
    assert main(["simulate", *args, "--duration", "2", "--out", str(tmp_out)]) == 0
    summary = json.loads((tmp_out / "summary.json").read_text())
    assert summary["model"] == args[1]


def test_param_override_reaches_the_world(tmp_out):
    assert main(["simulate", "--model", "pendulum", "--controller", "none", "--duration", "1",
                 "--param", "pendulum.l_stand=2.0", "--out", str(tmp_out)]) == 0
    summary = json.loads((tmp_out / "summary.json").read_text())
    assert summary["parameters"]["pendulum"]["l_stand"] == 2.0


def test_config_file(tmp_path, tmp_out):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[sim]\nduration = 1.0\n[swing]\nlength = 2.4\n")
    assert main(["simulate", "--model", "seated", "--config", str(cfg), "--out", str(tmp_out)]) == 0
    summary = json.loads((tmp_out / "summary.json").read_text())
    assert summary["parameters"]["swing"]["length"] == 2.4
    assert summary["duration_s"] == pytest.approx(1.0)


def _bad(tmp_path, capsys, args, needle):
    out = tmp_path / "never"
    rc = main(["simulate", *args, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and needle in err[0], err
    assert "Traceback" not in err[0]
    assert not out.exists(), "nothing may be written on bad input"


@pytest.mark.parametrize("args,needle", [
    (["--model", "seated", "--param", "swing.lenth=2"], "unknown parameter 'swing.lenth'"),
    (["--model", "seated", "--param", "swing.length=-1"], "must be positive"),
    (["--model", "seated", "--param", "seated.rider_mass=-3"], "unknown parameter"),
    (["--model", "standing", "--param", "standing.mass=-70"], "must be positive"),
    (["--model", "seated", "--param", "seated.hip_min_deg=40"], "lower 40 deg > upper 30 deg"),
    (["--model", "pendulum", "--param", "sim.control_hz=70"], "not a whole number of physics steps"),
    (["--model", "pendulum", "--param", "pendulum.l_squat=2"], "must be longer"),
    (["--model", "pendulum", "--config", "/nonexistent/c.toml"], "not found"),
    (["--model", "pendulum", "--urdf", "/nonexistent/m.urdf"], "not found"),
    (["--model", "pendulum", "--swing", "rod"], "pendulum model has no swing"),
    (["--model", "seated", "--controller", "keyboard"], "--gui"),
    (["--model", "seated", "--controller", "bangbang"], "heuristic"),
    (["--model", "seated", "--param", "nodot"], "KEY=VALUE"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, args, needle):
    _bad(tmp_path, capsys, args, needle)


def test_malformed_config(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[sim\nduration = ")
    _bad(tmp_path, capsys, ["--model", "pendulum", "--config", str(cfg)], "not valid TOML")


def test_unknown_config_key(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[swing]\nlenght = 2.0\n")
    _bad(tmp_path, capsys, ["--model", "seated", "--config", str(cfg)], "unknown parameter 'swing.lenght'")


@pytest.mark.parametrize("text,needle", [
    ("<robot><link name='a'>", "not well-formed XML"),
    ("<robot name='x'><link name='a'/></robot>", "has no link named"),
    ("<notarobot/>", "no <robot> root"),
])
def test_malformed_urdf(tmp_path, capsys, text, needle):
    f = tmp_path / "m.urdf"
    f.write_text(text)
    _bad(tmp_path, capsys, ["--model", "pendulum", "--urdf", str(f)], needle)


def test_shipped_urdf_loads_via_flag(tmp_out):
    from pathlib import Path
    urdf = Path(__file__).resolve().parents[1] / "urdf" / "pendulum.urdf"
    assert main(["simulate", "--model", "pendulum", "--urdf", str(urdf), "--duration", "1",
                 "--out", str(tmp_out)]) == 0


def test_blowup_keeps_what_was_recorded(tmp_out, capsys):
    """Explicit PD (sim.muscles = python) far too stiff for 60 Hz physics: the hand loop comes apart."""
    rc = main(["simulate", "--model", "standing", "--param", "sim.physics_hz=60", "--param", "sim.control_hz=60",
               "--param", "sim.muscles=python", "--duration", "5", "--out", str(tmp_out)])
    assert rc == 1
    summary = json.loads((tmp_out / "summary.json").read_text())
    assert summary["complete"] is False and summary["status"].startswith("blowup")
    assert 0 < summary["duration_s"] < 5
    assert "stopped early" in capsys.readouterr().err


def test_params_lists_units(capsys):
    assert main(["params", "--model", "standing"]) == 0
    out = capsys.readouterr().out
    assert "swing.length" in out and "standing.knee_max_deg" in out and "deg" in out


def test_params_toml_round_trips(tmp_path, capsys, tmp_out):
    assert main(["params", "--model", "seated", "--toml"]) == 0
    cfg = tmp_path / "defaults.toml"
    cfg.write_text(capsys.readouterr().out)
    assert main(["simulate", "--model", "seated", "--config", str(cfg), "--duration", "0.5",
                 "--out", str(tmp_out)]) == 0


def test_shipped_urdfs_match_builder():
    """urdf/ holds the default-parameter files; they must not drift from the builder."""
    from pathlib import Path
    from swingbullet.params import load_params
    from swingbullet.riders import get_rider
    root = Path(__file__).resolve().parents[1] / "urdf"
    cases = {"pendulum.urdf": ("pendulum", {}), "pendulum_flywheel.urdf": ("pendulum", {"pendulum.flywheel": "true"}),
             "standing_chain2.urdf": ("standing", {"swing.kind": "chain"}), "standing_rod.urdf": ("standing", {}),
             "seated_chain2.urdf": ("seated", {}), "seated_arms_chain2.urdf": ("seated", {"seated.arms": "true"})}
    for name, (model, over) in cases.items():
        assert (root / name).read_text() == get_rider(model).build(load_params(model, overrides=over)).urdf, name


def test_implicit_muscles_refuse_a_coarse_physics_rate(tmp_out, capsys):
    """A physics step the implicit servo cannot hold (> tau / 2) is refused up front: one line, exit 2."""
    rc = main(["simulate", "--model", "standing", "--param", "sim.physics_hz=30", "--param", "sim.control_hz=30",
               "--duration", "1", "--out", str(tmp_out)])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "too coarse for the implicit muscles" in err[0] and "physics_hz" in err[0]
    assert not tmp_out.exists()


def test_unknown_muscle_model_is_refused(tmp_out, capsys):
    rc = main(["simulate", "--model", "pendulum", "--param", "sim.muscles=hill", "--duration", "1",
               "--out", str(tmp_out)])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "sim.muscles" in err[0] and "bullet, python" in err[0]
