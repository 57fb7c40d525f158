"""inspect / replay / compare / export on genomes the tests evolve or build, and every bad input.

The phase analysis is checked against scripted riders whose switching angle is
known; a hand-built NEAT genome that *is* the bang-bang rule must replay as
the bang-bang rider (stand at the bottom: mean 0, small sigma).
"""

from __future__ import annotations

import copy
import json
import math
import re

import numpy as np
import pytest

from swingbullet.cli import main
from swingbullet.episode import run_episode
from swingbullet.evolution.genome_io import network_from_best
from swingbullet.inspection.export import activate, export_network
from swingbullet.inspection.genome_view import graph_of
from swingbullet.inspection.phase import MIN_FIT_EVENTS, analyse, channels_for, pump_events
from swingbullet.inspection.source import load_genome
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

from evolution_helpers import evolve, tiny_config

CONTROL_STEP_DEG = 1.0  # deg: the bound on how late a decision taken once per control step can be here


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A tiny NEAT run and a tiny GA run on the pendulum (a few seconds each)."""
    tmp = tmp_path_factory.mktemp("runs")
    out = {}
    for algo, name, rep in (("neat", "neat_pendulum.ini", {}), ("ga", "ga_pendulum.ini", {}),
                            ("neat_full", "neat_pendulum.ini", {"inputs": "full", "output": "continuous"})):
        out[algo] = tmp / algo
        (tmp / f"cfg_{algo}").mkdir()
        cfg = tiny_config(tmp / f"cfg_{algo}", name=name, generations=2, **rep)
        assert evolve("--config", str(cfg), "--workers", "1", "--out", str(out[algo])) == 0
    return out


def _write(path, doc):
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture(scope="module")
def bangbang_genome(runs, tmp_path_factory):
    """best.json of a hand-built NEAT network: action = stand-ward when theta * theta_dot > 0, else squat
    (on the full inputs: theta and theta_dot with their signs)."""
    doc = json.loads((runs["neat_full"] / "best.json").read_text())
    with SwingWorld(load_params("pendulum")) as world:
        stand = float(world.action_for(world.posture("stand"))[0])
    doc["network"]["nodes"] = [
        {"key": 0, "activation": "tanh", "aggregation": "sum", "bias": 0.0, "response": 1.0},
        {"key": 7, "activation": "identity", "aggregation": "product", "bias": 0.0, "response": 1.0}]
    doc["network"]["connections"] = [
        {"in": -1, "out": 7, "weight": 1.0, "enabled": True}, {"in": -2, "out": 7, "weight": 1.0, "enabled": True},
        {"in": 7, "out": 0, "weight": 1e4 * math.copysign(1.0, stand), "enabled": True}]
    return _write(tmp_path_factory.mktemp("bb") / "best.json", doc)


@pytest.fixture(scope="module")
def pruned_genome(runs, tmp_path_factory):
    """The evolved genome plus a dead-end hidden node and a disabled connection."""
    doc = json.loads((runs["neat"] / "best.json").read_text())
    doc["network"]["nodes"].append({"key": 99, "activation": "sigmoid", "aggregation": "sum", "bias": 0.1,
                                    "response": 1.0})
    doc["network"]["connections"] += [{"in": -1, "out": 99, "weight": 0.5, "enabled": True},
                                      {"in": -2, "out": 0, "weight": 0.7, "enabled": False}]
    doc["network"]["connections"] = [c for c in doc["network"]["connections"]
                                     if not (c["in"] == -2 and c["out"] == 0 and c["enabled"])]
    return _write(tmp_path_factory.mktemp("pr") / "best.json", doc)


# --------------------------------------------------------------------------- inspect

def test_inspect_table_and_json(runs, capsys):
    assert main(["inspect", str(runs["neat"])]) == 0
    text = capsys.readouterr().out
    doc = json.loads((runs["neat"] / "best.json").read_text())
    for word in ("abs_theta", "max_abs_theta", "pendulum", "eq71", "generation", str(doc["fitness"]["total"]),
                 "changes in the replayed episode"):  # the shipped representation: the report's inputs
        assert word in text
    assert main(["inspect", str(runs["neat"] / "best.json"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["counts"]["nodes"] == len(doc["network"]["nodes"]) + 4
    assert info["counts"]["connections"] == len(doc["network"]["connections"])
    assert info["fitness"]["terms"] == doc["fitness"]["terms"] and info["model"] == "pendulum"
    assert [n["name"] for n in info["nodes"] if n["kind"] == "output"] == ["stand_if_positive"]
    assert info["length_changes"]["in_episode"] == doc["fitness"]["info"]["pumps"] + info["length_changes"]["first_move"]


def test_inspect_counts_and_prunes_unused(pruned_genome, capsys):
    assert main(["inspect", str(pruned_genome), "--json"]) == 0
    c = json.loads(capsys.readouterr().out)["counts"]
    assert (c["unused_hidden"], c["disabled"], c["unused_connections"]) == (1, 1, 1)
    assert main(["inspect", str(pruned_genome), "--json", "--prune"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert 99 not in [n["key"] for n in info["nodes"]]
    assert all(cn["enabled"] and cn["used"] for cn in info["connections"])


@pytest.mark.parametrize("algo", ["neat", "ga"])
def test_drawing_has_every_node(runs, pruned_genome, tmp_path, algo):
    g = graph_of(load_genome(runs[algo]).doc)
    svg, png = tmp_path / "net.svg", tmp_path / "net.png"
    assert main(["inspect", str(runs[algo]), "--draw", str(svg)]) == 0
    assert main(["inspect", str(runs[algo]), "--draw", str(png)]) == 0
    assert png.stat().st_size > 1000 and png.read_bytes()[:4] == b"\x89PNG"
    ids = re.findall(r'id="node-(-?\d+)"', svg.read_text())
    assert sorted(map(int, ids)) == sorted(n.key for n in g.nodes)
    assert len(re.findall(r'id="edge-', svg.read_text())) == len(g.connections)
    if algo == "neat":
        full, pruned = tmp_path / "full.svg", tmp_path / "pruned.svg"
        assert main(["inspect", str(pruned_genome), "--draw", str(full)]) == 0
        assert main(["inspect", str(pruned_genome), "--draw", str(pruned), "--prune"]) == 0
        n_full = len(re.findall(r'id="node-', full.read_text()))
        assert len(re.findall(r'id="node-', pruned.read_text())) == n_full - 1
        assert 'id="node-99"' not in pruned.read_text()


# --------------------------------------------------------------------------- phase analysis

class _Scripted:
    """Pendulum rider: stand once the swing is ``switch`` rad past the bottom, squat once it falls."""

    def __init__(self, world, switch: float) -> None:
        self.high = world.action_for(world.posture("stand"))
        self.low = world.action_for(world.posture("squat"))
        self.switch = switch

    def reset(self) -> None:
        self.standing = False

    def act(self, obs):
        past = obs[0] * math.copysign(1.0, obs[1])
        if past >= self.switch:
            self.standing = True
        elif past < 0:
            self.standing = False
        return self.high if self.standing else self.low


@pytest.mark.parametrize("switch_deg", [0.0, 6.0])
def test_phase_recovers_the_switching_angle(switch_deg):
    """A rider deciding every 1/240 s is at most one step (|theta_dot| dt) late: mean = switch, sigma small."""
    with SwingWorld(load_params("pendulum", overrides={"sim.control_hz": "240"})) as world:
        world.reset(math.radians(10.0))
        rec = run_episode(world, _Scripted(world, math.radians(switch_deg)), 12.0)
        events = pump_events(rec, channels_for(world))
        stats = analyse(events)
    stand = stats["stand"]
    late = math.degrees(max(abs(e.theta_dot) for e in events) * rec.dt)  # deg: one control step at full speed
    assert stand["count"] >= 6 and late < 1.0
    for e in events:
        if e.kind == "stand":
            assert switch_deg <= math.degrees(e.angle_past_bottom) <= switch_deg + late + 1e-9
    assert stand["angle_past_bottom_mean_deg"] == pytest.approx(switch_deg, abs=late)
    assert stand["angle_past_bottom_std_deg"] < late
    if stand["count"] >= MIN_FIT_EVENTS:
        assert stand["fit_deg"]["mu"] == pytest.approx(switch_deg, abs=late)
        assert stand["fit_deg"]["sigma"] < late
    else:  # too few events for a Gaussian (tests/test_plots.py checks the fit itself)
        assert stand["fit_deg"] is None
    # squats follow the turning points (90 deg); one omega for the whole episode blurs the phase by a few deg
    assert stats["squat"]["phase_mean_deg"] == pytest.approx(90.0, abs=6.0)
    if switch_deg == 0.0:
        assert stand["phase_std_deg"] < 1.0 and min(stand["phase_mean_deg"], 180 - stand["phase_mean_deg"]) < 1.0


# --------------------------------------------------------------------------- replay

def test_replay_of_the_bangbang_genome(bangbang_genome, tmp_path):
    out = tmp_path / "rp"
    assert main(["replay", str(bangbang_genome), "--duration", "12", "--out", str(out)]) == 0
    for name in ("trajectory.csv", "summary.json", "angle.png", "energy.png", "pump_phase.png", "pump_events.csv",
                 "action_map.png", "amplitude.png", "pump_phase_amplitude.png"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    s = json.loads((out / "summary.json").read_text())
    pva = s["pump_phase_vs_amplitude"]  # bang-bang stands at the bottom whatever the amplitude
    assert pva["kind"] == "stand" and len(pva["points"]) >= 5
    assert abs(pva["slope_deg_per_deg"]) < 0.1
    assert all(abs(p["angle_past_bottom_deg"]) < 2.0 for p in pva["points"])
    assert s["energy_budget"]["muscle_positive_work_J"] > 0 and s["pumping"]["switches_per_half_cycle_median"] >= 1
    stand = s["pump_phase"]["stand"]
    assert abs(stand["angle_past_bottom_mean_deg"]) < CONTROL_STEP_DEG
    assert stand["angle_past_bottom_std_deg"] < CONTROL_STEP_DEG
    amp = s["amplitude"]
    assert amp["reference_controller"] == "bangbang"
    assert amp["ratio_to_reference"] == pytest.approx(1.0, abs=0.05)
    assert s["effort"]["work_J"]["positive"] > 0 and s["effort"]["metabolic_total_J"] > 0
    assert s["max_amplitude_deg"] > 20.0 and s["complete"] is True


def test_replay_reproduces_the_evolved_fitness(runs, tmp_path):
    out = tmp_path / "rp"
    assert main(["replay", str(runs["neat"]), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["fitness_replayed"]["same_episode_as_evolution"] is True
    assert s["fitness_replayed"]["total"] == s["genome"]["fitness_evolved"]


# --------------------------------------------------------------------------- compare

def test_compare_neat_against_ga(runs, bangbang_genome, tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", str(runs["neat"]), str(runs["ga"]), str(bangbang_genome), "--duration", "5",
                 "--out", str(out)]) == 0
    table = capsys.readouterr().out.splitlines()
    assert len(table) == 4 and "max_amplitude_deg" in table[0]
    rows = (out / "compare.csv").read_text().splitlines()
    assert len(rows) == 4
    assert {"neat", "ga"} <= {r["algo"] for r in json.loads((out / "compare.json").read_text())["rows"]}
    for name in ("amplitude.png", "fitness.png"):
        assert (out / name).stat().st_size > 1000


def test_compare_and_replay_videos(runs, bangbang_genome, tmp_path):
    """compare --video: the riders side by side (two per row); replay --video: the genome's episode."""
    import imageio.v2 as imageio
    clip = tmp_path / "side.mp4"
    assert main(["compare", str(runs["neat"]), str(bangbang_genome), "--duration", "2", "--out",
                 str(tmp_path / "cmp"), "--video", str(clip), "--video-size", "320x180", "--video-fps", "10"]) == 0
    with imageio.get_reader(clip) as r:
        frames = [f for f in r]  # list(r) asks len(), which is inf for ffmpeg
        assert r.get_meta_data()["fps"] == 10.0
    assert len(frames) == 20 and frames[0].shape == (180, 640, 3)
    left, right = frames[-1][:, :320].astype(int), frames[-1][:, 320:].astype(int)
    assert left.std() > 20 and right.std() > 20 and np.abs(left - right).mean() > 1.0  # two different riders
    gif = tmp_path / "rp" / "replay.gif"
    assert main(["replay", str(bangbang_genome), "--duration", "1", "--out", str(tmp_path / "rp"),
                 "--video", str(gif), "--video-fps", "10"]) == 0
    from PIL import Image
    with Image.open(gif) as im:
        assert im.n_frames == 10 and im.info["duration"] == 100


