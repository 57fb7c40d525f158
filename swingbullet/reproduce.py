"""``swingbullet reproduce``: regenerate the README's tables and figures and set them beside the README's numbers.

Items (``--only``): ``validation`` (the validation table), ``energy`` (the energy table: swing
energy, balance and drift of each held rider), ``controllers`` (the built-in controllers' table),
``evolution`` (the default evolution run's result), ``ga_study`` (the README's heavily reduced run of
Table 4's grid, population 20 x 5 generations x 2 seeds, from ``swingbullet sweep``; not the full-size
Table 4), ``speed`` (the speed table, from ``tools/bench.py``) and ``models`` (every
scipy model's figures, from ``swingbullet model``). Each item runs the same command a user would, in-process, into
``OUT/<item>/``; ``OUT/report.md`` holds the numbers and images with the README's beside them.
``quick`` shortens every run (seconds instead of minutes): its numbers show that everything is
produced, not the README's values.
"""

from __future__ import annotations

import json
import logging
import re
from pathlib import Path
from typing import Any, Callable

from .rundir import write_atomic

log = logging.getLogger(__name__)

ITEMS = ("validation", "energy", "controllers", "evolution", "ga_study", "speed", "models")
README = Path(__file__).resolve().parents[1] / "README.md"

# (label, model, controller, extra args, README row text to find the reached amplitude in); every humanoid row
# names its swing kind, so the row runs the swing it claims whatever the model's default
CONTROLLERS = (
    ("pendulum / bangbang, 20 s", "pendulum", "bangbang", [], 20.0, "| pendulum | `bangbang`"),
    ("standing chain / heuristic, 30 s", "standing", "heuristic", ["--swing", "chain"], 30.0,
     "| standing, chain | `heuristic`"),
    ("standing rod / heuristic, 30 s", "standing", "heuristic", ["--swing", "rod"], 30.0,
     "| standing, rod (default) | `heuristic`"),
    ("seated chain / heuristic, 30 s", "seated", "heuristic", ["--swing", "chain"], 30.0, "| seated, chain |"),
)
QUICK_S = 3.0  # s: every simulated episode in quick mode


def _main(argv: list[str]) -> int:
    from .cli import main
    return main(argv)


def readme_text() -> str:
    return README.read_text() if README.is_file() else ""


def readme_validation(text: str) -> dict[str, str]:
    """The README's validation table: check name -> measured value (as printed)."""
    out = {}
    block = re.search(r"```\ncheck\s+measured.*?\n(.*?)```", text, flags=re.S)
    for line in (block.group(1).splitlines() if block else []):
        parts = line.split()
        if len(parts) >= 2:
            out[parts[0]] = parts[1]
    return out


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def readme_reached(text: str, row_start: str, column: str = "reached") -> str:
    """The cell under the header containing ``column`` in the README table row starting ``row_start``
    ("-" when there is no such row or column)."""
    lines = text.splitlines()
    k = next((i for i, ln in enumerate(lines) if ln.startswith(row_start)), None)
    if k is None:
        return "-"
    head = k
    while head > 0 and lines[head - 1].startswith("|"):  # up to the table's first line, its header
        head -= 1
    names, cells = _cells(lines[head]), _cells(lines[k])
    col = next((i for i, name in enumerate(names) if column in name), None)
    return cells[col] if col is not None and col < len(cells) else "-"


def run_validation(out: Path, quick: bool, text: str) -> list[str]:
    path = out / "validation.json"
    rc = _main(["validate", "--json", str(path), "--overwrite", "--plots", str(out / "plots")] + (["--quick"] if quick else []))
    rows = json.loads(path.read_text())["rows"]
    ref = readme_validation(text)
    lines = ["| check | measured | reference | pass | README measured |", "| --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['name']} | {r['measured']:.6g} | {r['reference']:.6g} | "
                     f"{'PASS' if r['passed'] else 'FAIL'} | {ref.get(r['name'], '-')} |")
    images = sorted((out / "plots").glob("*.png"))
    return [f"exit code {rc} (`swingbullet validate{' --quick' if quick else ''}`)", "", *lines, ""] + \
        [f"![{p.stem}]({p.relative_to(out.parent)})" for p in images[:12]]


