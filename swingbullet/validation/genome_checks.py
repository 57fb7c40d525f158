"""``convergence_evolved``: evolved humanoid riders, closed loop, at the default physics rate vs 4x it.

The ``convergence`` rows run the humanoids' built-in heuristic; this check runs evolved NEAT networks, which
decide differently (every control step from their own inputs, often several posture switches per half
cycle), so a rate that converges for the heuristic need not for them. The genomes ship with the package
(``swingbullet/data/genomes``, best.json documents; ``FIXTURES``), each evolved in a test-sized run at the
model's default parameters, the run's INI in the document's ``config.text``:

- standing: ``standing_rising_neat.json``, neat_configs/neat_standing_rising.ini (rising inputs, one
  stand / squat output) at 12 genomes x 4 generations of 15 s episodes, no parameters pinned: best of
  generation 1, 5 -> 23.9 deg in 15 s, 44 posture switches;
- seated: ``seated_phase_neat.json``, neat_configs/neat_seated_phase.ini (phase inputs, continuous knee and
  hip targets) at the same size, 3 target species: best of generation 3, 0 -> 27.6 deg, 36 posture switches.

Both made by ``swingbullet evolve --config C --seed 1 --workers 1 --out DIR`` with C the document's config
text. Rows per rider, from one run at each rate from the genome's own start over its evolution episode
(quick: ``QUICK_S``):

- ``convergence_evolved.<model>``: the worst amplitude difference of the half cycles completed in the first
  12 s (the ``convergence`` rows' window; quick 6 s) as a share of max(0.5 deg, 2 %)
  (:func:`.convergence_checks.amplitude_share`), checked against 1;
- ``.episode`` (information): the same over the genome's whole evolution episode (``EPISODE_CAUSE``: why
  it is not converged at the defaults);
- ``.fitness`` (information): the genome's fitness (its own preset and weights) over that episode at the
  default rate vs 4x; the notes say whether it is within the issue's 5 % for an evolved genome, and whether
  the default rate reproduces the fitness the evolution recorded (it does, bit for bit, while the model's
  defaults are those it was evolved at).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..evolution.fitness import FitnessWeights, evaluate as score
from ..evolution.genome_io import controller_from_best, read_best
from ..params import load_params
from ..recording import Recording
from ..resources import data_dir
from .base import CheckResult, Curve, Plot, Row, make_world, record, row
from .convergence_checks import CONVERGENCE_FACTOR, CONVERGENCE_S, GENOME_TOL, _amplitude_row, complete_peaks_deg

FIXTURES = {"standing": "standing_rising_neat.json", "seated": "seated_phase_neat.json"}  # model -> best.json
QUICK_S = 8.0  # s: quick mode's episode (the test suite; its checked window 6 s); full: the genome's own episode
EPISODE_CAUSE = {  # why the whole-episode rows are information at the defaults (measured, issue 9)
    "standing": "the half cycles after 12 s fall outside the allowance at 600 Hz, first order in the step: 1.15 / 0.71 "
                "/ 0.05 at 600 / 1200 / 2400 vs 9600 Hz, the energy the muscles' work loses while the joints move fast "
                "(see the convergence rows)",
    "seated": "on the 2-link chain the stop strikes (10-100 J each at the hip and knee stops) fall differently at "
              "each rate and the amplitudes do not converge: 0.69 / 1.08 / 3.21 / 3.24 at 960 / 1920 / 3840 / 7680 vs "
              "15360 Hz; on the rod (swing.kind=rod) 0.14 at 960 vs 15360 Hz",
}
FITNESS_CAUSE = ("the effort fitness grows with the amplitude squared, less effort terms of similar size, so it "
                 "changes by more than twice the amplitude's share")


def fixture_path(model: str) -> Path:
    """The shipped best.json of ``model``'s evolved rider."""
    return data_dir("genomes") / FIXTURES[model]


def load_fixture(model: str) -> dict[str, Any]:
    """``model``'s evolved rider as a plain best.json dict (validated as ``replay`` validates one)."""
    return read_best(fixture_path(model)).to_dict()


