"""What the GA study's evaluation shortcuts buy, measured as CPU ratios in one run (same numbers, less time).

    python tools/bench_ga_study.py [--generations 4] [--population 200] [--episode 20] [--seed 1]
                                   [--batch 8] [--repeat 1]
    python tools/bench_ga_study.py --checkpoint RUN_DIR/checkpoints/gen-0029.pkl [--batch 8] [--repeat 1]

Runs the same GA run (``neat_configs/ga_pendulum.ini``: the study's cell "average + elitist +
random", pendulum, eq. 71) serially in three ways, alternated ``--repeat`` times:

- ``full``: every episode to its end, one genome at a time (the evaluator before the shortcuts);
- ``early``: episodes of genomes that provably never change posture end early
  (swingbullet.evolution.shortcut);
- ``early+batch``: the same, ``--batch`` genomes per worker stepped in lockstep
  (swingbullet.evolution.batch).

(``--checkpoint``: the population of one generation of an existing GA run, of any representation,
evaluated once in each way and once more as ``alone``: one genome at a time through
``run_episode``, no shortcut, the evaluator's path before batching, ratios to ``alone``; fitness
compared genome by genome) and prints CPU seconds per generation of each (this process, one core), the ratios to ``full``,
the share of episodes that ended early per generation, and whether the three stats.csv files are
byte-identical (they must be). CPU time on a shared machine is noisy; the ratios within one run less.
Not imported by the package.
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
import time
from pathlib import Path

from swingbullet.evolution import evaluate, runner
from swingbullet.evolution.run_config import default_config_path, load_run_config
from swingbullet.evolution.runner import RunOptions, evolve

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:  # tools/toolargs.py, also when a test imports this file
    sys.path.insert(0, _HERE)
from toolargs import ToolParser, number, returns_code, whole  # noqa: E402

MODES = {"full": dict(early_stop=False, batch=1), "early": dict(early_stop=True, batch=1),
         "early+batch": dict(early_stop=True, batch=None)}


def run(mode: dict, rc, seed: int, out: Path) -> tuple[float, list[float], list[float], str]:
    """(CPU s, CPU s per generation, share of episodes ended early per generation, stats.csv text)."""
    real_spec_for, real_eval = runner.spec_for, evaluate.Evaluator.evaluate
    per_gen, early = [], []

    def spec_for(rc_, mlp):
        return dataclasses.replace(real_spec_for(rc_, mlp), **mode)

    def timed(self, tasks, progress=None):
        t0 = time.process_time()
        res = real_eval(self, tasks, progress)
        per_gen.append(time.process_time() - t0)
        early.append(sum(bool(r.shortcut) for r in res.values()) / max(1, len(res)))
        return res
    runner.spec_for, evaluate.Evaluator.evaluate = spec_for, timed
    try:
        t0 = time.process_time()
        evolve(rc, RunOptions(out=out, seed=seed, workers=1))
        cpu = time.process_time() - t0
    finally:
        runner.spec_for, evaluate.Evaluator.evaluate = real_spec_for, real_eval
    return cpu, per_gen, early, (out / "stats.csv").read_text()


def population(path: Path, batch: int, repeat: int) -> int:
    """The three ways on the population a checkpoint holds; 0 when every genome scores the same in each."""
    from swingbullet.evolution import checkpoint as ckpt
    from swingbullet.evolution.algorithms import make_algorithm
    from swingbullet.evolution.documents import RunDocument, read_json_doc
    from swingbullet.errors import UserError
    out = path.parent.parent
    if not path.is_file():
        raise UserError(f"--checkpoint {path} {'is a directory' if path.is_dir() else 'does not exist'}: give a "
                        f"checkpoint file of a GA run, e.g. RUN/checkpoints/gen-0004.pkl")
    if path.parent.name != "checkpoints" or not (out / "run.json").is_file():
        raise UserError(f"--checkpoint {path} is not in a run's checkpoints/ directory (RUN/checkpoints/gen-NNNN.pkl "
                        f"with RUN/run.json): give a checkpoint of a swingbullet evolve --algo ga run")
    run = RunDocument.from_dict(read_json_doc(out / "run.json", "run document"), str(out / "run.json"))
    if run.algo != "ga":
        raise UserError(f"--checkpoint {path} is a checkpoint of a {run.algo} run: give one of a GA run")
    rc = run.run_config(str(out / "run.json"))
    algo = make_algorithm(rc, runner._model_io(rc), run.seed, ckpt.load_checkpoint(path, run).algo_state)
    tasks = algo.tasks()
    MODES["early+batch"]["batch"] = batch
    best: dict[str, float] = {}
    scores: dict[str, dict] = {}
    early = 0.0
    for _ in range(repeat):
        spec = dataclasses.replace(runner.spec_for(rc, algo.eval_network()), early_stop=False, batch=1)
        evaluate.evaluate_task(spec, *tasks[0])  # the world built
        t0 = time.process_time()
        res = dict(evaluate.evaluate_task(spec, k, p) for k, p in tasks)  # one genome at a time, run_episode
        cpu = time.process_time() - t0
        best["alone"] = min(cpu, best.get("alone", cpu))
        scores["alone"] = {k: (repr(r.fitness), r.terms) for k, r in res.items()}
        for name, mode in MODES.items():
            spec = dataclasses.replace(runner.spec_for(rc, algo.eval_network()), **mode)
            with evaluate.Evaluator(spec) as ev:
                ev.evaluate(tasks[:2])  # worlds built
                t0 = time.process_time()
                res = ev.evaluate(tasks)
                cpu = time.process_time() - t0
            best[name] = min(cpu, best.get(name, cpu))
            scores[name] = {k: (repr(r.fitness), r.terms) for k, r in res.items()}
            early = max(early, sum(bool(r.shortcut) for r in res.values()) / len(res))
    print(f"{out}, generation {algo.generation}: {len(tasks)} genomes, {early:.0%} of episodes ended early "
          f"(best of {repeat}, one core)")
    for name, cpu in best.items():
        print(f"{name:12s} {cpu:8.1f} s CPU  {best['alone'] / cpu:5.2f} x")
    same = all(v == scores["alone"] for v in scores.values())
    print(f"every genome's fitness and terms identical in every mode: {'yes' if same else 'NO'}")
    return 0 if same else 1


@returns_code
def main(argv: list[str] | None = None) -> int:
    from swingbullet.cli import report_error
    from swingbullet.errors import UserError
    ap = ToolParser("bench_ga_study", __doc__)
    ap.add_argument("--generations", type=whole(1, 100000), default=4,
                    help="generations of the timed GA run, at least 1 (default 4)")
    ap.add_argument("--population", type=whole(2, 100000), default=200,
                    help="genomes per generation, at least 2 (default 200)")
    ap.add_argument("--episode", type=number(0.0, 600.0, low_open=True, unit="seconds"), default=20.0,
                    help="episode length, s, in (0, 600] (default 20)")
    ap.add_argument("--seed", type=whole(0), default=1, help="the GA run's seed (default 1)")
    ap.add_argument("--batch", type=whole(1, 100000), default=8,
                    help="genomes per worker stepped in lockstep in the early+batch mode (default 8)")
    ap.add_argument("--repeat", type=whole(1, 1000), default=1,
                    help="rounds of the modes, alternated; the least CPU time of each counts (default 1)")
    ap.add_argument("--checkpoint", type=Path, metavar="RUN/checkpoints/gen-NNNN.pkl",
                    help="instead: time the population of this checkpoint of a GA run (--batch, --repeat apply)")
    a = ap.parse_args(argv)
    if a.checkpoint is not None:
        try:
            return population(a.checkpoint, a.batch, a.repeat)
        except UserError as exc:
            return report_error("bench_ga_study", exc)
    rc = load_run_config(default_config_path("ga", "pendulum")).with_overrides(
        episode_s=a.episode, generations=a.generations)
    rc = dataclasses.replace(rc, ga=dataclasses.replace(rc.ga, population_size=a.population))
    MODES["early+batch"]["batch"] = a.batch
    best: dict[str, tuple[float, list[float], list[float]]] = {}
    texts: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.repeat):
            for name, mode in MODES.items():
                cpu, per_gen, early, text = run(mode, rc, a.seed, Path(tmp) / f"{name}-{r}")
                if texts.setdefault(name, text) != text or text != texts["full"]:
                    print(f"stats.csv of {name} (repeat {r}) differs", flush=True)
                if name not in best or cpu < best[name][0]:
                    best[name] = (cpu, per_gen, early)
    print(f"GA run: population {a.population}, {a.episode:g} s episodes, {a.generations} generations, seed {a.seed}, "
          f"one core (best of {a.repeat})")
    print(f"{'mode':12s} {'CPU s':>8s} {'vs full':>8s}  CPU s per generation (share of episodes ended early)")
    for name, (cpu, per_gen, early) in best.items():
        gens = " ".join(f"{g:.1f} ({e:.0%})" for g, e in zip(per_gen, early))
        print(f"{name:12s} {cpu:8.1f} {best['full'][0] / cpu:8.2f}  {gens}")
    same = len(set(texts.values())) == 1
    print(f"stats.csv identical in every mode: {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
