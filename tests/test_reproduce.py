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
    assert main(["reproduce", "--only", "nonsense", "--out", str(tmp_path / "x")]) == 2
    assert "unknown item" in capsys.readouterr().err
