"""The reproduce items beyond the first four: the energy table, the speed table and the GA study (the README's
reduced run of Table 4's grid and its figure).

Each item runs what the README says made its numbers (``swingbullet validate``'s energy check,
``tools/bench.py``, ``swingbullet sweep``) and returns report lines with the README's numbers beside.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

# (README row label, model, overrides): the energy table's rows, in its order
ENERGY_ROWS = (
    ("pendulum", "pendulum", {}),
    ("pendulum + flywheel", "pendulum", {"pendulum.flywheel": "true"}),
    ("standing, 2-link chain, hands on the rope", "standing", {"swing.kind": "chain", "swing.links": "2"}),
    ("standing, rod", "standing", {"swing.kind": "rod"}),
    ("standing, 3-link 2.5 m chain", "standing", {"swing.kind": "chain", "swing.links": "3", "swing.length": "2.5"}),
    ("seated, 2-link chain", "seated", {"swing.kind": "chain", "swing.links": "2"}),
    ("seated, rod", "seated", {"swing.kind": "rod"}),
    ("seated with arms on the chain", "seated", {"swing.kind": "chain", "seated.arms": "true"}),
)
ENERGY_S = 60.0  # s held, as the README's table (quick: 10 s, as validate --quick)
BENCH = Path(__file__).resolve().parents[1] / "tools" / "bench.py"
# the README's reduced Table 4 run; quick: a tiny grid of the same shape
TABLE4_GRID = ["--grid", "GA.random_enabled=true,false", "--grid", "GA.elitist_enabled=true,false",
               "--grid", "GA.crossover_method=average,uniform"]  # columns in the README table's order
TABLE4_FULL = ["--set", "GA.population_size=20", "--seeds", "2", "--generations", "5"]
TABLE4_QUICK = ["--set", "GA.population_size=6", "--set", "swingbullet.episode=3", "--seeds", "1",
                "--generations", "2"]


def _readme_row(text: str, label: str) -> list[str]:
    """The cells of the README table row whose first cell is ``label`` ([] if none)."""
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells and cells[0] == label:
            return cells
    return []


def energy_row(model: str, over: dict[str, str], duration: float) -> dict[str, float]:
    """The energy check's numbers for one world (swingbullet.validation.energy_checks): swing energy J and
    the max |E' - E'0 - W|, |E - E0 - W| and |E - E0| over ``duration`` s, as shares of it."""
    from .validation.base import make_world, swing_energy
    from .validation.energy_checks import ENERGY_THETA0_DEG, shadow_energy_record
    with make_world(model, **over) as world:
        e_swing = swing_energy(world, math.radians(ENERGY_THETA0_DEG))
        rec, shadow_bal, _ = shadow_energy_record(world, duration)
    return {"swing_energy_J": e_swing, "shadow_balance": float(np.max(np.abs(shadow_bal)) / e_swing),
            "balance": float(np.max(np.abs(rec.energy_balance_error())) / e_swing),
            "drift": float(np.max(np.abs(rec.energy - rec.energy[0])) / e_swing)}


def run_energy(out: Path, quick: bool, text: str) -> list[str]:
    duration = 10.0 if quick else ENERGY_S
    rows = {}
    lines = [f"Held still, friction off, from 10 deg, {duration:g} s (the energy check of `swingbullet validate`); "
             "each cell: reproduced (README).", "",
             "| model | swing energy | max \\|E' - E'0 - muscle work\\| | max \\|E - E0 - muscle work\\| | "
             "max \\|E - E0\\| |", "| --- | --- | --- | --- | --- |"]
    for label, model, over in ENERGY_ROWS:
        r = energy_row(model, over, duration)
        rows[label] = r
        ref = _readme_row(text, label)
        readme = [ref[i] if len(ref) > i else "-" for i in (1, 2, 3, 5)]
        lines.append(f"| {label} | {r['swing_energy_J']:.2f} J ({readme[0]}) | {100 * r['shadow_balance']:.3f} % "
                     f"({readme[1]}) | {100 * r['balance']:.3f} % ({readme[2]}) | {100 * r['drift']:.3f} % "
                     f"({readme[3]}) |")
    (out / "energy.json").write_text(json.dumps({"duration_s": duration, "rows": rows}, indent=2))
    return lines


def _readme_speed(text: str) -> dict[tuple[str, str], str]:
    """The README's speed table: (model label, muscles) -> its latest episode speed (sim s per CPU s)."""
    sec = text.split("## Speed", 1)[1] if "## Speed" in text else ""
    head, out = None, {}
    for line in sec.splitlines():
        if not line.startswith("|"):
            if head is not None and out:
                break
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if head is None:
            head = cells
            continue
        if cells[0].startswith("---"):
            continue
        col = next((i for i, h in enumerate(head) if h == "episode after"), None)
        col = col if col is not None else next((i for i, h in enumerate(head) if h == "episode"), None)
        if col is not None and len(cells) > col:
            out[(cells[0], cells[1])] = cells[col]
    return out


