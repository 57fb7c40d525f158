"""Issue 10, proof 1: every bad input or refused request is one line on stderr, exit 2, nothing harmed.

Each case runs the command in-process and asserts the exit code, exactly one
stderr line without a traceback, and that the output location is
byte-identical before and after (or, for a new directory, still absent).
"""

from __future__ import annotations

import json
import math
import pickle
import shutil
from pathlib import Path

import pytest

from swingbullet.evolution.documents import sha256

from evolution_helpers import evolve, tiny_config, tiny_neat_run
from hardening_helpers import one_line_failure, run_cli, snapshot


@pytest.fixture(scope="module")
def neat_run(tmp_path_factory):
    return tiny_neat_run(tmp_path_factory.mktemp("neatrun"), generations=2)


@pytest.fixture(scope="module")
def ga_run(tmp_path_factory):
    base = tmp_path_factory.mktemp("garun")
    out = base / "run"
    assert evolve("--config", str(tiny_config(base, "ga_pendulum.ini", generations=2)), "--workers", "1",
                  "--out", str(out)) == 0
    return out


def _copy(run: Path, tmp: Path) -> Path:
    dst = tmp / "copy"
    shutil.copytree(run, dst)
    return dst


SIM = ["simulate", "--model", "pendulum"]
SWEEP = ["sweep", "--algo", "ga", "--grid", "GA.crossover_method=uniform,average", "--seeds", "1",
         "--generations", "1"]
# (id, argv with {out} for a new directory, text the line must contain)
NEW_DIR_CASES = [
    ("duration-1e308", SIM + ["--duration", "1e308"], "sim.duration must be at most"),
    ("duration-1e12", SIM + ["--duration", "1e12"], "sim.duration must be at most"),
    ("duration-1e-9", SIM + ["--duration", "1e-9"], "shorter than one control step"),
    ("theta0-400", SIM + ["--theta0", "400"], "theta0_deg must be at most 180"),
    ("physics-6e6", SIM + ["--param", "sim.physics_hz=6e6"], "physics_hz must be at most"),
    ("links-130", ["simulate", "--model", "standing", "--links", "130", "--duration", "0.2"],
     "swing.links must be at most 64"),
    ("memory", SIM + ["--param", "sim.duration=80000", "--param", "sim.physics_hz=20000",
                      "--param", "sim.control_hz=20000"], "GiB"),
    ("model-1e12", ["model", "damped_pendulum", "--param", "duration=1e12"], "samples"),
    ("evolve-episode-1e308", ["evolve", "--episode", "1e308"], "episode length"),
    ("evolve-workers-0", ["evolve", "--workers", "0"], "--workers must be at least 1"),
    ("evolve-cluster-scheme", ["evolve", "--cluster", "foo://bar"], "Dask scheduler"),
    ("evolve-generations-0", ["evolve", "--generations", "0"], "--generations"),
    ("sweep-episode-1e308", SWEEP + ["--set", "swingbullet.episode=1e308"], "episode length"),
    ("sweep-population-0", SWEEP + ["--grid", "GA.population_size=0,4"], "population_size must be between 2"),
    ("sweep-cluster-scheme", SWEEP + ["--cluster", "foo://bar"], "address scheme"),
    ("sweep-seeds-0", SWEEP[:-4] + ["--seeds", "0"], "--seeds must be at least 1"),
    ("train-steps-0", ["train", "--steps", "0"], "--steps"),
    ("train-workers-0", ["train", "--workers", "0"], "--workers"),
    ("train-theta0-400", ["train", "--theta0", "400"], "theta0_deg must be at most 180"),
    ("train-action-repeat-0", ["train", "--action-repeat", "0"], "--action-repeat: must be at least 1"),
    ("sweep-workers-0", SWEEP + ["--workers", "0"], "--workers must be at least 1"),
]


@pytest.mark.parametrize("argv,match", [c[1:] for c in NEW_DIR_CASES], ids=[c[0] for c in NEW_DIR_CASES])
def test_refused_before_anything_is_written(argv, match, tmp_path, capsys):
    out = tmp_path / "new"
    one_line_failure(capsys, argv + ["--out", str(out)], match=match)
    assert not out.exists()


