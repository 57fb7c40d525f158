"""Writing a run's files: the episode outputs shared by simulate and replay.

Atomic writes live in :mod:`swingbullet.rundir` (re-exported here for old imports).
"""

from __future__ import annotations

import logging
import shutil
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from .plots import plot_angle, plot_energy
from .energy_budget import energy_budget
from .step_checks import step_warning
from .inspection.phase_amplitude import phase_vs_amplitude
from .pump_metrics import posture_switches, pumping_metrics
from .recording import Recording, summary
from .rundir import DirLock, check_writable, finite_or_null, remove_temporaries, write_json_atomic, write_with
from .errors import UserError

log = logging.getLogger(__name__)

EPISODE_FILES = ("trajectory.csv", "summary.json", "angle.png", "energy.png", "animation.gif")
REPLAY_FILES = ("pump_phase.png", "pump_events.csv", "action_map.png", "amplitude.png", "pump_phase_amplitude.png")
COMPARE_FILES = ("compare.csv", "compare.json", "amplitude.png", "fitness.png")
MODEL_FILES = ("trajectory.csv", "summary.json", "angle_velocity.png", "energy.png", "drive_overlay.png", "power.png")
# the results each command writes (its --out); one command's files never mix into another's
RESULT_FILES = {"simulate": EPISODE_FILES, "replay": EPISODE_FILES + REPLAY_FILES, "compare": COMPARE_FILES,
                "model": MODEL_FILES}
# files that make a directory another command's run (evolve, train, sweep, pareto, reproduce)
RUN_MARKERS = ("run.json", "stats.csv", "checkpoints", "learning.csv", "sweep.csv", "pareto.csv", "report.md")


def refuse_foreign(out: str | Path, markers: tuple[str, ...], what: str, flag: str = "--out",
                   api: str | None = None) -> None:
    """UserError if ``out`` holds any of ``markers`` (files of ``what``): one command's files never mix into another's.

    ``api``: the Python API's keyword argument that gave ``out`` (``out``), for its wording (``out='DIR'``)."""
    present = [f for f in markers if (Path(out) / f).exists()]
    if present:
        said = (f" holds {what} ({', '.join(present[:3])}): this command's files would mix into it; give another "
                f"directory")
        raise UserError(f"{flag} {out}{said}", api=None if api is None else f"{api}={str(out)!r}{said}")


def foreign_results(files: tuple[str, ...]) -> tuple[str, ...]:
    """The files of :data:`RESULT_FILES` that a command writing ``files`` does not write (another's results)."""
    mine = set(files)
    return tuple(dict.fromkeys(f for fs in RESULT_FILES.values() for f in fs if f not in mine))


def summary_owner(out: str | Path) -> str | None:
    """Which command wrote ``out/summary.json``: replay (controller "genome"), simulate (another controller),
    None (no summary, unreadable, or model's, which has no controller)."""
    import json
    try:
        controller = json.loads((Path(out) / "summary.json").read_text()).get("controller")
    except (OSError, ValueError, AttributeError):
        return None
    if not isinstance(controller, str):
        return None
    return "replay" if controller == "genome" else "simulate"


def check_results_dir(out: str | Path, overwrite: bool, files: tuple[str, ...] = EPISODE_FILES,
                      command: str | None = None) -> None:
    """Before any work: ``out`` must be writable, hold no other command's files (simulate's and replay's
    told apart by their summary.json, so neither replaces the other's even with ``overwrite``), and none of
    ``files`` (unless ``overwrite``)."""
    out = Path(out)
    check_writable(out)
    refuse_foreign(out, RUN_MARKERS, "another command's run")
    refuse_foreign(out, foreign_results(files), "another command's results")
    owner = summary_owner(out) if command in ("simulate", "replay") else None
    if owner is not None and owner != command:
        raise UserError(f"--out {out} holds {owner}'s results (summary.json): {command}'s files would replace "
                        f"them; give another directory")
    present = [f for f in files if (out / f).exists()]
    if present and not overwrite:
        raise UserError(f"--out {out} already holds results ({', '.join(present)}): add --overwrite to "
                        f"replace them, or choose another directory")


