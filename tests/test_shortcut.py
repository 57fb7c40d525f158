"""Exact early ends of evaluation episodes (swingbullet.evolution.shortcut): same numbers, bit for bit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from swingbullet.evolution import shortcut
from swingbullet.evolution.evaluate import _context, evaluate_task
from swingbullet.evolution.ga import GeneticAlgorithm
from swingbullet.episode import run_episode
from swingbullet.evolution.network import ACTIVATIONS, MLP, MLPSpec
from swingbullet.evolution.representation import encoder_from
from swingbullet.evolution.run_config import default_config_path, load_run_config
from swingbullet.evolution.runner import spec_for

from evolution_helpers import evolve, stats, tiny_config

EPISODE_S = 12.0  # s: several periods after the earliest stop (~2.5-3 s)
REPRESENTATIONS = [dict(seed_scale="unit", binary_read="sign"), dict(seed_scale="radians", binary_read="sign"),
                   dict(seed_scale="unit", binary_read="argmax"), dict(seed_scale="radians", binary_read="argmax"),
                   dict(inputs="rising", binary_read="sign"), dict(inputs="rising", binary_read="argmax")]


def _spec_and_genomes(rep: dict, n: int, seed: int):
    rc = load_run_config(default_config_path("ga", "pendulum")).with_overrides(episode_s=EPISODE_S)
    ga_cfg = dataclasses.replace(rc.ga, population_size=n, **dict(dict(inputs="seed", output="binary"), **rep))
    rc = dataclasses.replace(rc, ga=ga_cfg)
    mlp = ga_cfg.mlp(4, 1)
    return spec_for(rc, mlp.as_dict()), mlp, GeneticAlgorithm(ga_cfg, mlp, seed).population


def _compare(spec, genomes) -> tuple[int, int]:
    """(genomes whose episode ended early, genomes that never changed posture); asserts bit-identity."""
    early = idle = 0
    for key, w in genomes.items():
        _, short = evaluate_task(spec, key, w)
        _, full = evaluate_task(spec, key, w, full=True)
        assert full.ok and short.ok and not full.shortcut
        assert repr(short.fitness) == repr(full.fitness), (key, short.shortcut)
        assert short.terms == full.terms and list(short.terms) == list(full.terms)
        early += bool(short.shortcut)
        idle += full.info["pumps"] == 0
        if short.shortcut:
            assert full.info["pumps"] == 0  # only a genome that never changes may end early
    return early, idle


@pytest.mark.parametrize("rep", REPRESENTATIONS, ids=lambda r: f"{r.get('seed_scale', r.get('inputs'))}-{r['binary_read']}")
def test_early_end_gives_the_whole_episodes_fitness_bit_for_bit(rep):
    spec, _, genomes = _spec_and_genomes(rep, 40, seed=11)
    early, idle = _compare(spec, genomes)
    assert early >= idle // 2 and early >= 10, (early, idle)  # the shortcut is taken, not vacuous


def test_an_exhausted_watcher_never_ends_an_episode():
    """Once ``exhausted`` (the lockstep batch then stops calling it), ``done`` stays False to the episode's end."""
    spec, _, genomes = _spec_and_genomes(REPRESENTATIONS[0], 40, seed=11)
    ctx = _context(spec)
    seen = 0
    for w in genomes.values():
        ctx.world.restore()
        rec = run_episode(ctx.world, ctx.controller(w), spec.episode_s, energy=False)
        watch = ctx._watcher(MLP(ctx.mlp, w))
        watch.reset()
        since = None
        for k in range(len(rec.action)):
            stop = watch.done(np.concatenate([[rec.theta[k], rec.theta_dot[k]], rec.q[k], rec.qd[k]]), rec.action[k])
            if since is not None:
                assert not stop, k
            elif watch.exhausted:
                since = k
            if stop:
                break
        seen += since is not None
    assert seen >= 3  # pumping genomes (the posture changed) were watched past exhaustion