def run_controllers(out: Path, quick: bool, text: str) -> list[str]:
    lines = ["| run | max amplitude, deg | README |", "| --- | --- | --- |"]
    for label, model, ctrl, extra, dur, row in CONTROLLERS:
        d = out / controller_dir(model, ctrl, extra)
        dur = QUICK_S if quick else dur
        _main(["simulate", "--model", model, "--controller", ctrl, "--duration", str(dur), "--out", str(d),
               "--overwrite", *extra])
        summ = json.loads((d / "summary.json").read_text())
        lines.append(f"| {label if not quick else label.rsplit(',', 1)[0] + f', {dur:g} s'} | "
                     f"{summ['max_amplitude_deg']:.2f} | {readme_reached(text, row)} |")
    return lines + ["", f"![standing angle]({(out / controller_dir(*CONTROLLERS[1][1:4])).relative_to(out.parent)}"
                        "/angle.png)"]


def controller_dir(model: str, ctrl: str, extra: list[str]) -> str:
    """The directory (under the item's) of one controllers row: model-controller[-swing kind]."""
    return f"{model}-{ctrl}{'-' + extra[-1] if extra else ''}"


def run_evolution(out: Path, quick: bool, text: str) -> list[str]:
    from . import api
    run = api.evolve(out / "run", generations=2 if quick else None, population=30 if quick else None,
                     episode=QUICK_S if quick else None, workers=1 if quick else None)
    found = re.search(r"eq\. 71 = ([0-9.]+)", text)
    return [f"best fitness {run.best_fitness:.6g} (eq71) in generation {run.best.get('generation')}; "
            f"README: {found.group(1) if found else '-'}", "",
            f"![fitness]({(out / 'run' / 'fitness.png').relative_to(out.parent)})"]


# models driven by a recorded history: (the model whose trajectory.csv drives it, its extra arguments)
HISTORY_SOURCES = {"pendulum_history": ("pendulum_sine", ["--param", "length_column=length_m"]),
                   "body_history": ("barbell", [])}


def run_models(out: Path, quick: bool, text: str) -> list[str]:
    from .theory import MODELS
    lines = []
    for name in MODELS:
        d = out / name
        extra, note = [], ""
        if name in HISTORY_SOURCES:
            source, args = HISTORY_SOURCES[name]
            extra = ["--param", f"history={out / source / 'trajectory.csv'}", *args]
            note = f", driven by {source}'s recorded history"
        rc = _main(["model", name, "--out", str(d), "--overwrite", *extra])
        pngs = sorted(d.glob("*.png"))
        lines.append(f"### {name} (exit code {rc}{note})")
        lines += [f"![{name} {p.stem}]({p.relative_to(out.parent)})" for p in pngs] + [""]
    return lines


def _items() -> dict[str, Callable[[Path, bool, str], list[str]]]:
    from .reproduce_items import run_energy, run_ga_study, run_speed
    return {"validation": run_validation, "energy": run_energy, "controllers": run_controllers,
            "evolution": run_evolution, "ga_study": run_ga_study, "speed": run_speed, "models": run_models}


QUICK_MARK = " (--quick: shortened runs, not the README's numbers)"
_SECTION = re.compile(r"(?m)^## (\w+)(.*)$")


def earlier_sections(report: Path) -> dict[str, str]:
    """{item: its heading's remainder and body} of an earlier ``report.md`` ({} when there is none)."""
    text = report.read_text() if report.is_file() else ""
    marks = [m for m in _SECTION.finditer(text) if m.group(1) in ITEMS]
    return {m.group(1): text[m.end(1):(marks[i + 1].start() if i + 1 < len(marks) else len(text))].rstrip() + "\n"
            for i, m in enumerate(marks)}


def reproduce(out: Path, only: list[str] | None = None, quick: bool = False) -> dict[str, Any]:
    """Run the items into ``out`` and write ``out/report.md``; returns {item: report lines}.

    Items of an earlier report in ``out`` that this call does not run are kept (``--only``
    adds to a report instead of replacing it); each section says whether it was a quick run.
    """
    text = readme_text()
    out.mkdir(parents=True, exist_ok=True)
    sections: dict[str, list[str]] = {}
    for item in only or ITEMS:
        log.info("reproduce: %s%s", item, " (quick)" if quick else "")
        d = out / item
        d.mkdir(parents=True, exist_ok=True)
        sections[item] = _items()[item](d, quick, text)
    kept = earlier_sections(out / "report.md")
    md = ["# swingbullet reproduce", ""]
    for item in ITEMS:
        if item in sections:
            md += [f"## {item}{QUICK_MARK if quick else ''}", "", *sections[item], ""]
        elif item in kept:
            md += [f"## {item}{kept[item]}"]
    write_atomic(out / "report.md", "\n".join(md) + "\n")
    return sections
