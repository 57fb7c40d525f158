"""``swingbullet inspect PATH``: the genome's network, fitness and provenance; ``--draw`` draws it."""

from __future__ import annotations

import argparse
import json
import logging
import sys

log = logging.getLogger(__name__)


def add_trust_argument(p: argparse.ArgumentParser) -> None:
    """``--trust-pickle``, shared by inspect, replay, compare and export."""
    p.add_argument("--trust-pickle", action="store_true",
                   help="allow PATH to be a pickle (a checkpoint or best.pkl); loading a pickle runs code "
                        "from it, so only use files you trust (best.json needs no trust)")


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("inspect", help="show an evolved genome's network, fitness and provenance",
                       description="Show the genome of a best.json, a run directory or (with --trust-pickle) "
                                   "a checkpoint: nodes and connections with named inputs and outputs, "
                                   "enabled/disabled and unused counts, activations, fitness and its terms, "
                                   "model and config. For a pendulum genome scored by eq. 70/71 its episode is "
                                   "replayed once for its length changes, in the episode and until 90 deg, every "
                                   "move counted, the first from the start posture (standing) included, as the "
                                   "exact half-cycle map counts them (10 from 10 to 90 deg with 2.5 / 3.5 m).")
    p.add_argument("path", metavar="PATH", help="best.json, a run directory of `swingbullet evolve`, or a "
                                                "checkpoint / best.pkl (with --trust-pickle)")
    p.add_argument("--draw", metavar="FILE", help="draw the network to FILE.png, .svg or .pdf (matplotlib)")
    p.add_argument("--overwrite", action="store_true", help="replace the --draw file if it exists")
    p.add_argument("--prune", action="store_true", help="drop hidden nodes that reach no output, and disabled "
                                                        "connections, from the table and the drawing")
    p.add_argument("--json", action="store_true", help="print the same information as JSON")
    add_trust_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..inspection.drawing import draw_network
    from ..inspection.genome_view import describe, format_table, graph_of
    from ..inspection.source import load_genome

    if args.draw:  # before any work: an existing file is kept unless --overwrite
        from ..rundir import check_file_writable
        check_file_writable(args.draw, "--draw", args.overwrite)
    genome = load_genome(args.path, trust_pickle=args.trust_pickle)
    if genome.policy is not None:  # an RL run: no node graph to draw
        from ..errors import UserError
        from ..inspection.rl_view import describe_rl, format_rl
        if args.draw or args.prune:
            raise UserError(f"{args.path} is an RL run: --draw and --prune work on evolved networks; its layers "
                            f"are listed without them")
        info = describe_rl(genome)
        sys.stdout.write(json.dumps(info, indent=2, default=str) + "\n" if args.json else format_rl(info))
        return 0
    info = describe(genome, prune=args.prune)
    if info["model"] == "pendulum" and info["fitness"]["preset"] in ("eq70", "eq71"):
        from dataclasses import asdict
        from ..inspection.reach import replay_length_changes
        info["length_changes"] = asdict(replay_length_changes(genome.doc))  # one 20 s pendulum episode
    if args.draw:
        g = graph_of(genome.doc)
        drawn = draw_network(g.pruned() if args.prune else g, args.draw,
                             title=f"{genome.label}, fitness {info['fitness']['total']:.4g}")
        info["drawing"] = {"path": str(drawn.path), "nodes": drawn.nodes, "edges": drawn.edges}
        log.info("drew %d nodes and %d connections to %s", drawn.nodes, drawn.edges, drawn.path)
    if args.json:
        sys.stdout.write(json.dumps(info, indent=2) + "\n")
    else:
        sys.stdout.write(format_table(info))
    return 0