def _speed_label(bench_label: str) -> str:
    return bench_label.replace(" kind=rod", ", rod").replace(" kind=chain", ", chain").replace(" arms=true", ", arms")


def run_speed(out: Path, quick: bool, text: str) -> list[str]:
    if not BENCH.is_file():
        return [f"{BENCH} is not in this installation: run reproduce from a source checkout for this item"]
    seconds, repeat = ("0.5", "1") if quick else ("5", "3")
    cmd = [sys.executable, str(BENCH), "--seconds", seconds, "--repeat", repeat, "--json", str(out / "bench.json")]
    res = subprocess.run(cmd, capture_output=True, text=True)
    (out / "bench.txt").write_text(res.stdout + res.stderr)
    if res.returncode != 0:
        return [f"`python tools/bench.py --seconds {seconds} --repeat {repeat}` failed (exit code "
                f"{res.returncode}): {res.stderr.strip().splitlines()[-1:] or ''}"]
    doc = json.loads((out / "bench.json").read_text())
    ref = _readme_speed(text)
    lines = [f"`python tools/bench.py --seconds {seconds} --repeat {repeat}`: simulated s per CPU s (noisy on a "
             "shared machine: the ratios matter); README: its latest episode column.", "",
             "| model | muscles | Hz | raw | raw (BulletClient) | reads | episode | episode / raw | "
             "episode / raw (BulletClient) | ceiling | 10 s evaluations per CPU s | README episode |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, entry in doc["models"].items():
        for m, r in entry["muscles"].items():
            name = _speed_label(label)
            reads, ceiling = (f"{r['reads']:.1f}", f"{r['ceiling']:.2f}") if "reads" in r else ("-", "-")
            lines.append(f"| {name} | {m} | {r['physics_hz']:.0f} | {r['raw']:.1f} | {r['raw_client']:.1f} | {reads} | "
                         f"{r['episode']:.1f} | {r['episode_over_raw']:.2f} | {r['episode_over_raw_client']:.2f} | "
                         f"{ceiling} | {r['evaluations_per_s_10s']:.2f} | {ref.get((name, m), '-')} |")
    return lines


def run_ga_study(out: Path, quick: bool, text: str) -> list[str]:
    from .reproduce import _main
    d = out / "sweep"
    args = ["sweep", "--algo", "ga", "--model", "pendulum", *TABLE4_GRID, *(TABLE4_QUICK if quick else TABLE4_FULL),
            "--workers", "1", "--out", str(d)]
    if d.exists():  # reproduce's own directory from an earlier call: the sweep starts afresh
        import shutil
        shutil.rmtree(d)
    rc = _main(args)
    table = (d / "table.md").read_text() if (d / "table.md").is_file() else "(no table.md)"
    start = next((m.start() for m in re.finditer(r"(?m)^\| method \|.*here: average", text)), -1)
    readme = text[start:text.find("\n\n", start)] if start >= 0 else "(not found in the README)"
    return [f"`swingbullet {' '.join(args[:-2])} --out DIR` (exit code {rc}):", "",
            table, "The README's heavily reduced run of the grid (population 20, 5 generations, 2 seeds: the run "
                   "this item repeats; not the full-size Table 4 of population 200, 30 generations and 9 seeds, "
                   "whose `swingbullet sweep` command stands under that table and takes about 2 h on 2 cores), "
                   "beside the report's Table 4:", "", readme, "",
            f"![Figure 40]({(d / 'sweep.png').relative_to(out.parent)})"]
