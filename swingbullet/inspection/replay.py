"""Replay a genome in its world and analyse the episode (what ``replay`` and ``compare`` share).

:func:`check_fits` checks that the genome fits the world (same model, same
observation and action names) before anything is written; swingbullet.api.replay
records the genome's episode and :func:`complete` adds, from the same start in the same world, the
reference rider's (``Rider.reference_controller``: bang-bang, time-optimal for
the variable-length pendulum; the seated model has no length to switch, so its
reference is the lean-and-tuck heuristic); :func:`analyse` turns both into the numbers of summary.json.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import effort
from ..controllers import make_controller
from ..episode import run_episode
from ..errors import UserError
from ..evolution.fitness import FitnessWeights, evaluate as score, model_effort
from ..evolution.genome_io import controller_from_best
from ..params import Params, episode_overrides
from ..recording import Recording, half_cycle_peaks
from .phase import analyse as analyse_phase
from .phase import channels_for, moves_from_start, plot_phase, pump_events
from .phase_amplitude import phase_vs_amplitude, plot_phase_amplitude
from .source import Genome

log = logging.getLogger(__name__)

MEMORYLESS = ("feedforward", "mlp", "sb3")  # network kinds whose action depends on the observation only


def controller_for(genome: Genome, world: Any):
    """The genome's controller: its network, or a trained RL policy (deterministic)."""
    if genome.policy is not None:
        from ..rl.policy import PolicyController
        return PolicyController(genome.policy, world, genome.doc["action_type"], genome.doc.get("action_repeat", 1),
                                deterministic=genome.doc.get("deterministic", True),
                                phase_obs=genome.doc.get("phase_obs", False))
    return controller_from_best(genome.doc)


def check_fits(genome: Genome, world: Any) -> None:
    """Refuse a genome evolved for another model or another body (inputs / outputs do not fit)."""
    doc = genome.doc
    if doc["model"] != world.model:
        said = f"{genome.path} holds a genome evolved for the {doc['model']} model, not {world.model}: "
        raise UserError(f"{said}drop --model or give a genome of the {world.model} model",  # sb.replay: params=
                        api=f"{said}give params of the {doc['model']} model (or none), or a genome of the "
                            f"{world.model} model")
    ins, outs = tuple(doc["inputs"]["names"]), tuple(doc["outputs"]["names"])
    if ins != tuple(world.observation_names) or outs != tuple(world.action_names):
        raise UserError(f"{genome.path}: the genome's inputs ({', '.join(ins)}) and outputs ({', '.join(outs)}) "
                        f"do not fit this {world.model} world (inputs {', '.join(world.observation_names)}, "
                        f"outputs {', '.join(world.action_names)}): use the parameters it was evolved with")


def genome_overrides(genome: Genome) -> dict[str, str]:
    """The world parameters of the genome's evolution episode, as dotted overrides."""
    doc = genome.doc
    return episode_overrides(doc.get("param_overrides", {}), doc["episode_s"], doc["theta0_deg"])


@dataclass
class Replay:
    """The genome's episode and the reference rider's, from the same start in the same world."""
    genome: Genome
    params: Params
    rec: Recording
    reference: Recording
    reference_controller: str
    events: list
    policy: tuple | None
    start_moves: int = 0  # channels whose first action left the start posture (not in ``events``)

    @property
    def posture_changes(self) -> dict[str, int]:
        """Posture changes: between control steps (the events, eq. 70/71's n), from the start posture to
        the first action, and their total (every move: how ``inspect`` and the sweep count length changes)."""
        n = len(self.events)
        return {"between_control_steps": n, "from_start_posture": self.start_moves, "total": n + self.start_moves}


def run(genome: Genome, world: Any, params: Params, hook: Any = None) -> Replay:
    """The genome's episode in ``world`` (``hook`` per control step), then :func:`complete` (for compare)."""
    check_fits(genome, world)
    controller = controller_for(genome, world)
    world.reset(math.radians(params.sim.theta0_deg))
    rec = run_episode(world, controller, params.sim.duration, progress=hook)
    return complete(genome, world, params, rec, controller)


def complete(genome: Genome, world: Any, params: Params, rec: Recording, controller: Any) -> Replay:
    """The genome's recorded episode ``rec`` (swingbullet.api.replay) with the reference rider's from the same
    start in the same ``world``, the pump events and (memoryless networks) the action map."""
    from .action_map import episode_ranges, policy_grid
    theta0 = math.radians(params.sim.theta0_deg)
    ref_name = world.rider.reference_controller
    world.reset(theta0)
    start = world.start_action  # the posture the genome's episode started in too
    ref = run_episode(world, make_controller(ref_name, world), params.sim.duration)
    events = pump_events(rec, channels_for(world))
    start_moves = moves_from_start(rec, channels_for(world), start)
    policy = None
    if genome.doc["network"]["kind"] in MEMORYLESS and getattr(controller, "memoryless", True):
        template = world.reset(theta0)
        policy = policy_grid(controller, template, *episode_ranges(rec))
    return Replay(genome, params, rec, ref, ref_name, events, policy, start_moves)


def peaks_with_times(rec: Recording) -> tuple[np.ndarray, np.ndarray]:
    """(times s, |amplitude| deg) of each half cycle's turning point (recording.half_cycle_peaks)."""
    peaks = half_cycle_peaks(rec.theta)
    times, k = [], 0
    for p in peaks:
        while k < len(rec.theta) and rec.theta[k] != p:
            k += 1
        times.append(float(rec.t[min(k, len(rec.t) - 1)]))
    return np.asarray(times), np.degrees(np.abs(peaks))


