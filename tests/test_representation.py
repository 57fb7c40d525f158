"""The GA's representations: the report's sign-free inputs, binary posture outputs, and runs that use them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swingbullet.controllers import BangBangController
from swingbullet.episode import run_episode
from swingbullet.errors import UserError
from swingbullet.evolution.fitness import evaluate as score
from swingbullet.evolution.ga import GAConfig
from swingbullet.evolution.genome_io import controller_from_best, read_best
from swingbullet.evolution.network import MLP, MLPSpec, input_transform
from swingbullet.evolution.representation import (Representation, RepresentedController, SeedFeatures,
                                                  controller_from_blocks, io_blocks)
from swingbullet.params import load_params
from swingbullet.recording import half_cycle_peaks
from swingbullet.world import SwingWorld

from evolution_helpers import evolve, stats, tiny_config

SEED_BINARY = {"inputs": "seed", "seed_scale": "radians", "output": "binary", "binary_read": "argmax"}


def test_seed_features_in_radians_and_unit():
    f = SeedFeatures("radians", control_dt=0.1)
    out = [f(np.array([th, 0.0])) for th in (0.2, -0.3, 0.1)]
    np.testing.assert_allclose(out[0], [0.2, 0.0, 0.2, 0.2])
    np.testing.assert_allclose(out[1], [0.3, 0.5, 0.2, 0.3])
    np.testing.assert_allclose(out[2], [0.1, 0.4, 0.3, 0.3])
    f.reset()
    np.testing.assert_allclose(f(np.array([0.1, 0.0])), [0.1, 0.0, 0.1, 0.1])
    u = SeedFeatures("unit", control_dt=0.1)
    u(np.array([0.0, 0.0]))
    np.testing.assert_allclose(u(np.array([math.pi / 4, 0.0])),
                               [0.5, (math.pi / 4) / (math.pi * 0.1), 0.0, 0.5])


class _Fixed:
    def __init__(self, y):
        self.y = np.asarray(y, dtype=float)

    def activate(self, x):
        return self.y


def test_binary_decodings_pick_the_postures():
    enc = SeedFeatures("unit", 1 / 60)
    high, low = [-1.0, 0.0], [1.0, 0.0]
    pick = lambda y, d: RepresentedController(_Fixed(y), enc, 2, d, (high, low)).act(np.zeros(6)).tolist()
    assert pick([0.3], "binary_sign") == high and pick([-0.3], "binary_sign") == low
    assert pick([0.0], "binary_sign") == low
    assert pick([0.2, 0.1], "binary_argmax") == high and pick([0.1, 0.2], "binary_argmax") == low
    assert pick([0.5, 0.5], "binary_argmax") == high  # ties: output 0 (stand)


def test_ga_config_sizes_and_refusals():
    assert GAConfig(hidden_layers=(3,), **SEED_BINARY).mlp(4, 1).sizes == (4, 3, 2)
    assert GAConfig(hidden_layers=(3,), inputs="seed", output="binary").mlp(12, 5).sizes == (4, 3, 1)
    assert GAConfig(hidden_layers=(3,)).mlp(12, 5).sizes == (12, 3, 5)
    with pytest.raises(UserError, match=r"\[GA\] inputs must be one of full \| seed \| rising \| phase, got 'sed'"):
        GAConfig(inputs="sed")
    with pytest.raises(UserError, match="output must be one of"):
        GAConfig(output="bang")


@pytest.mark.parametrize("model", ["pendulum", "standing", "seated"])
def test_binary_postures_are_the_riders_named_postures(model):
    with SwingWorld(load_params(model, overrides={"sim.duration": 1.0})) as world:
        world.reset(0.1)
        centre, scale = input_transform(world)
        ins, outs = io_blocks(Representation("seed", "unit", "binary", "sign"), world, centre, scale)
        names = ("upright", "lean") if model == "seated" else ("stand", "squat")
        assert outs["postures"]["names"] == list(names)
        assert outs["postures"]["actions"][1] == world.action_for(world.posture(names[1])).tolist()
        assert ins["names"] == list(world.observation_names) and len(ins["network_names"]) == 4


def test_hand_built_seed_network_is_bang_bang():
    """|theta| > |theta_prev| (rising) -> stand: with the report's inputs that is one hidden unit, and it pumps
    exactly like the bang-bang controller."""
    # 6 s: the default (implicit, sim.muscles = bullet) length muscle pumps to ~40 deg by then; later, near the
    # top, the network's one-step-late switch (|th| - |th_prev|) moves the amplitude by more than 1 deg
    params = load_params("pendulum", overrides={"sim.duration": 6.0})
    with SwingWorld(params) as world:
        world.reset(math.radians(10))
        centre, scale = input_transform(world)
        ins, outs = io_blocks(Representation("seed", "radians", "binary", "sign"), world, centre, scale)
        spec = MLPSpec((4, 1, 1), "identity", "identity")
        w = np.array([1e3, 0.0, -1e3, 0.0, 0.0, 1.0, 0.0])  # hidden = 1000 (|th| - |th_prev|); out = hidden
        rec = run_episode(world, controller_from_blocks(MLP(spec, w), ins, outs), 6.0)
        world.reset(math.radians(10))
        ref = run_episode(world, BangBangController(world), 6.0)
    amp, amp_ref = (math.degrees(np.max(np.abs(half_cycle_peaks(r.theta)))) for r in (rec, ref))
    assert amp_ref > 30.0
    assert amp == pytest.approx(amp_ref, abs=1.0)


@pytest.fixture(scope="module")
def seed_rep_cfg(tmp_path_factory):
    return tiny_config(tmp_path_factory.mktemp("rep"), "ga_pendulum.ini", generations=2, **SEED_BINARY)


def test_seed_representation_run_rebuilds_and_is_deterministic(seed_rep_cfg, tmp_path):
    """best.json alone replays the rider to its evolved fitness; serial = 2 workers = stopped and resumed."""
    text = seed_rep_cfg.read_text()
    assert "inputs = seed" in text and "binary_read = argmax" in text
    assert evolve("--config", str(seed_rep_cfg), "--workers", "1", "--seed", "4", "--out", str(tmp_path / "s")) == 0
    doc = read_best(tmp_path / "s" / "best.json")
    assert doc.inputs["encoding"] == "seed" and doc.outputs["decoding"] == "binary_argmax"
    assert doc.network["sizes"][0] == 4 and doc.network["sizes"][-1] == 2
    overrides = dict(doc.param_overrides, **{"sim.duration": doc.episode_s})
    with SwingWorld(load_params(doc.model, overrides=overrides)) as world:
        world.reset(math.radians(doc.theta0_deg))
        rec = run_episode(world, controller_from_best(doc), doc.episode_s, energy=False)
    assert score(doc.fitness["preset"], rec).total == doc.fitness["total"]
    assert evolve("--config", str(seed_rep_cfg), "--workers", "2", "--seed", "4", "--out", str(tmp_path / "p")) == 0
    assert stats(tmp_path / "p") == stats(tmp_path / "s")
    out = tmp_path / "r"
    assert evolve("--config", str(seed_rep_cfg), "--workers", "1", "--seed", "4", "--generations", "1",
                  "--out", str(out)) == 0
    assert evolve("--resume", "--workers", "1", "--generations", "2", "--out", str(out)) == 0
    assert stats(out) == stats(tmp_path / "s")


def test_inspect_and_replay_read_a_seed_representation_run(seed_rep_cfg, tmp_path):
    from swingbullet.cli import main
    out = tmp_path / "run"
    assert evolve("--config", str(seed_rep_cfg), "--workers", "1", "--out", str(out)) == 0
    assert main(["inspect", str(out)]) == 0
    assert main(["replay", str(out), "--duration", "2", "--out", str(tmp_path / "replay")]) == 0
    assert main(["export", str(out), "--format", "json", "--out", str(tmp_path / "net.json")]) == 0


@pytest.mark.parametrize("model, postures", [("standing", ("stand", "squat")), ("seated", ("upright", "lean"))])
def test_humanoid_binary_run_acts_only_in_named_postures(model, postures, tmp_path):
    """A GA run of a humanoid with the study's sign-free inputs and binary output evolves, and its best
    genome's replay commands only the rider's two named postures (never a blend) and reproduces its fitness."""
    from swingbullet.cli import main
    cfg = tiny_config(tmp_path, f"ga_{model}.ini", generations=1, episode=3.0, inputs="seed", seed_scale="unit",
                      output="binary", binary_read="sign")
    out = tmp_path / "run"
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "2", "--out", str(out)) == 0
    doc = read_best(out / "best.json")
    assert doc.outputs["decoding"] == "binary_sign"
    assert doc.outputs["postures"]["names"] == list(postures)
    allowed = {tuple(a) for a in doc.outputs["postures"]["actions"]}
    overrides = dict(doc.param_overrides, **{"sim.duration": doc.episode_s})
    with SwingWorld(load_params(doc.model, overrides=overrides)) as world:
        world.reset(math.radians(doc.theta0_deg))
        rec = run_episode(world, controller_from_best(doc), doc.episode_s)
    assert {tuple(a) for a in rec.action.tolist()} <= allowed
    assert score(doc.fitness["preset"], rec).total == doc.fitness["total"]
    assert main(["replay", str(out), "--duration", "2", "--out", str(tmp_path / "replay")]) == 0


NEAT_SEED = {"inputs": "seed", "output": "binary", "binary_read": "argmax", "num_outputs": "2"}


def test_neat_with_the_seed_representation_runs_and_replays(tmp_path):
    """NEAT's [Representation]: the report's inputs and its two-output posture choice; best.json replays it."""
    from swingbullet.cli import main
    cfg = tiny_config(tmp_path, "neat_pendulum.ini", generations=2, **NEAT_SEED)
    out = tmp_path / "run"
    assert evolve("--config", str(cfg), "--workers", "1", "--seed", "3", "--out", str(out)) == 0
    doc = read_best(out / "best.json")
    assert doc.inputs["encoding"] == "seed" and doc.outputs["decoding"] == "binary_argmax"
    overrides = dict(doc.param_overrides, **{"sim.duration": doc.episode_s})
    with SwingWorld(load_params(doc.model, overrides=overrides)) as world:
        world.reset(math.radians(doc.theta0_deg))
        rec = run_episode(world, controller_from_best(doc), doc.episode_s, energy=False)
    assert score(doc.fitness["preset"], rec).total == doc.fitness["total"]
    high, low = doc.outputs["postures"]["actions"]
    assert all(list(a) in (high, low) for a in rec.action[:-1])  # only the two postures
    assert main(["inspect", str(out)]) == 0
    assert evolve("--config", str(cfg), "--workers", "2", "--seed", "3", "--out", str(tmp_path / "p")) == 0
    assert stats(tmp_path / "p") == stats(out)


@pytest.mark.parametrize("replace, match", [
    ({"inputs": "seed", "output": "binary", "binary_read": "argmax"}, "num_outputs = 2"),
    ({"inputs": "sign_free"}, "[Representation] inputs must be one of full | seed | rising"),
    ({"binary_read": "sign\nshape = round"}, "unknown key 'shape' in [Representation]"),
])
def test_neat_representation_bad_input_is_one_line(replace, match, tmp_path, capsys):
    cfg = tiny_config(tmp_path, "neat_pendulum.ini", **replace)
    out = tmp_path / "run"
    assert evolve("--config", str(cfg), "--workers", "1", "--out", str(out)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0] and "Traceback" not in err[0]
    assert not out.exists()


def test_config_hash_of_a_config_without_representation_is_as_before(tmp_path):
    """Runs started before NEAT configs had [Representation] still resume (their hash holds)."""
    import dataclasses
    import hashlib
    import json
    from swingbullet.evolution.documents import config_hash
    from swingbullet.evolution.run_config import load_run_config
    cfg = tiny_config(tmp_path, "neat_pendulum.ini")
    text = cfg.read_text()
    old = tmp_path / "old.ini"
    old.write_text(text[:text.index("[Representation]")])
    rc = load_run_config(old)
    assert rc.neat_representation is None
    d = dataclasses.asdict(rc)
    for k in ("generations", "path", "text", "neat_representation"):
        d.pop(k)
    assert config_hash(rc) == hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()
    assert config_hash(load_run_config(cfg)) != config_hash(rc)  # the section is part of what decides a run
