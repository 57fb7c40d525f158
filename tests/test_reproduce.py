"""swingbullet reproduce --quick: every item is produced and report.md sets them beside the README."""

from __future__ import annotations

from swingbullet.cli import main
from swingbullet.reproduce import ITEMS, readme_reached, readme_text, readme_validation


def test_readme_numbers_are_found():
    text = readme_text()
    assert "period_10" in readme_validation(text)
    assert "142.8 deg" in readme_reached(text, "| standing, chain | `heuristic`")


def test_reproduce_quick_produces_every_item(tmp_path, capsys):
    out = tmp_path / "repro"
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    for item in ITEMS:
        assert f"## {item}" in report
    assert "| period_10 |" in report and "PASS" in report
    assert "142.8 deg in 30 s" in report  # the README's number beside the reproduced one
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
    assert main(["reproduce", "--only", "nonsense", "--out", str(tmp_path / "x")]) == 2
    assert "unknown item" in capsys.readouterr().err
