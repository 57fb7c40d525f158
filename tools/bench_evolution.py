"""Evolution throughput: evaluations per second per model, serial vs K workers, and Dask overhead.

    python tools/bench_evolution.py [--models pendulum standing seated] [--genomes 8] [--episode 10]
                                    [--workers 2] [--dask]
    python tools/bench_evolution.py --seed-experiment [--seeds 9] [--generations 30]
    python tools/bench_evolution.py --per-core [--models ...] [--genomes 8] [--episode 10] [--rules physics,hold]
    python tools/bench_evolution.py --generation-time [--population 200] [--episode 20] [--settings bullet]

Evaluates the same random GA genomes (the seed's MLP) serially, on a process
pool and (with --dask) on a local Dask cluster, and prints evaluations/s and
the speedup. Dask overhead per generation = Dask wall time - pool wall time
for one generation. ``--seed-experiment`` runs the seed's GA experiment
(pendulum, eq. 71, population 200, 20 s episodes, 30 generations) over
several seeds and compares the pumps to 90 deg with the exact-map minimum.
``--per-core`` prints evaluations per CPU second on one core per model for both
``sim.muscles`` settings (``python`` at 960 Hz for the humanoids) and their ratio;
``--generation-time`` times one seed-experiment generation (200 x 20 s pendulum
episodes, one core) for both settings (the seed's own GA: 2.1-2.7 s per generation
on one core at its 1/30 s step, measured headless with its update vectorised).
Not imported by the package.
"""

from __future__ import annotations

import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

from swingbullet.analytic import pumps_to_reach
from swingbullet.evolution.evaluate import DaskEvaluator, Evaluator, PoolEvaluator
from swingbullet.evolution.ga import GAConfig, GeneticAlgorithm
from swingbullet.evolution.run_config import default_config_path, load_run_config
from swingbullet.evolution.runner import RunOptions, evolve, spec_for
from swingbullet.params import load_params
from swingbullet.world import SwingWorld

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import ToolParser, names, number, returns_code, whole  # noqa: E402

MODELS = ("pendulum", "standing", "seated")  # the models with a shipped GA config (neat_configs/ga_<model>.ini)

MUSCLES = {"bullet": {"sim.muscles": "bullet"}, "python": {"sim.muscles": "python"}}
PYTHON_HUMANOID_HZ = "960"  # Hz: the rate sim.muscles = python needs for the humanoids


def _muscle_overrides(model: str, muscles: str) -> dict[str, str]:
    o = dict(MUSCLES[muscles])
    if muscles == "python" and model != "pendulum":
        o["sim.physics_hz"] = PYTHON_HUMANOID_HZ
    return o


def _tasks(model: str, n: int, episode: float, over: dict[str, str] | None = None):
    rc = load_run_config(default_config_path("ga", model)).with_overrides(episode_s=episode)
    if over:
        rc = rc.with_overrides(param_overrides={**rc.param_overrides, **over})
    world = SwingWorld(load_params(model))
    spec = rc.ga.mlp(len(world.observation_names), len(world.action_names))
    world.close()
    ga = GeneticAlgorithm(GAConfig(population_size=n, hidden_layers=rc.ga.hidden_layers), spec, seed=0)
    return spec_for(rc, spec.as_dict()), list(ga.population.items())


def _rate(ev, tasks) -> float:
    ev.evaluate(tasks[:2])  # warm up: worlds built
    t0 = time.perf_counter()
    ev.evaluate(tasks)
    return len(tasks) / (time.perf_counter() - t0)


def throughput(models, n, episode, workers, dask) -> None:
    print(f"{'model':10s} {'serial ev/s':>12s} {f'{workers} workers ev/s':>16s} {'speedup':>8s}"
          + ("  dask ev/s  dask overhead/gen s" if dask else ""))
    for model in models:
        spec, tasks = _tasks(model, n, episode)
        with Evaluator(spec) as ev:
            serial = _rate(ev, tasks)
        with PoolEvaluator(spec, workers) as ev:
            pool = _rate(ev, tasks)
        line = f"{model:10s} {serial:12.2f} {pool:16.2f} {pool / serial:8.2f}"
        if dask:
            with DaskEvaluator(spec, f"local:{workers}") as ev:
                d = _rate(ev, tasks)
            line += f"  {d:9.2f}  {n / d - n / pool:19.3f}"
        print(line, flush=True)


