"""``swingbullet replay PATH --out DIR``: run an evolved genome in its world and analyse how it pumps.

Writes what ``simulate`` writes (trajectory.csv, summary.json, angle.png,
energy.png, a video with --video or --gif) plus pump_phase.png, pump_phase_amplitude.png (the
stand-up or lean-back angle against amplitude, beside published findings on people) and pump_events.csv
(swing angle and phase at each stand-up and squat, or lean and leg swing),
action_map.png (each joint against swing angle and rate) and amplitude.png
(amplitude per half cycle against the bang-bang rider from the same start).
summary.json holds these numbers and the episode's effort terms. World
parameters default to those the genome was evolved with; the flags override.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from ..errors import UserError
from .._display import check_display
from ..outputs import EPISODE_FILES, REPLAY_FILES, check_results_dir, log_budget, results_dir, write_episode
from .inspect import add_trust_argument
from .video_args import add_video_arguments, clips_from_args
from .simulate import add_world_arguments, check_urdf, params_from_args

log = logging.getLogger(__name__)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="run an evolved genome and analyse its pumping (phase, action map)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("path", metavar="PATH", help="best.json, a run directory, or (with --trust-pickle) a checkpoint")
    add_world_arguments(p, model_required=False, from_genome=True)
    add_video_arguments(p, what="the genome's episode")
    add_trust_argument(p)
    p.set_defaults(func=run)


def genome_params(args: argparse.Namespace, genome):
    """World parameters: the genome's evolution episode, then the command line's overrides."""
    from ..inspection.replay import genome_overrides
    model = genome.doc["model"]
    if args.model is not None and args.model != model:
        raise UserError(f"{genome.path} holds a genome evolved for the {model} model, not {args.model}: "
                        f"drop --model or give a genome of the {args.model} model")
    return params_from_args(args, model, base=genome_overrides(genome))


def run(args: argparse.Namespace) -> int:
    from .. import api
    from ..inspection import replay as rp_mod
    from ..inspection.source import load_genome

    genome = load_genome(args.path, trust_pickle=args.trust_pickle)
    params = genome_params(args, genome)
    check_urdf(args.urdf, params)
    out = Path(args.out)
    check_results_dir(out, args.overwrite, EPISODE_FILES + REPLAY_FILES)
    if args.gui:
        check_display()
    clips = clips_from_args(args, out)
    with results_dir(out, lock=True):  # one process at a time writes into out ("in use" for a second)
        check_results_dir(out, args.overwrite, EPISODE_FILES + REPLAY_FILES)  # again, under the lock
        replay = api.replay(genome, params=params, gui=args.gui, urdf=args.urdf, progress=True, clips=clips,
                            analyse=True)
        analysis = rp_mod.analyse(replay)
        summ = write_episode(replay.rec, out, {"controller": "genome", **analysis}, replay.events)
        rp_mod.write_analysis(replay, out, analysis)
    amp = analysis["amplitude"]
    moves = replay.posture_changes
    log.info("%s: max amplitude %.2f deg over %.1f s (%s: %.2f deg), %d pump events (changes between control "
             "steps) + %d from the start posture = %d posture changes; files in %s",
             genome.label, summ["max_amplitude_deg"], summ["duration_s"], amp["reference_controller"],
             amp["reference_max_deg"], moves["between_control_steps"], moves["from_start_posture"], moves["total"],
             out)
    log_budget(summ)
    for kind, st in analysis["pump_phase"].items():
        log.info("  %-9s n=%-3d angle past the bottom %.2f +- %.2f deg, phase %.1f +- %.1f deg", kind, st["count"],
                 st["angle_past_bottom_mean_deg"], st["angle_past_bottom_std_deg"], st["phase_mean_deg"],
                 st["phase_std_deg"])
    if not replay.rec.ok:
        log.error("simulation stopped early (%s); results up to then are in %s, marked incomplete",
                  replay.rec.status, out)
        return 1
    return 0
