"""Hostile-user review, fourth round: reproduce runs the swing each row names, torque caps are bounded, output
files and directories follow one rule (no symlinks, no other command's files, no system directories).

Every test here failed on the code before its fix (a wrong row, exit 1 with nulls, a replaced link, a
destroyed result).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from swingbullet.cli import main
from swingbullet.errors import UserError
from swingbullet import reproduce

from evolution_helpers import tiny_neat_run
from hardening_helpers import one_line_failure, snapshot

# --- finding 1: every reproduce controllers row runs the swing it names and finds its README value ------


def test_reproduce_controller_rows_run_the_swing_they_name(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(reproduce, "QUICK_S", 0.2)  # s: the swing kind, not the amplitude, is under test
    out = tmp_path / "R"
    assert main(["reproduce", "--quick", "--only", "controllers", "--out", str(out)]) == 0
    text = reproduce.readme_text()
    report = (out / "report.md").read_text()
    for label, model, ctrl, extra, _dur, row in reproduce.CONTROLLERS:
        summ = json.loads((out / "controllers" / reproduce.controller_dir(model, ctrl, extra) / "summary.json")
                          .read_text())
        assert summ["model"] == model
        if model != "pendulum":
            kind = label.split()[1]  # "standing chain / ..." -> chain
            assert summ["parameters"]["swing"]["kind"] == kind, label
        readme = reproduce.readme_reached(text, row)
        assert readme != "-", row  # the README row is found
        line = next(ln for ln in report.splitlines() if ln.startswith(f"| {label.rsplit(',', 1)[0]},"))
        assert line.endswith(f"| {readme} |"), line
    for line in report.splitlines():
        if line.startswith("!["):
            assert (out / line.split("](")[1].rstrip(")")).is_file(), line


# --- finding 3: torque caps have an upper bound (N m) ------------------------------------------------------

@pytest.mark.parametrize("model, extra", [
    ("seated", ["--param", "seated.hip_torque=1e308", "--param", "sim.control_mode=torque",
                "--param", "sim.physics_hz=960"]),
    ("seated", ["--param", "seated.hip_torque=1e308"]),
    ("standing", ["--param", "standing.knee_torque=1e308"]),
    ("pendulum", ["--param", "pendulum.flywheel_torque=1e308"]),
])
def test_absurd_torque_caps_are_refused(model, extra, tmp_path, capsys):
    out = tmp_path / "X"
    line = one_line_failure(capsys, ["simulate", "--model", model, *extra, "--duration", "0.1", "--out", str(out)],
                            match="must be at most 10000 N m")
    assert "human joint" in line
    assert not out.exists()


def test_strong_but_physical_torque_caps_still_run(tmp_path, capsys):
    out = tmp_path / "ok"
    assert main(["simulate", "--model", "seated", "--param", "seated.hip_torque=2000", "--duration", "0.1",
                 "--out", str(out)]) == 0


# --- finding 7: one rule for every output file: a symbolic link is refused -------------------------------

def _file_commands(tmp_path: Path, link: Path) -> list[list[str]]:
    run = tiny_neat_run(tmp_path, generations=1)
    return [
        ["validate", "--quick", "--json", str(link)],
        ["export", str(run), "--format", "json", "--out", str(link)],
        ["urdf", "--model", "pendulum", "--out", str(link)],
        ["simulate", "--model", "pendulum", "--duration", "0.1", "--out", str(tmp_path / "sim"),
         "--video", str(link)],
        ["inspect", str(run), "--draw", str(link)],
    ]


@pytest.mark.parametrize("live", [False, True])
def test_a_symlink_as_output_file_is_refused(live, tmp_path, capsys):
    target = tmp_path / "target.txt"
    if live:
        target.write_text("old content")
    suffixes = {"validate": ".json", "export": ".json", "urdf": ".urdf", "simulate": ".gif", "inspect": ".png"}
    commands = _file_commands(tmp_path, tmp_path / "placeholder")
    capsys.readouterr()
    for argv in commands:
        link = tmp_path / f"L{suffixes[argv[0]]}"
        if link.is_symlink():
            link.unlink()
        link.symlink_to(target)
        argv = [str(link) if a.endswith("placeholder") else a for a in argv] + (["--overwrite"] if live else [])
        line = one_line_failure(capsys, argv, match="is a symbolic link to")
        assert ("does not exist" in line) != live, line
        assert link.is_symlink() and os.readlink(link) == str(target), argv  # the link is untouched
        assert (target.read_text() == "old content") if live else not target.exists(), argv
    assert not (tmp_path / "sim").exists()


# --- finding 10: no command destroys or mixes into another's files ----------------------------------------

def test_replay_refuses_a_simulate_directory_even_with_overwrite(tmp_path, capsys):
    run = tiny_neat_run(tmp_path, generations=1)
    sim = tmp_path / "sim"
    assert main(["simulate", "--model", "pendulum", "--duration", "0.2", "--out", str(sim)]) == 0
    capsys.readouterr()
    before = snapshot(sim)
    one_line_failure(capsys, ["replay", str(run), "--out", str(sim), "--overwrite"], match="holds simulate's results")
    assert snapshot(sim) == before
    rep = tmp_path / "rep"
    assert main(["replay", str(run), "--out", str(rep)]) == 0
    capsys.readouterr()
    before = snapshot(rep)
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.2", "--out", str(rep),
                              "--overwrite"], match="another command's results")
    assert snapshot(rep) == before
    # each still replaces its own results with --overwrite
    assert main(["simulate", "--model", "pendulum", "--duration", "0.2", "--out", str(sim), "--overwrite"]) == 0
    assert main(["replay", str(run), "--out", str(rep), "--overwrite"]) == 0


def test_nothing_writes_into_a_runs_checkpoints(tmp_path, capsys):
    run = tiny_neat_run(tmp_path, generations=1)
    capsys.readouterr()
    before = snapshot(run)
    one_line_failure(capsys, ["replay", str(run), "--out", str(run / "checkpoints")], match="inside the checkpoints")
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.2", "--out",
                              str(run / "checkpoints" / "sim")], match="inside the checkpoints")
    one_line_failure(capsys, ["urdf", "--model", "pendulum", "--out", str(run / "checkpoints" / "p.urdf")],
                     match="inside the checkpoints")
    assert snapshot(run) == before


@pytest.mark.parametrize("name", ["best.json", "run.json", "config.ini", "stats.csv"])
def test_urdf_and_export_do_not_take_over_a_runs_files(name, tmp_path, capsys):
    run = tiny_neat_run(tmp_path, generations=1)
    capsys.readouterr()
    before = snapshot(run)
    one_line_failure(capsys, ["urdf", "--model", "standing", "--out", str(run / name), "--overwrite"],
                     match="is a file another command wrote")
    one_line_failure(capsys, ["export", str(run), "--format", "json", "--out", str(run / name), "--overwrite"],
                     match="is a file another command wrote")
    assert snapshot(run) == before


def test_a_system_directory_is_refused_as_out(monkeypatch, capsys):
    import swingbullet.commands.simulate as sim_cmd

    def never(*a, **k):  # should the check regress, fail before anything lands in / (the tests may run as root)
        raise AssertionError("simulate went on to write into a system directory")
    monkeypatch.setattr(sim_cmd, "results_dir", never)
    monkeypatch.setattr("swingbullet.commands.urdf.write_atomic", never)
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.1", "--out", "/"],
                     match="is a system directory")
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.1", "--out", "/usr/../etc"],
                     match="is a system directory")
    one_line_failure(capsys, ["urdf", "--model", "pendulum", "--out", "/etc/p.urdf"], match="is a system directory")


# --- finding 4: tools/cross_score.py refuses a model mismatch, warns on other differences -------------------

def _cross_score():
    import importlib.util
    from hardening_helpers import ROOT
    spec = importlib.util.spec_from_file_location("cross_score", ROOT / "tools" / "cross_score.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_cross_score_refuses_two_models_and_warns_on_other_differences(tmp_path, capsys):
    from evolution_helpers import evolve, tiny_config
    pend = tiny_neat_run(tmp_path, generations=1)
    (tmp_path / "g").mkdir()
    standing = tmp_path / "g" / "standing"
    assert evolve("--config", str(tiny_config(tmp_path / "g", "ga_standing.ini", pop=4, episode=0.2,
                                             generations=1)), "--workers", "1", "--out", str(standing)) == 0
    short = tmp_path / "short"
    (tmp_path / "s").mkdir()
    assert evolve("--config", str(tiny_config(tmp_path / "s", episode=1.0, generations=1)), "--workers", "1",
                  "--out", str(short)) == 0
    capsys.readouterr()
    cs = _cross_score()
    assert cs.main([str(pend), str(standing)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a pendulum run" in err[0] and "a standing run" in err[0], err
    assert cs.main([str(pend), str(short)]) == 0
    err = capsys.readouterr().err
    assert "differ: episode length 3.0 s against 1.0 s" in err, err


# --- finding 5: --network that a --config does not have is refused, not half-applied ------------------------

def test_evolve_refuses_a_network_its_config_does_not_have(tmp_path, capsys):
    from swingbullet.evolution.run_config import config_dir
    out = tmp_path / "D"
    line = one_line_failure(capsys, ["evolve", "--config", str(config_dir() / "neat_standing_rising.ini"),
                                     "--network", "recurrent", "--generations", "1", "--out", str(out)],
                            match="--network recurrent does not match")
    assert "feedforward" in line and "neat_standing_recurrent.ini" in line
    assert not out.exists()
    one_line_failure(capsys, ["evolve", "--algo", "ga", "--network", "recurrent", "--generations", "1",
                              "--out", str(out)], match="a GA network is feed-forward")
    assert not out.exists()


# --- finding 8: the GA's weight scales are bounded -----------------------------------------------------------

@pytest.mark.parametrize("key, value", [("weight_init_std", "1e308"), ("mutation_power", "1e308"),
                                        ("weight_init_std", "nan"), ("mutation_power", "nan"),
                                        ("mutation_power", "inf")])
def test_ga_weight_scales_are_bounded(key, value, tmp_path, capsys):
    from evolution_helpers import tiny_config
    cfg = tiny_config(tmp_path, "ga_pendulum.ini", generations=1, **{key: value})
    out = tmp_path / "D"
    line = one_line_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "1", "--out", str(out)],
                            match=f"[GA] {key} must be")
    assert "at most 100" in line
    assert not out.exists()


# --- finding 9: ratios of noise-level energies are "-" / null ------------------------------------------------

def test_efficiency_of_a_rider_doing_nothing_is_not_a_number(tmp_path, capsys):
    from swingbullet.pump_metrics import RATIO_NOISE_J
    out = tmp_path / "X"
    assert main(["simulate", "--model", "seated", "--controller", "none", "--duration", "1", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    pumping = json.loads((out / "summary.json").read_text())["pumping"]
    assert abs(pumping["swing_energy_gained_J"]) < RATIO_NOISE_J  # the case under test: noise-level energies
    assert pumping["mechanical_efficiency"] is None and pumping["effort_per_joule_gained"] is None
    line = next(ln for ln in err.splitlines() if "pumping:" in ln)
    assert "efficiency - " in line and ", - J per J gained" in line, line


def test_a_pareto_point_with_no_effort_keeps_its_zero_power():
    from swingbullet.commands.pareto import number_or_nan
    assert number_or_nan(0.0) == 0.0 and math.isnan(number_or_nan(None)) and number_or_nan(3) == 3.0


def test_pareto_png_without_any_gain_draws_the_amplitudes_not_empty_axes(tmp_path, monkeypatch):
    import matplotlib.figure
    from swingbullet.evolution.pareto import ParetoPoint, plot
    seen = {}
    real = matplotlib.figure.Figure.savefig

    def spy(fig, *a, **k):
        ax = fig.axes[0]
        seen.update(xlim=ax.get_xlim(), ylim=ax.get_ylim(), xticks=list(ax.get_xticks()))
        return real(fig, *a, **k)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", spy)
    pts = [ParetoPoint(weight=w, seed=1, run_dir="r", best_fitness=0.0, max_amplitude_deg=a,
                       effort_per_joule=math.inf, metabolic_J=0.0, gained_J=0.0, mean_metabolic_power_W=0.0,
                       switches_per_half_cycle_median=0.0, pump_angle_mean_deg=math.nan,
                       pump_angle_sd_deg=math.nan) for w, a in ((0.0, 10.0), (1.0, 12.0))]
    plot(pts, tmp_path / "p.png", "effort_scale")
    assert seen["xticks"] == [] and seen["xlim"] == (0.0, 1.0)
    assert seen["ylim"][0] == 0.0 and seen["ylim"][1] > 12.0  # the amplitudes are on the axes


# --- findings 11-13: a sweep's runs keep their cell; one model, one length, one generation count ---------------

_TINY_SWEEP = ["--algo", "ga", "--model", "pendulum", "--set", "GA.population_size=6", "--set", "GA.hidden_layers=4",
               "--set", "swingbullet.episode=2", "--generations", "1", "--workers", "1", "--seeds", "1",
               "--grid", "GA.crossover_method=uniform,average"]


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sw") / "SW"
    assert main(["sweep", *_TINY_SWEEP, "--out", str(out)]) == 0
    return out


def test_runs_of_a_sweep_are_labelled_with_their_cell(tiny_sweep, capsys):
    from swingbullet.inspection.comparison import _unique_labels
    from swingbullet.inspection.source import load_genome
    runs = sorted((tiny_sweep / "runs").glob("*/seed-1"))
    assert len(runs) == 2
    labels = _unique_labels([load_genome(r) for r in runs])
    for run, label in zip(runs, labels):
        assert label.startswith(f"{run.parent.name}/seed-1 "), label
    line = one_line_failure(capsys, ["inspect", str(tiny_sweep)], match="it is a sweep")
    assert f"{tiny_sweep / 'runs'}/<cell>/seed-N" in line and str(runs[0]) in line


def test_a_sweep_refuses_a_run_extended_on_its_own(tiny_sweep, tmp_path, capsys):
    import shutil
    sw = tmp_path / "SW"
    shutil.copytree(tiny_sweep, sw)
    run = next((sw / "runs").glob("*/seed-1"))
    assert main(["evolve", "--resume", "--generations", "2", "--workers", "1", "--out", str(run)]) == 0
    capsys.readouterr()
    before = snapshot(sw)
    one_line_failure(capsys, ["sweep", *_TINY_SWEEP, "--resume", "--out", str(sw)],
                     match="has 2 generations, the sweep 1")
    assert snapshot(sw) == before


def test_a_sweep_refuses_a_grid_over_the_model(tmp_path, capsys):
    out = tmp_path / "SW"
    one_line_failure(capsys, ["sweep", "--algo", "ga", "--model", "pendulum", "--generations", "1", "--seeds", "1",
                              "--grid", "swingbullet.model=pendulum,standing", "--out", str(out)],
                     match="crosses models")
    assert not out.exists()


def test_sweep_outputs_count_generations_from_zero_as_stats_csv(tiny_sweep, monkeypatch):
    import matplotlib.axes
    table = (tiny_sweep / "table.md").read_text()
    assert "at generation 0 (the last; generations counted from 0" in table
    gens = {int(r.split(",")[0]) for r in (next((tiny_sweep / "runs").glob("*/seed-1")) / "stats.csv")
            .read_text().splitlines()[1:]}
    assert gens == {0}
    xs, labels = [], []
    real_errorbar, real_xlabel = matplotlib.axes.Axes.errorbar, matplotlib.axes.Axes.set_xlabel
    monkeypatch.setattr(matplotlib.axes.Axes, "errorbar", lambda ax, x, *a, **k: xs.extend(x) or
                        real_errorbar(ax, x, *a, **k))
    monkeypatch.setattr(matplotlib.axes.Axes, "set_xlabel", lambda ax, t, *a, **k: labels.append(t) or
                        real_xlabel(ax, t, *a, **k))
    assert main(["sweep", *_TINY_SWEEP, "--resume", "--out", str(tiny_sweep)]) == 0  # rewrites sweep.png
    assert xs and all(abs(x) < 0.5 for x in xs), xs  # generation 0 drawn at 0 (dodged by < 0.25)
    assert any("0 = the random start" in t for t in labels), labels


# --- finding 15: small messages ---------------------------------------------------------------------------

def test_a_bad_neat_number_names_its_key(tmp_path, capsys):
    from evolution_helpers import tiny_config
    cfg = tiny_config(tmp_path, generations=1)
    cfg.write_text(cfg.read_text().replace("pop_size = 8", "pop_size = nan"))
    one_line_failure(capsys, ["evolve", "--config", str(cfg), "--out", str(tmp_path / "D")],
                     match="[NEAT] pop_size = nan is not a whole number")


def test_the_api_population_message_names_the_config_not_a_temporary_file(tmp_path):
    import swingbullet as sb
    from swingbullet.evolution.run_config import config_dir
    with pytest.raises(UserError) as info:
        sb.evolve(tmp_path / "D", population=10**9)
    msg = str(info.value)
    assert msg.startswith(f"{config_dir() / 'neat_pendulum.ini'} (with population = 1000000000): "), msg
    assert not (tmp_path / "D").exists()


def test_export_of_an_rl_run_says_export_refuses_it_without_the_rl_extra(tmp_path, monkeypatch, capsys):
    import swingbullet.rl as rl

    def missing():
        raise UserError(rl.INSTALL_HINT)
    monkeypatch.setattr(rl, "require", missing)
    run = tmp_path / "RL"
    run.mkdir()
    (run / "run.json").write_text(json.dumps({"kind": "rl", "algo": "ppo"}))
    one_line_failure(capsys, ["export", str(run)], match="is a reinforcement-learning policy")


def test_train_resume_of_an_empty_run_json_says_so(tmp_path, capsys):
    run = tmp_path / "R"
    run.mkdir()
    (run / "run.json").write_text("")
    one_line_failure(capsys, ["train", "--resume", "--out", str(run)], match="run.json is empty")
    assert (run / "run.json").read_text() == ""
