"""Checks that the motion converges in the physics step and the solver's iterations.

- ``convergence``: each built-in rider's own controller (pendulum bang-bang, the humanoids' heuristic) at
  the default physics rate and at 4x it, from each of several start angles (``CONVERGENCE_ANGLES_DEG``,
  so that no one lucky start decides it); the amplitude of every completed half cycle over 12 s must
  agree within 2 % or 0.5 deg (the issue's tolerance). Two rows per start:

  * closed loop (the checked row the issue asks for): each run's controller decides at its 60 Hz control
    steps from its own state, so a decision can move by a control step (1/60 s) between the rates; the
    notes say how many moved;
  * open loop (``.open_loop``): the coarse rate replays the fine run's decisions, step for step, so what
    differs is the integration alone. Checked for the riders in ``OPEN_LOOP_CHECKED``; for the seated
    rider on its chain an information row (any perturbation grows there, at every rate: see below).

  Full mode adds the starts measured not converged at the default rate (``CONVERGENCE_LIMITS``: standing 35
  and 40 deg, seated 18 deg) as information rows with their cause in the notes.

  What diverges, measured (issue 9): the standing rider's integration, not its decisions. Replayed open
  loop from 20 deg its amplitudes converge at first order (half-cycle 10, vs 4800 Hz: -2.71 / -1.36 /
  -0.54 / -0.18 deg at 300 / 600 / 1200 / 2400 Hz), and the energy the muscles put in but the swing does
  not get is first order too (27 / 15 / 7.8 / 2.0 J of 540 J over 12 s at 300 / 600 / 1200 / 4800 Hz),
  lost while the joints move fast (90 % of it above 4 rad/s) by Bullet's semi-implicit Euler step (which
  term, the hand loop's velocity-level constraint or the velocity forces, is not isolated). The seated rider on its 2-link chain diverges in the chain's pitch mode and the trunk's strikes
  on the hip stop (83-88 J lost in one strike): on a rod it converges at 240 Hz.
- ``solver``: the same half-cycle amplitudes at the default constraint-solver
  iterations vs 1000 iterations to a residual of 1e-9 (same rate), same tolerance:
  the solver's early stop changes the motion no more than the step may.
- ``convergence_genome``: a GA genome evolved on the pendulum (a few quick
  generations, fixed seed) replayed at 4x the rate: fitness within 5 %.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..controllers import make_controller
from ..params import load_params
from ..recording import Recording, half_cycle_peaks
from ..world import SwingWorld
from .base import CheckResult, Curve, FunctionController, Plot, Row, deg, make_world, record, row

CONVERGENCE_REL = 0.02  # relative, per half-cycle amplitude (issue)
CONVERGENCE_ABS_DEG = 0.5  # deg: or this, whichever is larger
CONVERGENCE_FACTOR = 4  # the finer rate is this many times the default
CONVERGENCE_CAP_DEG = 150.0  # deg: half cycles above this are not compared: near the top an amplitude is
# ill-conditioned (d theta = dE / (M g d sin theta): at 173 deg 8x as sensitive to energy as at 90 deg)
CONVERGENCE_S = 12.0  # s of simulated pumping (quick: 6)
CONVERGENCE_CASES = {"pendulum": "bangbang", "standing": "heuristic", "seated": "heuristic"}
CONVERGENCE_ANGLES_DEG = (2.0, 5.0, 10.0, 20.0, 30.0)  # deg: start angles of the ``convergence`` rows
CONVERGENCE_QUICK_ANGLES_DEG = (5.0, 20.0)  # deg: the same in quick mode (the test suite)
_STANDING_HIGH = ("the 12 s reach 125-133 deg; no stop strike, no one event: from 40 deg open loop each half cycle's "
                  "gain in 1 - cos theta is 0.25-0.42 % short at 600 Hz vs 9600 Hz (2400 Hz: 0.04-0.09 %, first "
                  "order), 2.5 % of the energy by the 8th half cycle, and above 90 deg an amplitude is more "
                  "sensitive to energy than the 2 % allowance grows; 2400 vs 9600 Hz: 0.78 closed loop from 40 deg")
CONVERGENCE_LIMITS = {  # model -> {start deg: cause}: starts measured not converged at the default rate (information)
    "standing": {35.0: _STANDING_HIGH, 40.0: _STANDING_HIGH},
    "seated": {18.0: "the 2-link chain's pitch mode and the trunk's strikes on the hip stop, events whose timing the "
                     "step decides (the solver is not the cause; at 1920 vs 7680 Hz 0.56)"},
}
OPEN_LOOP_CHECKED = ("pendulum", "standing")  # riders whose open-loop rows are checked (the others: information)
SOLVER_STRICT_ITERATIONS = 1000  # the ``solver`` check's reference: this many constraint-solver iterations
SOLVER_STRICT_RESIDUAL = 1e-9  # and this least-squares residual (PyBullet's default 1e-7)
GENOME_TOL = 0.05  # relative fitness change at 4x the rate (issue)


def complete_peaks_deg(theta: np.ndarray) -> np.ndarray:
    """|amplitude| of every half cycle that ended (a crossing of the vertical closed it), deg.

    The run's last half cycle is still under way when the recording stops: its "peak" is the angle at the
    end, which two runs a few milliseconds apart in phase put degrees apart (from 20 deg, 8.2 vs 13.2 deg at
    1200 vs 300 Hz). A swing that never crosses keeps its one peak (its largest excursion).
    """
    peaks = np.abs(deg(half_cycle_peaks(theta)))
    return peaks[:-1] if len(peaks) > 1 else peaks


def amplitude_share(coarse: np.ndarray, fine: np.ndarray) -> tuple[float, int, int, bool]:
    """(worst share, its index, half cycles compared, capped): the worst half-cycle amplitude difference of
    ``coarse`` from ``fine`` (deg, completed half cycles) as a share of max(0.5 deg, 2 % of ``fine``), up to
    the first half cycle above the cap. The two runs may end one crossing apart (a crossing just before the
    end in one run only); more than that is a different motion: inf."""
    n = n_all = min(len(coarse), len(fine))
    above = np.maximum(coarse[:n], fine[:n]) > CONVERGENCE_CAP_DEG
    n = int(np.argmax(above)) if np.any(above) else n
    allow = np.maximum(CONVERGENCE_ABS_DEG, CONVERGENCE_REL * fine[:n])
    share = np.abs(coarse[:n] - fine[:n]) / allow
    k = int(np.argmax(share)) if n else 0
    worst = float(share[k]) if n and (abs(len(coarse) - len(fine)) <= 1 or n < n_all) else math.inf
    return worst, k, n, n < n_all


def _amplitude_row(name: str, coarse: np.ndarray, fine: np.ndarray, what: str, checked: bool = True) -> Row:
    """The row of :func:`amplitude_share`: the worst share, checked against 1 (or information only)."""
    worst, k, n, cut = amplitude_share(coarse, fine)
    capped = f" (then over {CONVERGENCE_CAP_DEG:g} deg: not compared)" if cut else ""
    return row(name, worst, 0.0, 1.0 if checked else None, "-", kind="share", error=worst,
               notes=f"{what}, {n} half cycles{capped}; worst: half cycle {k + 1}, {coarse[k]:.2f} vs "
                     f"{fine[k]:.2f} deg (share of max(0.5 deg, 2 %))" if n else "no half cycles")


def _peaks_deg(model: str, controller: str, duration: float, **over: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    world = make_world(model, **over)
    with world:
        rec = record(world, make_controller(controller, world), duration)
    return complete_peaks_deg(rec.theta), rec.t, deg(rec.theta)


def _run(model: str, controller: str, duration: float, hz: float, theta0_deg: float,
         actions: np.ndarray | None = None) -> Recording:
    """``duration`` s of ``model`` at ``hz`` from ``theta0_deg``: under ``controller``, or replaying ``actions``
    (one row per control step, as ``Recording.action``) open loop."""
    world = make_world(model, **{"sim.physics_hz": f"{hz:g}", "sim.theta0_deg": f"{theta0_deg:g}"})
    with world:
        if actions is None:
            ctrl = make_controller(controller, world)
        else:
            dt, last = world.control_dt, len(actions) - 1
            ctrl = FunctionController(world, lambda t: actions[min(int(round(t / dt)), last)])
        return record(world, ctrl, duration)


def decision_steps(action: np.ndarray) -> np.ndarray:
    """Control steps (indices into ``Recording.action``) at which the action changes."""
    a = np.asarray(action)[:-1]  # the last row is never applied
    return np.flatnonzero(np.any(a[1:] != a[:-1], axis=1)) + 1 if len(a) > 1 else np.zeros(0, dtype=int)


def _decision_note(coarse: np.ndarray, fine: np.ndarray) -> str:
    """How the coarse run's decisions moved from the fine run's, in control steps."""
    n = min(len(coarse), len(fine))
    shift = np.abs(coarse[:n] - fine[:n])
    moved = int(np.count_nonzero(shift))
    most = f" (at most {int(shift.max())} control steps)" if moved else ""
    return f"{len(coarse)} vs {len(fine)} decisions, {moved} of the first {n} moved{most}"


def start_rows(model: str, controller: str, a: float, duration: float, cause: str = "") -> tuple[list[Row], list[Curve]]:
    """The closed- and open-loop rows of ``model`` under ``controller`` from ``a`` deg, ``duration`` s at the default
    rate vs 4x, and their plot curves. ``cause``: a known limitation, measured: both rows are information, the
    cause in their notes."""
    hz = load_params(model).sim.physics_hz
    fine_hz = CONVERGENCE_FACTOR * hz
    fine = _run(model, controller, duration, fine_hz, a)
    coarse = _run(model, controller, duration, hz, a)
    replay = _run(model, controller, duration, hz, a, actions=fine.action)
    pf, pc, po = (complete_peaks_deg(r.theta) for r in (fine, coarse, replay))
    what = f"{controller} from {a:g} deg, {duration:g} s at {hz:g} vs {fine_hz:g} Hz"
    why = f" (information, not converged at the default rate: {cause})" if cause else ""
    rows = [_amplitude_row(f"convergence.{model}.{a:g}deg", pc, pf,
                           f"{what}, closed loop ({_decision_note(decision_steps(coarse.action), decision_steps(fine.action))})"
                           f"{why}", checked=not cause),
            _amplitude_row(f"convergence.{model}.{a:g}deg.open_loop", po, pf,
                           f"{what}, open loop: the {fine_hz:g} Hz run's decisions replayed{why}",
                           checked=model in OPEN_LOOP_CHECKED and not cause)]
    curves = [Curve(f"{a:g} deg, {hz:g} Hz", np.arange(1, len(pc) + 1), pc),
              Curve(f"{a:g} deg, {fine_hz:g} Hz", np.arange(1, len(pf) + 1), pf, reference=True)]
    return rows, curves


def check_convergence(quick: bool) -> CheckResult:
    """Half-cycle amplitudes at the default physics rate vs 4x it, every built-in rider, from several starts:
    closed loop, and open loop with the fine run's decisions; full mode adds the known limits
    (``CONVERGENCE_LIMITS``) as information rows."""
    duration = CONVERGENCE_S / 2 if quick else CONVERGENCE_S
    angles = CONVERGENCE_QUICK_ANGLES_DEG if quick else CONVERGENCE_ANGLES_DEG
    rows, plots = [], []
    for model, controller in CONVERGENCE_CASES.items():
        curves = []
        limits = {} if quick else CONVERGENCE_LIMITS.get(model, {})
        for a in (*angles, *limits):
            r, c = start_rows(model, controller, a, duration, limits.get(a, ""))
            rows += r
            curves += c
        plots.append(Plot(f"convergence.{model}: half-cycle amplitudes", "half cycle", "deg", curves, markers=True))
    return CheckResult(rows, plots)


def check_solver(quick: bool) -> CheckResult:
    """Half-cycle amplitudes at the default solver iterations vs a strict solver (same rate), every rider."""
    duration = CONVERGENCE_S / 2 if quick else CONVERGENCE_S
    rows, plots = [], []
    strict = {"sim.solver_iterations": f"{SOLVER_STRICT_ITERATIONS}", "sim.solver_residual": f"{SOLVER_STRICT_RESIDUAL:g}"}
    for model, controller in CONVERGENCE_CASES.items():
        its = load_params(model).sim.solver_iterations
        coarse, t0, th0 = _peaks_deg(model, controller, duration)
        fine, t1, th1 = _peaks_deg(model, controller, duration, **strict)
        rows.append(_amplitude_row(f"solver.{model}", coarse, fine,
                                   f"{controller}, {duration:g} s, {its} vs {SOLVER_STRICT_ITERATIONS} solver "
                                   f"iterations (residual {SOLVER_STRICT_RESIDUAL:g})"))
        plots.append(Plot(f"solver.{model}: swing angle", "time (s)", "deg", [
            Curve(f"{its} iterations", t0, th0),
            Curve(f"{SOLVER_STRICT_ITERATIONS} iterations", t1, th1, reference=True)]))
    return CheckResult(rows, plots)


def check_convergence_genome(quick: bool) -> CheckResult:
    """An evolved pendulum GA genome's fitness at the default rate and at 4x it."""
    from ..evolution.evaluate import Evaluator
    from ..evolution.ga import GeneticAlgorithm
    from ..evolution.run_config import default_config_path, load_run_config
    from ..evolution.runner import spec_for
    episode, pop, gens = (10.0, 12, 2) if quick else (20.0, 40, 5)
    rc = load_run_config(default_config_path("ga", "pendulum")).with_overrides(episode_s=episode)
    world = SwingWorld(load_params("pendulum"))
    hz = world.params.sim.physics_hz
    mlp = rc.ga.mlp(len(world.observation_names), len(world.action_names))
    world.close()
    ga = GeneticAlgorithm(dataclasses.replace(rc.ga, population_size=pop), mlp, seed=1)
    spec = spec_for(rc, mlp.as_dict())
    best: tuple[float, Any, Any] = (-math.inf, None, None)
    with Evaluator(spec) as ev:
        for _ in range(gens):
            res = ev.evaluate(list(ga.population.items()))
            fit = {k: (r.fitness if r.ok else -math.inf) for k, r in res.items()}
            key = max(fit, key=lambda k: (fit[k], -k))
            if fit[key] > best[0]:
                best = (fit[key], ga.population[key].copy(), res[key])
            ga.reproduce({k: (v if math.isfinite(v) else -1e9) for k, v in fit.items()})
    over = dict(rc.param_overrides)
    fine_rc = rc.with_overrides(param_overrides={**over, "sim.physics_hz": f"{CONVERGENCE_FACTOR * hz:g}"})
    with Evaluator(spec_for(fine_rc, mlp.as_dict())) as ev:
        fine = ev.evaluate([(0, best[1])])[0]
    f0, f1 = best[0], fine.fitness
    err = abs(f0 - f1) / max(abs(f1), 1e-9) if fine.ok else math.inf
    i0, i1 = best[2].info, fine.info
    return CheckResult([row("convergence_genome", f0, f1, GENOME_TOL, "-", kind="relative", error=err,
                            notes=f"best of a {pop} x {gens} GA run (seed 1, {episode:g} s episodes, eq. 71) at "
                                  f"{hz:g} Hz vs {CONVERGENCE_FACTOR * hz:g} Hz: {i0.get('theta_max_deg', 0):.1f} vs "
                                  f"{i1.get('theta_max_deg', 0):.1f} deg in {i0.get('pumps', 0):g} vs "
                                  f"{i1.get('pumps', 0):g} length changes")])