# --------------------------------------------------------------------------- export

@pytest.mark.parametrize("algo", ["neat", "ga"])
def test_export_reproduces_the_network(runs, tmp_path, algo):
    out = tmp_path / "net.json"
    assert main(["export", str(runs[algo]), "--format", "json", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["format_version"] == "1.0" and data["network_type"] == "feedforward"
    assert data["metadata"]["swingbullet"]["inputs"]["names"][:2] == ["theta", "theta_dot"]
    net = network_from_best(load_genome(runs[algo]).doc)
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = rng.normal(size=4)
        assert activate(data, list(x)) == pytest.approx(list(net.activate(list(x) if algo == "neat" else x)),
                                                        rel=1e-12, abs=1e-12)


def test_export_of_the_hand_built_network(bangbang_genome):
    data = export_network(load_genome(bangbang_genome))
    assert activate(data, [0.1, 0.1, 0.0, 0.0])[0] == pytest.approx(math.copysign(1.0, activate(
        data, [0.1, 0.1, 0.0, 0.0])[0]))
    assert np.sign(activate(data, [0.1, 0.1, 0, 0])[0]) == -np.sign(activate(data, [0.1, -0.1, 0, 0])[0])


# --------------------------------------------------------------------------- pickles and bad input

def test_pickles_need_trust(runs, capsys):
    cp = sorted((runs["neat"] / "checkpoints").glob("gen-*.pkl"))[-1]
    for path in (runs["neat"] / "best.pkl", cp):
        assert main(["inspect", str(path)]) == 2
        err = capsys.readouterr().err
        assert "--trust-pickle" in err and "best.json" in err and len(err.strip().splitlines()) == 1
    assert main(["inspect", str(cp), "--trust-pickle", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["source"]["kind"] == "checkpoint" and info["model"] == "pendulum"
    assert main(["inspect", str(runs["neat"] / "best.pkl"), "--trust-pickle"]) == 0


def _bad_inputs(runs, bangbang_genome, tmp):
    doc = json.loads((runs["neat"] / "best.json").read_text())
    broken = copy.deepcopy(doc)
    del broken["network"]["connections"]
    dangling = copy.deepcopy(doc)
    dangling["network"]["connections"].append({"in": -1, "out": 1234, "weight": 1.0, "enabled": True})
    (tmp / "garbage.json").write_text("{not json")
    (tmp / "garbage.pkl").write_bytes(b"\x80\x05garbage")
    (tmp / "empty").mkdir()
    export = tmp / "exported.json"
    export.write_text(json.dumps(export_network(load_genome(runs["neat"]))))
    out = str(tmp / "out")
    return {
        "missing file": ["inspect", str(tmp / "nope.json")],
        "corrupt json": ["inspect", str(tmp / "garbage.json")],
        "network missing": ["inspect", str(_write(tmp / "broken.json", broken))],
        "dangling connection": ["replay", str(_write(tmp / "dangling.json", dangling)), "--out", out],
        "corrupt pickle": ["inspect", str(tmp / "garbage.pkl"), "--trust-pickle"],
        "not a run dir": ["inspect", str(tmp / "empty")],
        "exported network": ["replay", str(export), "--out", out],
        "other model": ["replay", str(runs["neat"]), "--model", "standing", "--out", out],
        "inputs do not fit": ["replay", str(runs["neat"]), "--param", "pendulum.flywheel=true", "--out", out],
        "compare other body": ["compare", str(runs["neat"]), str(tmp / "nope.json"), "--out", out],
        "unknown export format": ["export", str(runs["neat"]), "--format", "onnx", "--out", str(tmp / "n.onnx")],
        "unknown drawing format": ["inspect", str(runs["neat"]), "--draw", str(tmp / "net.jpg")],
        "pickle untrusted in replay": ["replay", str(runs["neat"] / "best.pkl"), "--out", out],
    }


def test_bad_input_is_one_line_exit_2_nothing_written(runs, bangbang_genome, tmp_path, capsys):
    cases = _bad_inputs(runs, bangbang_genome, tmp_path)
    capsys.readouterr()
    for name, argv in cases.items():
        assert main(argv) == 2, name
        err = capsys.readouterr().err.strip()
        assert err.startswith("swingbullet: error:") and len(err.splitlines()) == 1, (name, err)
        assert not (tmp_path / "out").exists(), name
        assert not (tmp_path / "n.onnx").exists() and not (tmp_path / "net.jpg").exists(), name


def test_replay_counts_the_move_from_the_start_posture(bangbang_genome, tmp_path):
    """replay's posture changes: the pump events (changes between control steps, eq. 71's n) plus the move from the
    start posture, which together are every length change (recording.count_length_moves, inspect's count)."""
    from swingbullet import api
    from swingbullet.recording import count_length_moves, count_pumps
    rp = api.replay(bangbang_genome, duration=12.0, analyse=True)
    with SwingWorld(load_params("pendulum")) as world:
        world.reset(math.radians(rp.params.sim.theta0_deg))
        start = world.start_action
    moves = rp.posture_changes
    assert moves["between_control_steps"] == len(rp.events) > 5
    assert moves["total"] == moves["between_control_steps"] + moves["from_start_posture"]
    assert moves["total"] == count_length_moves(rp.rec.action, start)
    # (this network's first action is 0, the middle: no move yet; its first event is the squat after it)
    # a rider whose first action is to squat (the pendulum starts standing) has one move more than its events
    squat_first = rp.rec.action.copy()
    squat_first[0] = -start
    from dataclasses import replace
    from swingbullet.inspection.phase import channels_for, moves_from_start
    with SwingWorld(load_params("pendulum")) as world:
        chans = channels_for(world)
        assert moves_from_start(replace(rp.rec, action=squat_first), chans, start) == 1
        assert count_length_moves(squat_first[:1], start) == 1 and count_pumps(squat_first[:1]) == 0
        assert moves_from_start(replace(rp.rec, action=np.tile(start, (len(squat_first), 1))), chans, start) == 0
    out = tmp_path / "rp"
    assert main(["replay", str(bangbang_genome), "--duration", "12", "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["posture_changes"] == moves