def _cpu_rate(ev, tasks) -> float:
    """Evaluations per CPU second of this process (serial evaluator: one core)."""
    ev.evaluate(tasks[:2])
    t0 = time.process_time()
    ev.evaluate(tasks)
    return len(tasks) / (time.process_time() - t0)


def per_core(models, n, episode, rounds: int = 3, rules: tuple[str, ...] = ("physics",)) -> None:
    """Evaluations per CPU second on one core, both muscle settings (bullet once per ``sim.work_rule`` in
    ``rules``); ``rounds`` rounds alternating them (a load change falls on all alike), the fastest round of
    each counts; ratio = each bullet setting over python."""
    names = [("bullet" if r == "physics" else f"bullet/{r}", r) for r in rules] + [("python", None)]
    print(f"{'model':10s} " + " ".join(f"{k + ' ev/s/core':>22s}" for k, _ in names) + " "
          + " ".join(f"{'ratio ' + k:>18s}" for k, _ in names[:-1])
          + f"  ({episode:g} s episodes, {n} genomes, fastest of {rounds} alternating rounds)")
    for model in models:
        evs = {}
        for key, rule in names:
            over = _muscle_overrides(model, "python" if rule is None else "bullet")
            if rule is not None and rule != "physics":
                over["sim.work_rule"] = rule
            spec, tasks = _tasks(model, n, episode, over)
            evs[key] = (Evaluator(spec), tasks)
        rates = {k: 0.0 for k in evs}
        try:
            for _ in range(rounds):
                for k, (ev, tasks) in evs.items():
                    rates[k] = max(rates[k], _cpu_rate(ev, tasks))
        finally:
            for ev, _ in evs.values():
                ev.close()
        print(f"{model:10s} " + " ".join(f"{rates[k]:22.2f}" for k, _ in names) + " "
              + " ".join(f"{rates[k] / rates['python']:18.2f}" for k, _ in names[:-1]), flush=True)


WARM_UP = 16  # genomes evaluated before --generation-time's timing: two jobs of 8 build the 8-slot shared client
GENERATION_SETTINGS = {"bullet": ("bullet", MUSCLES["bullet"]), "python": ("python", MUSCLES["python"]),
                       "python960": ("python at 960 Hz", {**MUSCLES["python"], "sim.physics_hz": PYTHON_HUMANOID_HZ})}


def generation_time(population: int, episode: float, settings: tuple[str, ...] = tuple(GENERATION_SETTINGS)) -> None:
    """The seed experiment's generation, one core: the default muscles (``bullet``: its genomes several to one
    client, :mod:`swingbullet.evolution.pendulum_batch`), the Python PD at 240 Hz and at 960 Hz (issue 9's
    reference for the pendulum GA generation), and the default's speed-up over the last; ``settings``: which."""
    cpu = {}
    for label, over in (GENERATION_SETTINGS[k] for k in settings):
        spec, tasks = _tasks("pendulum", population, episode, over)
        with Evaluator(spec) as ev:
            ev.evaluate(tasks[:WARM_UP])  # worlds built (bullet: the shared client's slots, as a run has them)
            t0 = time.process_time()
            ev.evaluate(tasks)
            cpu[label] = time.process_time() - t0
        print(f"sim.muscles = {label}: one generation of {population} x {episode:g} s pendulum episodes: "
              f"{cpu[label]:.2f} s CPU on one core (seed GA: 2.1-2.7 s)", flush=True)
    if "bullet" in cpu and "python at 960 Hz" in cpu:
        print(f"bullet over python at 960 Hz: {cpu['python at 960 Hz'] / cpu['bullet']:.2f}x", flush=True)


