"""swingbullet evolve: outputs, best.json round trip, bad input refused, failures cost one genome only."""

from __future__ import annotations

import json
import math
import os
import pickle

import numpy as np
import pytest

from swingbullet.episode import run_episode
from swingbullet.errors import UserError
from swingbullet.evolution.evaluate import EvalResult, EvalSpec, PoolEvaluator, evaluate_task, worst_fitness
from swingbullet.evolution.fitness import evaluate as score
from swingbullet.evolution.ga import GAConfig, GeneticAlgorithm
from swingbullet.evolution.genome_io import controller_from_best, network_from_best, read_best
from swingbullet.evolution.run_config import load_run_config
from swingbullet.evolution.runner import spec_for
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

from evolution_helpers import evolve, stats, tiny_config


@pytest.fixture(scope="module")
def neat_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("neat")
    out = tmp / "run"
    assert evolve("--config", str(tiny_config(tmp, generations=2)), "--workers", "1", "--out", str(out)) == 0
    return out


def test_run_writes_every_file(neat_run):
    for name in ("stats.csv", "timing.csv", "fitness.png", "species.png", "best.json", "best.pkl", "run.json",
                 "config.ini"):
        assert (neat_run / name).is_file(), name
    assert len(list((neat_run / "checkpoints").glob("gen-*.pkl"))) == 2
    rows = stats(neat_run).splitlines()
    header = rows[0].split(",")
    for col in ("best_fitness", "mean_fitness", "stdev_fitness", "species", "species_sizes", "evaluations",
                "failures", "best_theta_max_deg", "best_pumps"):
        assert col in header
    run = json.loads((neat_run / "run.json").read_text())
    assert run["seed"] == 1 and run["versions"]["neat-python"] == "2.0.0" and run["params"]["sim"]


def test_best_json_rebuilds_the_rider(neat_run):
    """best.json alone (no pickle) reproduces the best genome's fitness exactly."""
    doc = read_best(neat_run / "best.json")
    assert {"nodes", "connections", "input_keys", "output_keys"} <= set(doc.network)
    assert doc.fitness["total"] == sum(doc.fitness["terms"].values())
    overrides = dict(doc.param_overrides, **{"sim.duration": doc.episode_s})
    world = SwingWorld(load_params(doc.model, overrides=overrides))
    world.reset(math.radians(doc.theta0_deg))
    rec = run_episode(world, controller_from_best(doc), doc.episode_s, energy=False)
    assert score(doc.fitness["preset"], rec).total == doc.fitness["total"]
    genome = pickle.loads((neat_run / "best.pkl").read_bytes())
    assert genome.key == doc.genome_key


def test_ga_run_and_best_json(tmp_path):
    out = tmp_path / "ga"
    assert evolve("--config", str(tiny_config(tmp_path, "ga_pendulum.ini", generations=2)), "--workers", "1",
                  "--out", str(out)) == 0
    doc = read_best(out / "best.json")
    assert doc.network["kind"] == "mlp" and doc.network["sizes"] == [4, 6, 1]
    assert not (out / "species.png").exists()


def test_ga_average_crossover_is_a_mean_and_zero_fitness_is_fine():
    cfg = GAConfig(population_size=10, hidden_layers=(2,), mutation_rate=0.0, random_enabled=True,
                   random_share=0.2, selection_percentile=0.2, crossover_method="average")
    ga = GeneticAlgorithm(cfg, cfg.mlp(2, 1), seed=0)
    old = dict(ga.population)
    ga.reproduce({k: 0.0 for k in old})  # all-zero generation: uniform selection, no crash
    assert len(ga.population) == 10
    keys = sorted(old, key=lambda k: k)[:2]
    ga2 = GeneticAlgorithm(cfg, cfg.mlp(2, 1), seed=0)
    ga2.reproduce({k: (1.0 if k in keys else 0.0) for k in ga2.population})
    children = list(ga2.population.values())[1:8]  # after the elite, before the newcomers
    mean = 0.5 * (old[keys[0]] + old[keys[1]])
    assert all(np.allclose(c, mean) for c in children)
    assert cfg.n_random == 2 and cfg.n_elite == 1


