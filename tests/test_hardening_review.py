"""Hostile-user findings of the review: each bad input is one line, exit 2, nothing written.

Every test here failed on the code before its fix (a traceback, exit 0/1, or a silent wrong run).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from swingbullet.cli import main

from evolution_helpers import tiny_config, tiny_neat_run
from hardening_helpers import ROOT, one_line_failure


@pytest.fixture(scope="module")
def neat_run(tmp_path_factory):
    return tiny_neat_run(tmp_path_factory.mktemp("neatrun"), generations=1)


def _best_with(neat_run: Path, tmp: Path, change) -> Path:
    doc = json.loads((neat_run / "best.json").read_text())
    change(doc)
    path = tmp / "b.json"
    path.write_text(json.dumps(doc))
    return path


# --- finding 1: config.text of best.json --------------------------------------------------------

def _garbage_text(doc):
    doc["config"]["text"] = "garbage"


def _no_neat_sections(doc):
    doc["config"]["text"] = "[swingbullet]\nepisode = 3\n"


@pytest.mark.parametrize("change", [_garbage_text, _no_neat_sections], ids=["garbage", "no-sections"])
@pytest.mark.parametrize("cmd", ["inspect", "replay", "export", "compare"])
def test_best_json_with_bad_config_text_is_refused(cmd, change, neat_run, tmp_path, capsys):
    best = _best_with(neat_run, tmp_path, change)
    out = tmp_path / "X"
    argv = {"inspect": ["inspect", str(best)],
            "replay": ["replay", str(best), "--duration", "1", "--out", str(out)],
            "export": ["export", str(best), "--format", "json", "--out", str(out)],
            "compare": ["compare", str(best), str(neat_run), "--duration", "1", "--out", str(out)]}[cmd]
    one_line_failure(capsys, argv, match="config.text")
    assert not out.exists()


# --- finding 2: --urdf with impossible physics ---------------------------------------------------

def _pendulum_urdf(tmp: Path, old: str, new: str) -> Path:
    text = (ROOT / "urdf" / "pendulum.urdf").read_text()
    assert old in text
    path = tmp / "pm.urdf"
    path.write_text(text.replace(old, new, 1))
    return path


URDF_CASES = [
    ("negative-mass", '<mass value="70" />', '<mass value="-70" />', "mass"),
    ("nan-mass", '<mass value="70" />', '<mass value="nan" />', "not finite"),
    ("huge-mass", '<mass value="70" />', '<mass value="1e308" />', "mass"),
    ("lower-above-upper", 'lower="2.5" upper="3.5"', 'lower="3.5" upper="2.5"', "lower 3.5 > upper 2.5"),
    ("negative-inertia", 'ixx="1e-06"', 'ixx="-1"', "inertia ixx"),
    ("inf-origin", '<origin xyz="0 0 -1.25"', '<origin xyz="0 0 inf"', "not finite"),
]


@pytest.mark.parametrize("old,new,match", [c[1:] for c in URDF_CASES], ids=[c[0] for c in URDF_CASES])
def test_impossible_urdf_is_refused_before_anything_is_written(old, new, match, tmp_path, capsys):
    urdf = _pendulum_urdf(tmp_path, old, new)
    out = tmp_path / "u3"
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--urdf", str(urdf), "--duration", "1",
                              "--out", str(out)], match=match)
    assert not out.exists()


def test_impossible_urdf_refused_by_the_api(tmp_path):
    import swingbullet as sb
    from swingbullet.errors import UserError
    urdf = _pendulum_urdf(tmp_path, '<mass value="70" />', '<mass value="-70" />')
    with pytest.raises(UserError, match="mass"):
        sb.simulate("pendulum", duration=0.5, urdf=urdf)


def test_shipped_urdfs_pass_the_check():
    from swingbullet.urdf_check import check_urdf
    for path in sorted((ROOT / "urdf").glob("*.urdf")):
        check_urdf(path)


# --- finding 3: the Python API -------------------------------------------------------------------

@pytest.mark.parametrize("kw,match", [
    ({"generations": 1.5}, "generations must be a whole number, got"),
    ({"generations": True}, "generations must be a whole number, got"),
    ({"population": 4.0}, "population must be a whole number, got"),
    ({"workers": 1.5}, "workers must be a whole number, got"),
    ({"seed": 2.5}, "seed must be a whole number, got"),
    ({"seed": False}, "seed must be a whole number, got"),
    ({"generations": 0}, "generations must be at least 1"),
], ids=["gen-1.5", "gen-bool", "pop-float", "workers-1.5", "seed-2.5", "seed-bool", "gen-0"])
def test_api_evolve_refuses_non_integer_counts(kw, match, tmp_path):
    import swingbullet as sb
    from swingbullet.errors import UserError
    args = {"model": "pendulum", "generations": 1, "population": 4, "workers": 1, **kw}
    out = tmp_path / "run"
    with pytest.raises(UserError, match=match):
        sb.evolve(out=out, **args)
    assert not out.exists()


def test_api_load_run_of_an_rl_run_is_one_user_error(tmp_path):
    import swingbullet as sb
    from swingbullet.errors import UserError
    from swingbullet.rl.rundir import RUN_FORMAT
    run = tmp_path / "rl"
    run.mkdir()
    (run / "run.json").write_text(json.dumps({"format": RUN_FORMAT, "kind": "rl"}))
    with pytest.raises(UserError, match="RL run"):
        sb.load_run(run)


def test_api_simulate_checks_the_video_path_up_front(tmp_path, monkeypatch):
    import swingbullet as sb
    import swingbullet.api as api
    from swingbullet.errors import UserError

    def no_episode(*a, **k):
        raise AssertionError("simulated before the video path was checked")
    monkeypatch.setattr(api, "_episode", no_episode)
    with pytest.raises(UserError, match="video"):
        sb.simulate("pendulum", duration=0.5, video="/proc/x.gif")
    (tmp_path / "f").write_text("")
    with pytest.raises(UserError, match="video"):
        sb.simulate("pendulum", duration=0.5, video=tmp_path / "f" / "x.gif")


@pytest.mark.parametrize("params", [[1, 2], "swing.length=2", 3])
def test_api_simulate_params_not_a_mapping(params):
    import swingbullet as sb
    from swingbullet.errors import UserError
    with pytest.raises(UserError, match="params must be a mapping"):
        sb.simulate("pendulum", duration=0.5, params=params)


# --- finding 4: NEAT config numbers --------------------------------------------------------------

NEAT_CASES = [
    ("rate-nan", {"weight_mutate_rate": "nan"}, "[DefaultGenome] weight_mutate_rate must be a finite number"),
    ("rate-above-1", {"conn_add_prob": "1.5"}, "[DefaultGenome] conn_add_prob must be in [0, 1]"),
    ("max-inf", {"weight_max_value": "inf"}, "[DefaultGenome] weight_max_value must be a finite number"),
    ("stdev-1e308", {"bias_init_stdev": "1e308"}, "[DefaultGenome] bias_init_stdev = 1e+308 is beyond"),
    ("stdev-negative", {"weight_init_stdev": "-1"}, "[DefaultGenome] weight_init_stdev must not be negative"),
    ("threshold-negative", {"compatibility_threshold": "-1"},
     "[DefaultSpeciesSet] compatibility_threshold must be positive"),
    ("min-above-max", {"bias_min_value": "40"}, "[DefaultGenome] bias_min_value = 40 is above bias_max_value"),
    ("survival-2", {"survival_threshold": "2"}, "[DefaultReproduction] survival_threshold must be in [0, 1]"),
]


@pytest.mark.parametrize("replace,match", [c[1:] for c in NEAT_CASES], ids=[c[0] for c in NEAT_CASES])
def test_neat_config_numbers_are_checked(replace, match, tmp_path, capsys):
    cfg = tiny_config(tmp_path, generations=1, **replace)
    out = tmp_path / "run"
    one_line_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "1", "--out", str(out)], match=match)
    assert not out.exists()


def test_sweep_grid_nan_neat_rate_is_refused(tmp_path, capsys):
    cfg = tiny_config(tmp_path, generations=1)
    out = tmp_path / "sweep"
    one_line_failure(capsys, ["sweep", "--config", str(cfg), "--grid", "DefaultGenome.weight_mutate_rate=nan,0.5",
                              "--seeds", "1", "--workers", "1", "--out", str(out)],
                     match="weight_mutate_rate must be a finite number")
    assert not out.exists()


def test_shipped_neat_configs_pass_the_number_checks():
    from swingbullet.evolution.neat_run import load_neat_config
    from swingbullet.evolution.run_config import config_dir, load_run_config
    paths = sorted(p for p in config_dir().glob("neat_*.ini"))
    assert paths
    for path in paths:
        load_neat_config(load_run_config(path).neat_text, where=str(path))


# --- finding 5: GA hidden_layers bounded as best.json is -----------------------------------------

@pytest.mark.parametrize("layers,match", [
    ("100000", "hidden_layers must be at most 62 layers of 1 to 10000 nodes"),
    (" ".join(["2"] * 70), "hidden_layers must be at most 62 layers"),
    ("5000 5000", "give more than 10000000 weights"),
], ids=["100000-nodes", "70-layers", "25M-weights"])
def test_ga_hidden_layers_checked_up_front(layers, match, tmp_path, capsys):
    cfg = tiny_config(tmp_path, "ga_pendulum.ini", generations=1)
    cfg.write_text(cfg.read_text().replace("hidden_layers = 6", f"hidden_layers = {layers}"))
    out = tmp_path / "run"
    one_line_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "1", "--out", str(out)], match=match)
    assert not out.exists()


# --- finding 6: physical parameters have sane ranges ---------------------------------------------

@pytest.mark.parametrize("model,param,match", [
    ("pendulum", "pendulum.mass=1e308", "pendulum.mass must be at most 10000 kg"),
    ("pendulum", "pendulum.l_squat=1e6", "pendulum.l_squat must be at most 100 m"),
    ("pendulum", "pendulum.flywheel_radius=1e200", "pendulum.flywheel_radius must be at most 100 m"),
    ("standing", "swing.rope_mass=1e20", "swing.rope_mass must be at most 10000 kg"),
    ("seated", "seated.height=1e9", "seated.height must be at most 100 m"),
], ids=["pendulum-mass", "pendulum-length", "flywheel-radius", "rope-mass", "seated-height"])
def test_physical_parameters_have_sane_ranges(model, param, match, tmp_path, capsys):
    out = tmp_path / "s"
    one_line_failure(capsys, ["simulate", "--model", model, "--param", param, "--duration", "1", "--out", str(out)],
                     match=match)
    assert not out.exists()


def test_parameters_at_the_range_limits_still_run(tmp_path):
    import swingbullet as sb
    rec = sb.simulate("pendulum", duration=1.0, params={"pendulum.mass": 1e4})
    assert rec.summary()["max_amplitude_deg"] > 0


# --- finding 7: a cycle in a feedforward best.json ----------------------------------------------

def _add_cycle(doc):
    net = doc["network"]
    assert net["kind"] == "feedforward"
    out = net["output_keys"][0]
    hidden = next(n["key"] for n in net["nodes"] if n["key"] not in net["output_keys"])
    net["connections"] = [cn for cn in net["connections"] if (cn["in"], cn["out"]) != (out, hidden)]
    net["connections"].append({"in": hidden, "out": out, "weight": 0.5, "enabled": True})
    net["connections"].append({"in": out, "out": hidden, "weight": 0.5, "enabled": True})


@pytest.mark.parametrize("cmd", ["inspect", "replay", "export"])
def test_feedforward_best_json_with_a_cycle_is_refused(cmd, neat_run, tmp_path, capsys):
    best = _best_with(neat_run, tmp_path, _add_cycle)
    out = tmp_path / "X"
    argv = {"inspect": ["inspect", str(best)],
            "replay": ["replay", str(best), "--duration", "1", "--out", str(out)],
            "export": ["export", str(best), "--format", "json", "--out", str(out)]}[cmd]
    line = one_line_failure(capsys, argv, match="cycle")
    assert " -> " in line
    assert not out.exists()


def test_a_disabled_back_connection_is_no_cycle(neat_run, tmp_path, capsys):
    def disabled(doc):
        _add_cycle(doc)
        doc["network"]["connections"][-1]["enabled"] = False
    best = _best_with(neat_run, tmp_path, disabled)
    assert main(["inspect", str(best)]) == 0


# --- finding 8: small slips ----------------------------------------------------------------------

@pytest.mark.parametrize("what,match", [
    ("devnull", "is not a regular file"),
    ("directory", "is a directory"),
    ("empty", "is empty"),
    ("missing", "not found"),
])
def test_evolve_config_says_what_the_path_is(what, match, tmp_path, capsys):
    path = {"devnull": Path("/dev/null"), "directory": tmp_path, "empty": tmp_path / "e.ini",
            "missing": tmp_path / "nosuch.ini"}[what]
    if what == "empty":
        path.write_text("")
    out = tmp_path / "run"
    one_line_failure(capsys, ["evolve", "--config", str(path), "--out", str(out)], match=match)
    import swingbullet as sb
    from swingbullet.errors import UserError
    with pytest.raises(UserError, match=match):  # the API's population= path reads the file itself
        sb.evolve(out=out, config=path, population=4, generations=1)
    assert not out.exists()


@pytest.mark.parametrize("what,match", [
    ("devnull", "is not a regular file"),
    ("directory", "is a directory"),
    ("missing", "not found"),
])
def test_simulate_config_says_what_the_path_is(what, match, tmp_path, capsys):
    path = {"devnull": Path("/dev/null"), "directory": tmp_path, "missing": tmp_path / "nosuch.toml"}[what]
    out = tmp_path / "sim"
    one_line_failure(capsys, ["simulate", "--model", "pendulum", "--config", str(path), "--duration", "1",
                              "--out", str(out)], match=match)
    assert not out.exists()


@pytest.mark.parametrize("only", ["", ",", "period_10,", " "])
def test_validate_only_refuses_an_empty_name(only, monkeypatch, capsys):
    from swingbullet.commands import validate

    def no_run(*a, **k):
        raise AssertionError("checks ran")
    monkeypatch.setattr(validate, "run_checks", no_run)
    one_line_failure(capsys, ["validate", "--quick", "--only", only], match="empty check name")


def test_sweep_set_unknown_key_names_set(tmp_path, capsys):
    cfg = tiny_config(tmp_path, "ga_pendulum.ini", generations=1)
    out = tmp_path / "sweep"
    one_line_failure(capsys, ["sweep", "--config", str(cfg), "--grid", "GA.crossover_method=uniform,average",
                              "--set", "GA.nosuch=1", "--seeds", "1", "--out", str(out)],
                     match="unknown --set key 'GA.nosuch'")
    one_line_failure(capsys, ["sweep", "--config", str(cfg), "--grid", "GA.nosuch=1,2", "--seeds", "1",
                              "--out", str(out)], match="unknown --grid key 'GA.nosuch'")
    assert not out.exists()


@pytest.mark.parametrize("values", ["0,1,", ",0,1", "0,,1"])
def test_pareto_values_refuse_an_empty_item(values, tmp_path, capsys):
    cfg = tiny_config(tmp_path, fitness="effort", generations=1)
    out = tmp_path / "pareto"
    one_line_failure(capsys, ["pareto", "--config", str(cfg), "--weight", "W_model", "--values", values,
                              "--out", str(out)], match="empty item")
    assert not out.exists()


def test_validate_summary_counts_only_checked_rows(monkeypatch, capsys):
    from swingbullet import validation
    from swingbullet.validation.base import Check, CheckResult, row
    two = Check("checked_and_info", "one checked row, one info row", lambda quick: CheckResult(
        [row("checked", 1.0, 1.0, 0.1, "-"), row("info_only", 3.0, 1.0, None, "-")]))
    monkeypatch.setitem(validation.CHECKS, "checked_and_info", two)
    assert main(["validate", "--only", "checked_and_info"]) == 0
    err = capsys.readouterr().err
    assert "all 1 checked rows passed; 1 info rows" in err, err