def seed_experiment(seeds: int, generations: int, workers: int) -> None:
    rc = load_run_config(default_config_path("ga", "pendulum"))
    p = load_params("pendulum")
    minimum = pumps_to_reach(math.radians(rc.theta0_deg or p.sim.theta0_deg), math.radians(90.0),
                             p.pendulum.l_squat, p.pendulum.l_stand)
    finals, pumps = [], []
    for seed in range(1, seeds + 1):
        out = Path(tempfile.mkdtemp()) / f"seed{seed}"
        s = evolve(rc, RunOptions(out=out, seed=seed, workers=workers), generations=generations)
        finals.append(s["best_fitness"])
        info = s["best_info"]
        if info.get("theta_max_deg", 0) >= 90.0:
            pumps.append(int(info["pumps"]))
        print(f"seed {seed}: best fitness {s['best_fitness']:.1f}, {info.get('theta_max_deg', 0):.1f} deg, "
              f"{int(info.get('pumps', 0))} pumps ({out})", flush=True)
    sd = statistics.stdev(finals) if len(finals) > 1 else 0.0
    print(f"generation {generations}: best fitness {statistics.mean(finals):.1f} +- {sd / math.sqrt(len(finals)):.1f}"
          f" (mean +- sd/sqrt(n), n = {len(finals)}; seed report: 1265 +- 47)")
    print(f"pumps to 90 deg: {pumps} (runs that reached it); exact-map minimum: {minimum.length_changes} "
          f"length changes ({minimum.half_cycles} half cycles); seed report: 17")


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    from swingbullet.evolution.evaluate import require_dask
    ap = ToolParser("bench_evolution", __doc__)
    ap.add_argument("--models", nargs="+", choices=MODELS, default=list(MODELS), metavar="MODEL",
                    help=f"models to measure, of {', '.join(MODELS)} (default all three; each with its shipped GA "
                         f"config's network)")
    ap.add_argument("--genomes", type=whole(1, 100000), default=8,
                    help="random GA genomes evaluated per measurement, at least 1 (default 8)")
    ap.add_argument("--episode", type=number(0.0, 600.0, low_open=True, unit="seconds"), default=None,
                    help="episode length, s, in (0, 600] (default 10; --generation-time: 20)")
    ap.add_argument("--workers", type=whole(1, 256), default=2,
                    help="processes of the pool (and of --dask's local cluster) compared with serial, and of "
                         "--seed-experiment's evolutions (default 2)")
    ap.add_argument("--dask", action="store_true",
                    help="also measure a local Dask cluster of --workers processes and its overhead per "
                         "generation (needs the dask extra)")
    ap.add_argument("--seed-experiment", action="store_true",
                    help="instead: the seed's GA experiment (pendulum, eq. 71, population 200, 20 s episodes) "
                         "over --seeds seeds for --generations generations, against the exact-map minimum")
    ap.add_argument("--per-core", action="store_true", help="evaluations/s per core, both sim.muscles settings")
    ap.add_argument("--generation-time", action="store_true", help="one seed-experiment generation, one core")
    ap.add_argument("--settings", type=names(tuple(GENERATION_SETTINGS)), default=tuple(GENERATION_SETTINGS),
                    metavar="SETTING[,SETTING]",
                    help="--generation-time: which to time, of bullet (the default muscles), python (the PD at "
                         "240 Hz), python960 (at 960 Hz); default all three")
    ap.add_argument("--population", type=whole(1, 100000), default=200,
                    help="--generation-time: genomes in the generation (default 200)")
    ap.add_argument("--seeds", type=whole(1, 1000), default=9,
                    help="--seed-experiment: seeds 1..N, one evolution each (default 9)")
    ap.add_argument("--generations", type=whole(1, 100000), default=30,
                    help="--seed-experiment: generations of each evolution (default 30)")
    ap.add_argument("--rounds", type=whole(1, 1000), default=3,
                    help="--per-core: alternating rounds, the fastest counts (default 3)")
    ap.add_argument("--rules", type=names(("physics", "hold", "control")), default=("physics",),
                    metavar="RULE[,RULE]",
                    help="--per-core: the bullet muscles' sim.work_rule settings to time in the same run "
                         "(physics, hold, control; default physics)")
    a = ap.parse_args(argv)
    if a.episode is None:
        a.episode = 20.0 if a.generation_time else 10.0
    try:
        if a.dask:
            try:
                require_dask()
            except UserError as exc:
                raise UserError(str(exc).replace("--cluster", "--dask", 1)) from None
        if a.per_core:
            per_core(a.models, a.genomes, a.episode, a.rounds, a.rules)
        elif a.generation_time:
            generation_time(a.population, a.episode, a.settings)
        elif a.seed_experiment:
            seed_experiment(a.seeds, a.generations, a.workers)
        else:
            throughput(a.models, a.genomes, a.episode, a.workers, a.dask)
    except UserError as exc:
        return report_error("bench_evolution", exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
