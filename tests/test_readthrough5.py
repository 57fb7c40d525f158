"""The lead's read-through leftovers (stop 13): an empty rider's phase plot says so, one ``--param`` parser and
one error line for the tools as for the command line."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tool(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _texts(ax) -> list[str]:
    return [t.get_text() for t in ax.texts]


def _swing(model: str = "seated"):
    """A synthetic recording: amplitude 5 deg + 1 deg/s, period 2 s, turning points at t = 0, 1, 2, ..."""
    from test_energy_budget import synthetic
    rec = synthetic()
    t = np.linspace(0, 10, 1001)
    rec.t, rec.theta = t, np.radians(5 + t) * np.cos(math.pi * t)
    rec.theta_dot = np.gradient(rec.theta, t)
    rec.meta = {"model": model}
    return rec


@pytest.mark.parametrize("model, kind", [("seated", "lean back"), ("standing", "stand"), ("pendulum", "stand")])
def test_phase_panels_of_a_rider_without_events_say_so(model, kind):
    """Both panels of pump_phase_amplitude.png carry "this rider: no <kind> events" when there is none (they
    showed only the published statements, so an empty rider looked like a drawing fault)."""
    from swingbullet.inspection.phase_amplitude import draw_cycle_phase, draw_phase_amplitude, phase_vs_amplitude
    from swingbullet.mpl import pyplot
    data = phase_vs_amplitude(_swing(model), [])
    assert data["kind"] == kind and data["event_count"] == 0 and data["points"] == []
    plt = pyplot()
    fig, (ax, ax2) = plt.subplots(1, 2)
    try:
        draw_phase_amplitude(ax, data, model)
        draw_cycle_phase(ax2, data, model)
        assert f"this rider: no {kind} events" in _texts(ax)
        assert f"this rider: no {kind} events" in _texts(ax2)
    finally:
        plt.close(fig)


def _lean_backs(rec) -> list:
    """One hip lean-back event per second of ``rec`` (at k + 0.4 s, k = 1..8), at the swing's state then."""
    from swingbullet.inspection.phase import PumpEvent
    events = []
    for k in range(1, 9):
        tk = k + 0.4
        th, thd = float(np.interp(tk, rec.t, rec.theta)), float(np.interp(tk, rec.t, rec.theta_dot))
        events.append(PumpEvent(tk, "lean back", "hip", th, thd, th * np.sign(thd), 0.0))
    return events


def test_phase_panels_name_events_that_could_not_be_placed_and_stay_quiet_with_points():
    """Events only before the first turning point have no amplitude: the panels say how many there were; a
    rider with points gets no such line."""
    from swingbullet.inspection.phase import PumpEvent
    from swingbullet.inspection.phase_amplitude import draw_cycle_phase, draw_phase_amplitude, phase_vs_amplitude
    from swingbullet.mpl import pyplot
    rec = _swing()
    early = [PumpEvent(0.0, "lean back", "hip", 0.0, 0.0, 0.0, 0.0)]  # at the first sample, before any turning point
    data = phase_vs_amplitude(rec, early)
    assert data["event_count"] == 1 and data["points"] == []
    full = phase_vs_amplitude(rec, _lean_backs(rec))
    assert len(full["points"]) == 8
    plt = pyplot()
    fig, axes = plt.subplots(2, 2)
    try:
        draw_phase_amplitude(axes[0, 0], data, "seated")
        draw_cycle_phase(axes[0, 1], data, "seated")
        draw_phase_amplitude(axes[1, 0], full, "seated")
        draw_cycle_phase(axes[1, 1], full, "seated")
        line = "this rider: 1 lean back event, none after a turning point (no amplitude to plot them against)"
        assert line in _texts(axes[0, 0]) and line in _texts(axes[0, 1])
        assert not any(t.startswith("this rider") for t in _texts(axes[1, 0]) + _texts(axes[1, 1]))
    finally:
        plt.close(fig)


def test_one_override_parser_for_the_command_line_and_the_tools():
    from swingbullet.errors import UserError
    from swingbullet.params import parse_overrides
    assert parse_overrides(["sim.duration=2", " swing.length = 2.2 ", "sim.duration=3"]) == \
        {"sim.duration": "3", "swing.length": "2.2"}
    with pytest.raises(UserError, match=r"--param 'sim\.duration' is not KEY=VALUE"):
        parse_overrides(["swing.length=2", "sim.duration"])


@pytest.mark.parametrize("name, argv", [
    ("seated_lean_timing", ["--theta0", "10", "--f", "0", "--duration", "1", "--param", "sim.duration"]),
    ("bangbang_until", ["--duration", "1", "--param", "sim.duration"]),
])
def test_a_tool_refuses_a_bad_param_as_the_command_line_does(name, argv, capsys):
    """The product's rule: one line naming the bad --param, exit code 2, nothing on stdout."""
    from swingbullet.cli import main
    assert _tool(name).main(argv) == 2
    err = capsys.readouterr()
    assert err.out == "" and err.err.count("\n") == 1
    assert err.err.startswith(f"{name}: error: --param 'sim.duration' is not KEY=VALUE")
    assert main(["simulate", "--model", "seated", "--out", "unused", "--param", "sim.duration"]) == 2
    assert capsys.readouterr().err.split(": error: ")[1] == err.err.split(": error: ")[1]


def test_a_tool_error_is_one_line_with_overlong_words_cut(capsys):
    """The tools report through the command line's reporter: a 100 KB --param is cut, as ``swingbullet`` cuts it."""
    assert _tool("bangbang_until").main(["--duration", "1", "--param", "x" * 100_000]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 400 and "(100002 characters)" in err


def test_the_shipped_rising_config_is_the_measured_uniform_cell():
    """neat_configs/ga_pendulum_rising.ini resolves to exactly the run config of the sweep cell whose numbers the
    README and the file give (ga_pendulum.ini, --grid GA.inputs=rising --set GA.crossover_method=uniform: 9 of 9
    seeds at 90 deg, median 10). Its config hash is the one of everything that decides a run but its length, so
    with deterministic runs the sweep's numbers are this file's; the average cell (8 of 9) is a different hash."""
    from swingbullet.evolution.documents import config_hash
    from swingbullet.evolution.run_config import load_run_config
    from swingbullet.sweep.grid import build
    ini = ROOT / "neat_configs"
    shipped = load_run_config(ini / "ga_pendulum_rising.ini")
    assert shipped.ga.crossover_method == "uniform" and shipped.ga.inputs == "rising"
    _, _, cells = build(ini / "ga_pendulum.ini", ["GA.inputs=rising"], ["GA.crossover_method=uniform"])
    (_, _, measured), = cells
    assert config_hash(shipped) == config_hash(measured)
    _, _, (( _, _, average),) = build(ini / "ga_pendulum.ini", ["GA.inputs=rising"], [])
    assert config_hash(shipped) != config_hash(average)