@contextmanager
def results_dir(out: str | Path, lock: bool = False) -> Iterator[Path]:
    """Create ``out`` for writing; on failure remove what this left behind (the whole dir if it made it).

    ``lock``: hold ``out``'s :class:`~swingbullet.rundir.DirLock` (evolve's) while inside, so a second
    process writing there gets one "in use" line (UserError) before it runs anything.
    """
    out = Path(out)
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    held = DirLock(out).acquire() if lock else None  # refused: the other process owns out; leave it alone
    try:
        remove_temporaries(out, recursive=False)
        yield out
    except BaseException:
        if created:
            shutil.rmtree(out, ignore_errors=True)
        else:
            remove_temporaries(out, recursive=False)
        raise
    finally:
        if held is not None:
            held.release()


def write_episode(rec: Recording, out: str | Path, extra: dict[str, Any] | None = None,
                  events: list[Any] | None = None) -> dict[str, Any]:
    """Write trajectory.csv, summary.json, angle.png and energy.png into ``out``; returns the summary.

    ``events``: pump events to mark on angle.png (inspection.phase.pump_events).
    summary.json carries ``energy_budget`` (J: swing_energy_gained = muscle_positive_work +
    muscle_negative_work + friction_work + lost_in_stops + integrator_residual, with the PD
    spring / damping split of the muscle work; swingbullet.energy_budget) and ``pumping``
    (efficiency, posture switches, pump angle, power; swingbullet.pump_metrics) and
    ``pump_phase_vs_amplitude`` (swingbullet.inspection.phase_amplitude), and ``step_warning`` (a line
    when the physics step looks too coarse for the motion, swingbullet.step_checks; else null).
    summary.json is strict JSON: a value that is not finite (NaN, infinity) is
    written as null and its name listed under ``non_finite``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_with(out / "trajectory.csv", rec.write_csv)
    summ = summary(rec)
    summ["complete"] = rec.ok
    summ["energy_budget"] = energy_budget(rec).as_dict()
    summ["pumping"] = pumping_metrics(rec)
    summ["pump_phase_vs_amplitude"] = phase_vs_amplitude(rec, posture_switches(rec))
    summ["step_warning"] = step_warning(rec.meta, summ["energy_budget"])  # None, or the line the run logged
    if extra:
        summ.update(extra)
    found: list[str] = []
    clean = finite_or_null(summ, found=found)
    if found:
        clean["non_finite"] = found
        log.warning("summary.json: %s not finite, written as null", ", ".join(found))
    write_json_atomic(out / "summary.json", clean)
    if extra and "controller" in extra:
        rec.meta.setdefault("controller", extra["controller"])
    write_with(out / "angle.png", lambda p: plot_angle(rec, p, events))
    write_with(out / "energy.png", lambda p: plot_energy(rec, p))
    log.info("wrote %s", out)
    return summ


def log_budget(summ: dict[str, Any]) -> None:
    """Log lines: where the energy went (J), how the rider pumped, its pump phase against amplitude."""
    b, m = summ.get("energy_budget"), summ.get("pumping")
    if b:
        log.info("  energy J: gained %.1f = muscle +%.1f %.1f, friction %.1f, stops %.1f, integrator %.1f "
                 "(PD damping did %.1f of the muscle work)", b["swing_energy_gained_J"],
                 b["muscle_positive_work_J"], b["muscle_negative_work_J"], b["friction_work_J"],
                 b["lost_in_stops_J"], b["integrator_residual_J"], b["pd_damping_work_J"])
    if m:
        def f(x: Any, spec: str = ".3g") -> str:
            return "-" if x is None else format(x, spec)
        pa = m["pump_angle"]
        log.info("  pumping: efficiency %s (ideal bang-bang %s), %s switches per cycle (median %s per half "
                 "cycle), %s at %s +- %s deg past the bottom, %s W mechanical, %s W metabolic, %s J per J gained",
                 f(m["mechanical_efficiency"]), f(m["ideal_bangbang_efficiency"]), f(m["switches_per_cycle"]),
                 f(m["switches_per_half_cycle_median"]), pa["kind"], f(pa["mean_deg"], ".1f"),
                 f(pa["sd_deg"], ".1f"), f(m["mean_mechanical_power_W"], ".0f"),
                 f(m["mean_metabolic_power_W"], ".0f"), f(m["effort_per_joule_gained"]))
        ladder = m.get("effort_to_amplitude") or []
        if ladder:
            log.info("  effort per joule gained from the start until the amplitude reaches: %s",
                     ", ".join(f"{x['amplitude_deg']:g} deg {f(x['effort_per_joule'])} (at {x['t_s']:.1f} s)"
                               for x in ladder))
        if m.get("transferred_between_joints_J") is not None:
            log.info("  positive work: %.1f J by the whole body, %.1f J more passed from joint to joint "
                     "(absorbed by another joint in the same step)", m["body_positive_work_J"],
                     m["transferred_between_joints_J"])
        src = m.get("energy_sources") or {}
        if src.get("com_raising_J") is not None:
            log.info("  energy sources (Post et al. 2007): raising the centre of mass %.1f J (share %s; half "
                     "cycles below / above the median amplitude %s / %s), the rest %.1f J", src["com_raising_J"],
                     f(src["com_share"]), f(src["com_share_low"]), f(src["com_share_high"]), src["other_J"])
    pva = summ.get("pump_phase_vs_amplitude")
    if pva and pva.get("slope_deg_per_deg") is not None:
        log.info("  %s angle against amplitude: slope %+.3f deg/deg over %d half cycles (seated people: "
                 "negative, Hirata et al. 2023; standing optimum: 0 at the bottom, Wirkus et al. 1998)",
                 pva["kind"], pva["slope_deg_per_deg"], len(pva["points"]))
    if pva and pva.get("cycle_phase_slope_deg_per_deg") is not None:
        ph = np.array([p["cycle_phase_deg"] for p in pva["points"]], dtype=float)
        ph = ph[np.isfinite(ph)]
        log.info("  %s cycle phase %.1f +- %.1f deg (0 at the bottom going forward, -90 at the backward extreme, "
                 "+90 at the forward extreme), slope %+.3f deg/deg against amplitude", pva["kind"], ph.mean(),
                 ph.std(), pva["cycle_phase_slope_deg_per_deg"])
    bp = (pva or {}).get("body_phase") or {}
    if bp.get("fitted"):
        n = bp["fitted"]
        slope = bp.get("centre_slope_deg_per_deg")
        line = (f"  from the motion: {bp['posture_words']} centred at cycle phase {bp['centre_mean_deg']:.1f} +- "
                f"{bp['centre_sd_deg']:.1f} deg over {n} cycle{'s' if n != 1 else ''}"
                + (f" (slope {slope:+.3f} deg/deg against amplitude)" if slope is not None else ""))
        if bp.get("halfway_mean_deg") is not None:
            hs = bp.get("halfway_slope_deg_per_deg")
            line += (f", halfway there at {bp['halfway_mean_deg']:.1f} +- {bp['halfway_sd_deg']:.1f}"
                     + (f" (slope {hs:+.3f})" if hs is not None else ""))
        log.info("%s", line)


__all__ = ["COMPARE_FILES", "EPISODE_FILES", "MODEL_FILES", "REPLAY_FILES", "RESULT_FILES", "check_results_dir",
           "foreign_results", "refuse_foreign", "summary_owner", "log_budget", "results_dir", "write_episode", "write_json_atomic"]