def test_unreachable_cluster_leaves_no_directory(tmp_path, capsys):
    out = tmp_path / "new"
    one_line_failure(capsys, ["evolve", "--config", str(tiny_config(tmp_path)), "--cluster", "tcp://127.0.0.1:9",
                              "--out", str(out)], match="cannot reach the Dask scheduler")
    assert not out.exists()


@pytest.mark.parametrize("algo_key", ["pop_size", "population_size"])
def test_population_zero_refused(algo_key, tmp_path, capsys):
    name = "neat_pendulum.ini" if algo_key == "pop_size" else "ga_pendulum.ini"
    cfg = tiny_config(tmp_path, name, pop=0)
    out = tmp_path / "new"
    one_line_failure(capsys, ["evolve", "--config", str(cfg), "--out", str(out)], match="must be between 2")
    assert not out.exists()


@pytest.mark.parametrize("cmd", ["evolve", "simulate"])
def test_binary_config_file(cmd, tmp_path, capsys):
    cfg = tmp_path / "garbage.bin"
    cfg.write_bytes(bytes(range(256)) * 8)
    out = tmp_path / "new"
    argv = ["evolve", "--config", str(cfg)] if cmd == "evolve" else SIM + ["--config", str(cfg)]
    one_line_failure(capsys, argv + ["--out", str(out)])
    assert not out.exists()


def test_unwritable_outputs(tmp_path, capsys):
    one_line_failure(capsys, SIM + ["--duration", "0.5", "--out", "/proc/self/x"], match="not writable")
    f = tmp_path / "file"
    f.write_text("keep me")
    one_line_failure(capsys, SIM + ["--duration", "0.5", "--out", str(f)], match="is a file")
    one_line_failure(capsys, ["evolve", "--out", str(f)], match="is a file")
    assert f.read_text() == "keep me"