def effort_terms(rec: Recording) -> dict[str, Any]:
    """The episode's effort: mechanical work, metabolic estimate, torque^2, the model's effort equation."""
    out: dict[str, Any] = {
        "work_J": dict(effort.mechanical_work(rec).terms),
        "metabolic_J": dict(effort.metabolic_energy(rec).terms),
        "metabolic_total_J": effort.metabolic_energy(rec).total,
        "torque_squared": dict(effort.torque_squared(rec).terms),
    }
    try:
        out["model_effort_J"] = model_effort(rec)
    except (KeyError, ValueError, IndexError) as exc:  # a recording too short for the movement segmentation
        log.warning("model effort not computed: %s", exc)
        out["model_effort_J"] = None
    return out


def analyse(rp: Replay) -> dict[str, Any]:
    """summary.json additions: genome, replayed fitness, pump phase, amplitude vs reference, effort."""
    doc = rp.genome.doc
    fit = doc.get("fitness", {})
    weights = FitnessWeights(**fit["weights"]) if fit.get("weights") else FitnessWeights()
    replayed = score(fit.get("preset", "eq71"), rp.rec, weights) if fit.get("preset") else None
    t_g, a_g = peaks_with_times(rp.rec)
    t_r, a_r = peaks_with_times(rp.reference)
    max_g = float(a_g.max()) if a_g.size else 0.0
    max_r = float(a_r.max()) if a_r.size else 0.0
    same = (rp.params.sim.duration == doc.get("episode_s")
            and math.isclose(rp.params.sim.theta0_deg, doc.get("theta0_deg", math.nan)))
    return {
        "genome": {"source": str(rp.genome.path), "kind": rp.genome.kind, "algo": doc["algo"],
                   "network": doc["network"]["kind"], "generation": doc.get("generation"),
                   "genome_key": doc.get("genome_key"), "fitness_preset": fit.get("preset"),
                   "fitness_evolved": fit.get("total")},
        "fitness_replayed": {"total": replayed.total, "terms": dict(replayed.terms), "info": dict(replayed.info),
                             "same_episode_as_evolution": same} if replayed else None,
        "posture_changes": rp.posture_changes,
        "pump_phase": analyse_phase(rp.events),
        "pump_phase_vs_amplitude": phase_vs_amplitude(rp.rec, rp.events),
        "amplitude": {
            "reference_controller": rp.reference_controller,
            "peak_times_s": [round(x, 4) for x in t_g], "peaks_deg": [round(float(x), 4) for x in a_g],
            "reference_peak_times_s": [round(x, 4) for x in t_r],
            "reference_peaks_deg": [round(float(x), 4) for x in a_r],
            "max_deg": max_g, "reference_max_deg": max_r,
            "ratio_to_reference": max_g / max_r if max_r > 0 else None,
        },
        "effort": effort_terms(rp.rec),
        "reference_effort": effort_terms(rp.reference),
    }


def plot_amplitude(rp: Replay, path: str | Path) -> None:
    """amplitude.png: half-cycle amplitude against time, genome and reference rider, with theta faint."""
    from ..mpl import pyplot
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(rp.rec.t, np.degrees(np.abs(rp.rec.theta)), color="#1f5fbf", lw=0.4, alpha=0.3)
    ax.plot(rp.reference.t, np.degrees(np.abs(rp.reference.theta)), color="#c0392b", lw=0.4, alpha=0.3)
    for rec, label, colour in ((rp.rec, f"genome ({rp.genome.doc['algo']})", "#1f5fbf"),
                               (rp.reference, rp.reference_controller, "#c0392b")):
        t, a = peaks_with_times(rec)
        ax.plot(t, a, "o-", color=colour, ms=3, label=label)
    ax.set_xlabel("time, s")
    ax.set_ylabel("amplitude per half cycle, deg")
    ax.set_title(f"{rp.genome.label}: amplitude against {rp.reference_controller} from the same start", fontsize=10)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_events_csv(events: list, path: str | Path) -> None:
    import csv
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", "kind", "channel", "theta_rad", "theta_dot_rad_s", "angle_past_bottom_rad",
                    "phase_deg"])
        for e in events:
            w.writerow([f"{e.t:.6g}", e.kind, e.channel, f"{e.theta:.9g}", f"{e.theta_dot:.9g}",
                        f"{e.angle_past_bottom:.9g}", f"{e.phase_deg:.6g}"])


def write_analysis(rp: Replay, out: Path, analysis: dict[str, Any]) -> None:
    """pump_phase.png, pump_events.csv, action_map.png, amplitude.png, pump_phase_amplitude.png into ``out``."""
    from .action_map import plot_action_map
    label = rp.genome.label
    plot_phase(rp.events, analysis["pump_phase"], out / "pump_phase.png", title=f"{label}: pump phase, where in the swing each decision falls (report fig. 42)")
    write_events_csv(rp.events, out / "pump_events.csv")
    plot_action_map(rp.rec, out / "action_map.png", rp.policy, title=f"{label}: action map, what each joint does against swing angle and rate")
    plot_amplitude(rp, out / "amplitude.png")
    plot_phase_amplitude(analysis["pump_phase_vs_amplitude"], rp.rec.meta.get("model", ""),
                         out / "pump_phase_amplitude.png", title=f"{label}: pumping phase against amplitude")
