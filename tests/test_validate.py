"""``swingbullet validate``: every check passes in quick mode, and the command's contract."""

from __future__ import annotations

import json

import pytest

from swingbullet.cli import main
from swingbullet.validation import CHECKS, run_check


# Rows that failed at the former defaults (issue 9) and pass since the defaults converge in the physics
# step (seated: 960 Hz; standing: a rod, with the heuristic's falling test working at any amplitude, at
# 600 Hz: at 300 Hz it failed from 10, 20 and 30 deg open loop, 20 deg closed loop). Each must be present
# and pass.
FORMERLY_FAILING = ("convergence.seated.5deg", "convergence.standing.20deg", "convergence.standing.20deg.open_loop",
                    "joint_stops.standing.target.held")
# Rows known to fail at the defaults (issue 9, measured and explained there and in the README). Each must
# still fail: when a change makes one pass, this list is out of date and the test says so. None today:
# the standing chain (not converged in the step, see swing.kind's help) is no longer a default.
KNOWN_FAILING: dict[str, str] = {}


@pytest.mark.parametrize("name", list(CHECKS))
def test_check_passes_quick(name):
    result = run_check(CHECKS[name], quick=True)
    assert result.rows, f"{name} returned no rows"
    for r in result.rows:
        if r.name in KNOWN_FAILING:
            assert not r.passed, f"{r.name} passes now: remove it from KNOWN_FAILING ({KNOWN_FAILING[r.name]})"
            continue
        assert r.passed, f"{r.name}: measured {r.measured:.6g}, reference {r.reference:.6g}, error {r.error:.3g} " \
                         f"({r.error_kind}) > tolerance {r.tolerance} [{r.unit}] -- {r.notes}"
    names = {r.name for r in result.rows}
    missing = [n for n in FORMERLY_FAILING if n.split(".")[0] == name and n not in names]
    assert not missing, f"{missing}: no longer rows of validate"


def test_cli_only_json_and_plots(tmp_path, capsys):
    out = tmp_path / "rows.json"
    plots = tmp_path / "plots"
    rc = main(["validate", "--quick", "--only", "period_10,pendulum_rest", "--json", str(out),
               "--plots", str(plots)])
    assert rc == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].split()[:3] == ["check", "measured", "reference"]
    assert [line.split()[0] for line in table[1:]] == ["period_10", "pendulum_rest"]
    data = json.loads(out.read_text())
    assert data["passed"] is True
    assert [r["name"] for r in data["rows"]] == ["period_10", "pendulum_rest"]
    assert {"measured", "reference", "error", "tolerance", "passed", "unit", "notes"} <= set(data["rows"][0])
    assert sorted(p.name for p in plots.glob("*.png")) == ["pendulum_rest.png", "period_10.png"]


def test_cli_unknown_check_exits_2(capsys):
    assert main(["validate", "--only", "period_10,no_such_check"]) == 2
    err = capsys.readouterr().err.strip()
    assert "no_such_check" in err and len(err.splitlines()) == 1


def test_cli_failing_row_exits_1(monkeypatch, capsys):
    from swingbullet import validation
    from swingbullet.validation.base import Check, CheckResult, row
    bad = Check("always_fails", "a row out of tolerance", lambda quick: CheckResult([row("always_fails", 2.0, 1.0,
                                                                                            0.1, "-")]))
    monkeypatch.setitem(validation.CHECKS, "always_fails", bad)
    assert main(["validate", "--only", "always_fails"]) == 1
    assert "FAIL" in capsys.readouterr().out


def test_cli_list(capsys):
    assert main(["validate", "--list"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert names == list(CHECKS)