def _fails(capsys, *argv: str, match: str) -> str:
    assert evolve(*argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    line = [l for l in err if l.startswith("swingbullet: error:")]
    assert len(line) == 1 and match in line[0], err
    return line[0]


def test_malformed_ini(tmp_path, capsys):
    bad = tmp_path / "bad.ini"
    bad.write_text("[swingbullet\nmodel = pendulum\n")
    _fails(capsys, "--config", str(bad), "--out", str(tmp_path / "o"), match="not a valid INI")
    assert not (tmp_path / "o").exists()


def test_unknown_genome_key_is_refused(tmp_path, capsys):
    cfg = tiny_config(tmp_path)
    cfg.write_text(cfg.read_text().replace("num_hidden ", "num_hiddden_typo = 1\nnum_hidden "))
    _fails(capsys, "--config", str(cfg), "--out", str(tmp_path / "o"), match="num_hiddden_typo")


def test_unknown_ga_and_run_keys_are_refused(tmp_path, capsys):
    cfg = tiny_config(tmp_path, "ga_pendulum.ini")
    cfg.write_text(cfg.read_text().replace("[GA]\n", "[GA]\nmutation_rat = 0.1\n"))
    _fails(capsys, "--config", str(cfg), "--out", str(tmp_path / "o"), match="mutation_rat")


def test_io_mismatch_states_the_right_numbers(tmp_path, capsys):
    cfg = tiny_config(tmp_path, num_inputs="3")  # the shipped representation: seed inputs, sign output
    _fails(capsys, "--config", str(cfg), "--out", str(tmp_path / "o"),
           match="needs num_inputs = 4 (abs_theta, abs_dtheta_step, abs_theta_prev, max_abs_theta) and "
                 "num_outputs = 1 (stand_if_positive)")
    cfg = tiny_config(tmp_path, num_inputs="3", inputs="full", output="continuous")
    _fails(capsys, "--config", str(cfg), "--out", str(tmp_path / "o2"),
           match="needs num_inputs = 4 (theta, theta_dot, length_q, length_qd) and num_outputs = 1 (length)")


def test_unknown_fitness_preset(tmp_path, capsys):
    _fails(capsys, "--fitness", "eq99", "--out", str(tmp_path / "o"), match="unknown fitness preset 'eq99'")


def test_unreachable_cluster(tmp_path, capsys):
    cfg = tiny_config(tmp_path)
    _fails(capsys, "--config", str(cfg), "--cluster", "tcp://127.0.0.1:9", "--out", str(tmp_path / "o"),
           match="cannot reach the Dask scheduler")


def test_existing_run_is_not_overwritten(neat_run, capsys):
    before = {p.name: p.read_bytes() for p in neat_run.iterdir() if p.is_file()}
    _fails(capsys, "--out", str(neat_run), match="already holds a run")
    assert before == {p.name: p.read_bytes() for p in neat_run.iterdir() if p.is_file()}


def test_corrupt_checkpoint(tmp_path, capsys):
    out = tmp_path / "run"
    assert evolve("--config", str(tiny_config(tmp_path, generations=1)), "--workers", "1", "--out", str(out)) == 0
    cp = sorted((out / "checkpoints").glob("gen-*.pkl"))[-1]
    cp.write_bytes(b"not a pickle")
    _fails(capsys, "--resume", "--generations", "2", "--out", str(out), match="does not match the hash")
    assert cp.read_bytes() == b"not a pickle" and (out / "best.json").is_file()


def test_resume_refuses_reconfiguration(neat_run, capsys):
    _fails(capsys, "--resume", "--fitness", "eq70", "--out", str(neat_run), match="--fitness eq70 (the run's: eq71)")


def kill_genome_3(spec: EvalSpec, key: int, payload) -> tuple[int, EvalResult]:
    """Pool task that kills its worker process for genome 3 (fault injection)."""
    if key == 3:
        os._exit(1)
    return evaluate_task(spec, key, payload)


def test_dead_worker_costs_only_its_genome(tmp_path):
    rc = load_run_config(tiny_config(tmp_path, "ga_pendulum.ini", episode=1.0))
    spec = spec_for(rc, rc.ga.mlp(4, 1).as_dict())
    ga = GeneticAlgorithm(rc.ga, rc.ga.mlp(4, 1), seed=0)
    tasks = list(ga.population.items())
    with PoolEvaluator(spec, 2, task=kill_genome_3) as ev:
        res = ev.evaluate(tasks)
        assert res[3].status == "worker died"
        assert all(r.ok for k, r in res.items() if k != 3)
        again = ev.evaluate(tasks[:2])  # the pool is usable afterwards
    serial = {k: evaluate_task(spec, k, p)[1].fitness for k, p in tasks}
    assert all(res[k].fitness == serial[k] for k in res if k != 3)
    assert all(again[k].fitness == serial[k] for k in again)
    assert worst_fitness(res.values()) == min(v for k, v in serial.items() if k != 3)


def test_blowup_is_marked_not_fatal():
    spec = EvalSpec("ga", "pendulum", (), 1.0, 10.0, "eq71", {}, mlp={"sizes": [4, 1],
                    "hidden_activation": "tanh", "output_activation": "tanh"})
    key, res = evaluate_task(spec, 0, np.array([np.nan] * 5))  # NaN weights -> NaN actions are zeroed
    assert key == 0 and res.ok
    key, res = evaluate_task(spec, 1, np.zeros(3))  # wrong size: an error in one genome only
    assert not res.ok and res.status.startswith("error")


def test_shipped_configs_match_their_models():
    from swingbullet.evolution.neat_run import check_io, load_neat_config
    from swingbullet.evolution.run_config import config_dir
    from swingbullet.evolution.representation import FULL
    for path in sorted(config_dir().glob("*.ini")):
        rc = load_run_config(path)
        if rc.algo == "neat":
            rep = rc.neat_representation or FULL  # the network's inputs / outputs ([Representation])
            world = SwingWorld(load_params(rc.model, overrides=dict(rc.param_overrides)))
            check_io(load_neat_config(rc.neat_text, str(path)), rep.n_inputs(len(world.observation_names)),
                     rep.n_outputs(len(world.action_names)), rc.model, str(path), world.observation_names,
                     world.action_names)
            world.close()


def test_best_json_network_is_bit_identical(neat_run):
    """The rebuilt network sums each node's inputs in the genome's order: bit-identical outputs.

    A chaotic rider (the standing humanoid) diverges on the last bit, so equal to 1e-15 is not enough.
    """
    from swingbullet.evolution.genome_io import neat_network_dict
    from swingbullet.evolution.neat_run import load_neat_config, make_network, split_neat_text
    import configparser
    doc = read_best(neat_run / "best.json")
    genome = pickle.loads((neat_run / "best.pkl").read_bytes())
    # Scramble the genome's connection order as mutation does, so order matters for the sums.
    genome.connections = dict(reversed(list(genome.connections.items())))
    parser = configparser.ConfigParser(interpolation=None)
    parser.read_string(doc.config["text"])
    config = load_neat_config(split_neat_text(parser))
    doc.network = json.loads(json.dumps(neat_network_dict(genome, config, doc.network["kind"])))
    original = make_network(genome, config, doc.network["kind"])
    rebuilt = network_from_best(doc)  # what controller_from_best drives, whatever the representation
    rng = np.random.default_rng(3)
    n_in = len(doc.inputs["names"])
    for _ in range(200):
        x = rng.normal(0.0, 2.0, n_in).tolist()
        assert np.array_equal(np.array(rebuilt.activate(x)), np.array(original.activate(x)))


def test_cluster_without_dask_is_one_line(tmp_path, monkeypatch, capsys):
    """Dask is the [dask] extra: --cluster without it says how to install it, exit 2, nothing written."""
    import importlib.util
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a, **k: None if name == "distributed" else real(name, *a, **k))
    cfg = tiny_config(tmp_path)
    out = tmp_path / "run"
    assert evolve("--config", str(cfg), "--cluster", "local:2", "--out", str(out)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "swingbullet[dask]" in err[0]
    assert not out.exists()


def test_best_document_round_trips_and_refuses_other_versions(neat_run, tmp_path):
    """best.json is a typed BestDocument: to_dict reproduces the file, other format tags are refused."""
    from swingbullet.evolution.best_doc import BestDocument
    raw = json.loads((neat_run / "best.json").read_text())
    doc = read_best(neat_run / "best.json")
    assert isinstance(doc, BestDocument) and doc.algo == "neat" and isinstance(doc.generation, int)
    assert doc.to_dict() == raw and list(doc.to_dict()) == list(raw)  # same fields, same order
    # a document without the optional fields (as other writers make) reads, and keeps unknown fields
    slim = {k: v for k, v in raw.items() if k not in ("generation", "genome_key", "seed", "params")}
    slim["note"] = "hand-made"
    again = BestDocument.from_dict(slim, "slim")
    assert again.generation is None and again.extra == {"note": "hand-made"}
    assert again.to_dict() == {**slim, "params": {}}  # absent optional fields are left out, params defaults to {}
    for fmt in ("swingbullet-best-0", None):
        old = dict(raw, format=fmt)
        path = tmp_path / f"{fmt}.json"
        path.write_text(json.dumps(old))
        with pytest.raises(UserError, match="not a swingbullet best.json of this version"):
            read_best(path)