def run_genome(doc: dict[str, Any], hz: float, duration: float, theta0_deg: float | None = None) -> Recording:
    """``duration`` s of the genome of ``doc`` closed loop at ``hz``, from ``theta0_deg`` (deg; None: the genome's
    own start), in its model's world with the genome's parameter overrides."""
    start = doc["theta0_deg"] if theta0_deg is None else theta0_deg
    over = {**{k: str(v) for k, v in doc.get("param_overrides", {}).items()},
            "sim.physics_hz": f"{hz:g}", "sim.theta0_deg": f"{start:g}"}
    with make_world(doc["model"], **over) as world:
        return record(world, controller_from_best(doc), duration)


def _fitness(doc: dict[str, Any], rec: Recording) -> float:
    fit = doc["fitness"]
    return score(fit["preset"], rec, FitnessWeights(**fit["weights"])).total


def _window(rec: Recording, seconds: float) -> np.ndarray:
    """Completed half-cycle amplitudes (deg) of the first ``seconds`` of ``rec`` (the same as a run that long:
    the motion up to a time does not depend on when the run stops)."""
    return complete_peaks_deg(rec.theta[rec.t <= seconds + 1e-9])


def genome_rows(model: str, doc: dict[str, Any], episode: float, window: float,
                hz: float | None = None) -> tuple[list[Row], Plot]:
    """The rows and the plot of ``doc``'s genome at ``hz`` (default: the model's rate) vs ``CONVERGENCE_FACTOR``
    x ``hz``, closed loop over ``episode`` s: half cycles in the first ``window`` s (checked), then half cycles
    and fitness over the whole episode (information)."""
    hz = load_params(model).sim.physics_hz if hz is None else hz
    fine_hz = CONVERGENCE_FACTOR * hz
    coarse, fine = run_genome(doc, hz, episode), run_genome(doc, fine_hz, episode)
    name = f"convergence_evolved.{model}"
    who = (f"evolved {doc['algo']} rider ({Path(FIXTURES.get(model, '?')).stem}, {doc['inputs'].get('encoding', 'full')} "
           f"inputs) from {doc['theta0_deg']:g} deg")
    rates = f"{hz:g} vs {fine_hz:g} Hz, closed loop"
    pc, pf = complete_peaks_deg(coarse.theta), complete_peaks_deg(fine.theta)
    f0, f1 = _fitness(doc, coarse), _fitness(doc, fine)
    err = abs(f0 - f1) / max(abs(f1), 1e-9)
    evolved = doc["fitness"]["total"]
    same = episode == doc["episode_s"] and hz == doc["params"]["sim"]["physics_hz"]
    repro = (f"; at {hz:g} Hz it reproduces the evolved fitness {evolved:.4g} "
             f"({'exactly' if f0 == evolved else f'differs: {f0:.6g}'})" if same else "")
    within = "within" if err <= GENOME_TOL else "outside"
    rows = [_amplitude_row(name, _window(coarse, window), _window(fine, window), f"{who}, {window:g} s at {rates}"),
            _amplitude_row(f"{name}.episode", pc, pf, f"{who}, its whole {episode:g} s episode at {rates} "
                           f"(information: {EPISODE_CAUSE.get(model, '')})", checked=False),
            row(f"{name}.fitness", f0, f1, None, "-", kind="relative", error=err,
                notes=f"{doc['fitness']['preset']} fitness over {episode:g} s, {who}, {rates}: {within} the issue's "
                      f"{GENOME_TOL:.0%}{'' if err <= GENOME_TOL else f' ({FITNESS_CAUSE})'}{repro}")]
    plot = Plot(f"{name}: half-cycle amplitudes", "half cycle", "deg", [
        Curve(f"{hz:g} Hz", np.arange(1, len(pc) + 1), pc),
        Curve(f"{fine_hz:g} Hz", np.arange(1, len(pf) + 1), pf, reference=True)], markers=True)
    return rows, plot


def check_convergence_evolved(quick: bool) -> CheckResult:
    """Every shipped evolved humanoid rider at the default rate vs 4x: half-cycle amplitudes and fitness."""
    rows, plots = [], []
    for model in FIXTURES:
        doc = load_fixture(model)
        episode = min(QUICK_S, doc["episode_s"]) if quick else float(doc["episode_s"])
        r, p = genome_rows(model, doc, episode, CONVERGENCE_S / 2 if quick else CONVERGENCE_S)
        rows += r
        plots.append(p)
    return CheckResult(rows, plots)
