"""swingbullet reproduce --quick: every item is produced and report.md sets them beside the README."""

from __future__ import annotations

from swingbullet.cli import main
from swingbullet.reproduce import ITEMS, readme_reached, readme_text, readme_validation


def _row_cell(text: str, row_start: str, header: str) -> str:
    """The README table cell under ``header`` in the row starting ``row_start``, read independently."""
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith(row_start))
    head = max(i for i in range(k) if lines[i].startswith("| model |"))
    names = [c.strip() for c in lines[head].strip("|").split("|")]
    return [c.strip() for c in lines[k].strip("|").split("|")][names.index(header)]


def test_readme_numbers_are_found():
    text = readme_text()
    assert "period_10" in readme_validation(text)
    row = "| standing, chain | `heuristic`"
    reached = readme_reached(text, row)
    assert reached == _row_cell(text, row, "reached now") and "deg" in reached
    assert reached != _row_cell(text, row, "before")  # the column by its header, not the row's last cell
    assert readme_reached(text, row, column="no such column") == "-"
    assert readme_reached(text, "| no such row |") == "-"


def test_reproduce_quick_produces_every_item(tmp_path, capsys):
    out = tmp_path / "repro"
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    for item in ITEMS:
        assert f"## {item}" in report
    assert "| period_10 |" in report and "PASS" in report
    assert readme_reached(readme_text(), "| standing, chain | `heuristic`") in report  # the README's number beside
    for name in ("pendulum_history", "body_history"):  # the history-driven models get a recorded history
        assert f"### {name} (exit code 0, driven by" in report, name
    assert "(exit code 2" not in report
    for line in report.splitlines():  # every image the report shows exists
        if line.startswith("!["):
            assert (out / line.split("](")[1].rstrip(")")).stat().st_size > 1000, line
    assert report.count("![") > 20
    # the energy table: every row, with its swing energy beside the README's
    for label in ("pendulum + flywheel", "standing, 3-link 2.5 m chain", "seated with arms on the chain"):
        row = next(ln for ln in report.splitlines() if ln.startswith(f"| {label} |"))
        assert row.count(" J (") == 1 and row.count(" % (") == 3, row
    assert "| pendulum | 26.08 J (26.08 J) |" in report  # swing energy: quick or not, the same number
    # the speed table from tools/bench.py, every model and muscle model, the README's episode speed beside
    speed = [ln for ln in report.split("## speed", 1)[1].splitlines() if ln.startswith("| ") and " | bullet |" in ln]
    assert len(speed) == 5 and all(not ln.endswith("| - |") for ln in speed), speed
    # Table 4 from `swingbullet sweep` beside the README's, and Figure 40
    ga = report.split("## ga_study", 1)[1].split("\n## ", 1)[0]
    assert "| Both |" in ga and "here: average" in ga and "(exit code 0)" in ga
    assert (out / "ga_study" / "sweep" / "sweep.png").stat().st_size > 5000
    # --only adds to the report: the other items' sections stay
    before = report.split("## validation", 1)[1].split("\n## ", 1)[0]
    assert main(["reproduce", "--quick", "--only", "energy", "--out", str(out)]) == 0
    again = (out / "report.md").read_text()
    assert all(f"## {item}" in again for item in ITEMS)
    assert again.split("## validation", 1)[1].split("\n## ", 1)[0] == before
    assert main(["reproduce", "--only", "nonsense", "--out", str(tmp_path / "x")]) == 2
    assert "unknown item" in capsys.readouterr().err