def _borderline(mlp: MLPSpec, w: np.ndarray, spec, offset: float) -> np.ndarray:
    """``w`` with its first output bias moved so that the idle swing's smallest |output| over its first
    4 s is ``offset``: the decision sits a hair from flipping, where a loose certificate would be wrong."""
    ctx = _context(spec)
    net = MLP(mlp, w)
    ctx.world.restore()
    rec = run_episode(ctx.world, ctx.controller(w), 4.0, energy=False)
    feats = encoder_from(ctx.inputs)
    hidden = ACTIVATIONS[mlp.hidden_activation]
    z = []
    for th, thd, q, qd in zip(rec.theta, rec.theta_dot, rec.q, rec.qd):
        h = feats(np.concatenate([[th, thd], q, qd]))
        for i, (wl, bl) in enumerate(net.layers):
            h = h @ wl + bl
            h = h if i == len(net.layers) - 1 else hidden(h)
        z.append(h[0])
    z = np.array(z)
    positive = z.mean() > 0
    w = w.copy()
    w[-mlp.sizes[-1]] += (offset - z.min()) if positive else (z.max() - offset) * -1.0  # the first output's bias
    return w


@pytest.mark.parametrize("inputs", ["seed", "rising"])
@pytest.mark.parametrize("offset", [1e-9, 1e-6, 1e-3, 3e-2])
def test_borderline_genomes_are_exact_too(offset, inputs):
    """Genomes whose output along the idle swing comes within ``offset`` of flipping the decision."""
    rep = dict(inputs=inputs, seed_scale="unit", binary_read="sign")
    spec, mlp, genomes = _spec_and_genomes(rep, 12, seed=5)
    moved = {k: _borderline(mlp, w, spec, offset) for k, w in genomes.items()}
    _compare(spec, moved)


def test_decision_bounds_hold_inside_their_boxes():
    """Interval bounds are sound: every point sampled inside a certified box gets the certified decision."""
    rng = np.random.default_rng(3)
    certified = 0
    for trial in range(200):
        spec = MLPSpec((4, 25, 25, 2 if trial % 2 else 1), "sigmoid", "tanh")
        net = MLP(spec, rng.normal(size=spec.n_weights))
        lo = rng.uniform(0, 0.3, size=(3, 4))
        hi = lo + rng.uniform(0, 0.05, size=(3, 4))
        decoding = "binary_argmax" if trial % 2 else "binary_sign"
        d = shortcut.decision_fixed(net, decoding, lo, hi)
        if d is None:
            continue
        certified += 1
        for b in range(3):
            pts = rng.uniform(lo[b], hi[b], size=(200, 4))
            y = np.array([net.activate(p) for p in pts])
            high = y[:, 0] > 0 if decoding == "binary_sign" else y[:, 0] >= y[:, 1]
            assert np.all(high == d)
    assert certified > 50


def test_supported_only_where_exact():
    rc = load_run_config(default_config_path("ga", "pendulum"))
    spec = spec_for(rc, rc.ga.mlp(4, 1).as_dict())
    assert shortcut.supported(spec, 1)
    assert not shortcut.supported(dataclasses.replace(spec, fitness="eq73"), 1)  # amplitude counts without pumps
    assert not shortcut.supported(dataclasses.replace(spec, model="standing"), 1)
    assert not shortcut.supported(spec, 2)  # a flywheel's torque is not a conservative world
    assert not shortcut.supported(dataclasses.replace(spec, representation={"inputs": "full", "output": "binary"}), 1)
    assert shortcut.supported(dataclasses.replace(spec, representation={"inputs": "rising", "output": "binary"}), 1)
    assert not shortcut.supported(dataclasses.replace(spec, representation={"inputs": "rising",
                                                                            "output": "continuous"}), 1)


@pytest.mark.parametrize("name", ["ga_pendulum.ini", "ga_pendulum_rising.ini"])
def test_a_run_with_early_ends_writes_the_same_files(tmp_path, monkeypatch, name):
    """A whole GA run: stats.csv and best.json are the same with and without early ends (seed and rising inputs)."""
    cfg = tiny_config(tmp_path, name, pop=16, episode=8.0, generations=3)
    a, b = tmp_path / "a", tmp_path / "b"
    calls = []
    real = shortcut.IdleStop._decision

    def counting(self):
        d = real(self)
        calls.append(d)
        return d
    monkeypatch.setattr(shortcut.IdleStop, "_decision", counting)
    assert evolve("--algo", "ga", "--config", str(cfg), "--seed", "4", "--workers", "1", "--out", str(a)) == 0
    assert any(d is not None for d in calls)  # some episodes did end early
    monkeypatch.setattr(shortcut, "supported", lambda *_: False)
    assert evolve("--algo", "ga", "--config", str(cfg), "--seed", "4", "--workers", "1", "--out", str(b)) == 0
    assert stats(a) == stats(b)
    assert (a / "best.json").read_text().replace(str(a), "") == (b / "best.json").read_text().replace(str(b), "")