def test_gui_without_display(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "new"
    one_line_failure(capsys, SIM + ["--gui", "--out", str(out)], match="--gif")
    assert not out.exists()


def test_simulate_and_urdf_do_not_overwrite(tmp_path, capsys):
    out = tmp_path / "res"
    assert run_cli(SIM + ["--duration", "0.3", "--out", str(out)]).returncode == 0
    before = snapshot(out)
    one_line_failure(capsys, SIM + ["--duration", "0.3", "--out", str(out)], match="--overwrite")
    assert snapshot(out) == before
    assert run_cli(SIM + ["--duration", "0.4", "--out", str(out), "--overwrite"]).returncode == 0
    assert json.loads((out / "summary.json").read_text())["duration_s"] == pytest.approx(0.4, abs=0.02)
    urdf = tmp_path / "a.urdf"
    urdf.write_text("<robot name='mine'/>")
    one_line_failure(capsys, ["urdf", "--model", "standing", "--out", str(urdf)], match="--overwrite")
    assert urdf.read_text() == "<robot name='mine'/>"


def test_summary_json_is_strict(tmp_path):
    out = tmp_path / "res"
    assert run_cli(SIM + ["--duration", "0.3", "--out", str(out)]).returncode == 0
    json.loads((out / "summary.json").read_text(), parse_constant=lambda c: pytest.fail(f"{c} in summary.json"))


def test_second_start_says_how_to_continue(neat_run, capsys):
    before = snapshot(neat_run)
    one_line_failure(capsys, ["evolve", "--out", str(neat_run)], match="add --resume")
    one_line_failure(capsys, ["train", "--out", str(neat_run)], match="give another --out")
    assert snapshot(neat_run) == before


def test_resume_names_the_differing_flags(neat_run, capsys):
    before = snapshot(neat_run)
    line = one_line_failure(capsys, ["evolve", "--resume", "--seed", "4", "--algo", "ga", "--out", str(neat_run)])
    assert "--seed 4 (the run's: 3)" in line and "--algo ga (the run's: neat)" in line
    assert snapshot(neat_run) == before


def test_resume_without_a_run(tmp_path, capsys):
    one_line_failure(capsys, ["evolve", "--resume", "--out", str(tmp_path / "none")], match="no run to resume")
    assert not (tmp_path / "none").exists()


def test_foreign_checkpoint_is_refused(neat_run, ga_run, tmp_path, capsys):
    """A GA run's checkpoint dropped in place of the NEAT run's newest: refused unread, nothing deleted."""
    run = _copy(neat_run, tmp_path)
    newest = sorted((run / "checkpoints").glob("gen-*.pkl"))[-1]
    newest.write_bytes(sorted((ga_run / "checkpoints").glob("gen-*.pkl"))[-1].read_bytes())
    before = snapshot(run)
    one_line_failure(capsys, ["evolve", "--resume", "--generations", "3", "--out", str(run)],
                     match="does not match the hash")
    assert snapshot(run) == before


def test_crafted_checkpoint_cannot_run_code(neat_run, tmp_path, capsys):
    """Even with its hash written into run.json, a pickle that calls a function is refused."""
    run = _copy(neat_run, tmp_path)
    marker = tmp_path / "pwned"

    class Evil:
        def __reduce__(self):
            return (Path.touch, (marker,))
    raw = pickle.dumps({"format": "swingbullet-evolve-checkpoint-2", "x": Evil()})
    newest = sorted((run / "checkpoints").glob("gen-*.pkl"))[-1]
    newest.write_bytes(raw)
    doc = json.loads((run / "run.json").read_text())
    doc["checkpoints"][newest.name] = sha256(raw)
    (run / "run.json").write_text(json.dumps(doc))
    before = snapshot(run)
    one_line_failure(capsys, ["evolve", "--resume", "--generations", "3", "--out", str(run)],
                     match="cannot be loaded safely")
    assert not marker.exists()
    assert snapshot(run) == before


def test_edited_run_document_is_refused(neat_run, tmp_path, capsys):
    run = _copy(neat_run, tmp_path)
    doc = json.loads((run / "run.json").read_text())
    doc["config_text"] = doc["config_text"].replace("pop_size = 8", "pop_size = 9")
    (run / "run.json").write_text(json.dumps(doc))
    before = snapshot(run)
    one_line_failure(capsys, ["evolve", "--resume", "--out", str(run)], match="does not match its recorded hash")
    assert snapshot(run) == before


def _bad_best(doc: dict, case: str) -> dict:
    net = doc["network"]
    if case == "nan-weight":
        net["connections"][0]["weight"] = math.nan
    elif case == "string-weight":
        net["connections"][0]["weight"] = "0.5"
    elif case == "unknown-kind":
        net["kind"] = "lstm"
    elif case == "unknown-model":
        doc["model"] = "trampoline"
    elif case == "million-nodes":
        node = net["nodes"][0]
        net["nodes"] = [dict(node, key=1000 + i) for i in range(1_000_000)]
    elif case == "bool-bias":
        net["nodes"][0]["bias"] = True
    return doc


BEST_CASES = ["nan-weight", "string-weight", "unknown-kind", "unknown-model", "million-nodes", "bool-bias"]


@pytest.mark.parametrize("case", BEST_CASES)
@pytest.mark.parametrize("cmd", ["inspect", "export"])
def test_bad_best_json_is_refused(case, cmd, neat_run, tmp_path, capsys):
    doc = json.loads((neat_run / "best.json").read_text())
    bad = tmp_path / "best.json"
    bad.write_text(json.dumps(_bad_best(doc, case)))  # json writes NaN as a NaN token, as a careless tool would
    out = tmp_path / "exported.json"
    argv = [cmd, str(bad)] + (["--out", str(out)] if cmd == "export" else [])
    one_line_failure(capsys, argv)
    assert not out.exists()


def test_debug_shows_the_traceback_of_an_unexpected_error(monkeypatch, capsys, tmp_path):
    from swingbullet.cli import main
    import swingbullet.commands.params as params_cmd

    def boom(args):
        raise RuntimeError("surprise")
    monkeypatch.setattr(params_cmd, "run", boom)
    assert main(["params", "--model", "pendulum"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "rerun with swingbullet --debug" in err and "Traceback" not in err
    with pytest.raises(RuntimeError):
        main(["--debug", "params", "--model", "pendulum"])
