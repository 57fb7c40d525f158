"""Stop 18's leftovers: the people band of pump_phase_amplitude.png spans the panel's whole amplitude axis,
the phase scan counts only the cycles in each amplitude bin, one owner of the text an override records."""

from __future__ import annotations

import math

import numpy as np
import pytest

from test_readthrough5 import _lean_backs, _swing


def _seated_data():
    """phase_vs_amplitude of a synthetic seated swing (5 -> 15 deg) with one lean-back per cycle, and a body
    phase of four cycles up to 22 deg."""
    from swingbullet.inspection.phase_amplitude import phase_vs_amplitude
    rec = _swing()
    data = phase_vs_amplitude(rec, _lean_backs(rec))
    data["body_phase"] = {"harmonic": 1, "posture_words": "leaned back", "cycles": [
        {"amplitude_deg": a, "centre_phase_deg": -5.0 - a, "halfway_phase_deg": -60.0 - a, "fitted": True}
        for a in (7.0, 12.0, 17.0, 22.0)]}
    return data


def _people(ax):
    """(x extent, the band's lowest y at each end) of the panel's people band, and the people arrow's two ends."""
    from swingbullet.inspection.phase_amplitude import PEOPLE_LABEL
    bands = [c for c in ax.collections if c.get_label() == PEOPLE_LABEL]
    assert len(bands) == 1, [c.get_label() for c in ax.collections]
    v = np.concatenate([p.vertices for p in bands[0].get_paths()])
    arrows = [t for t in ax.texts if getattr(t, "arrow_patch", None) is not None]
    assert len(arrows) == 1
    (x0, y0), (x1, y1) = arrows[0].xyann, arrows[0].xy
    return v, (x0, y0, x1, y1)


@pytest.mark.parametrize("panel", ["draw_phase_amplitude", "draw_cycle_phase", "draw_body_phase"])
def test_the_people_band_and_arrow_span_the_whole_amplitude_axis(panel):
    """Hirata et al.'s people are drawn over every amplitude the panel shows (the arrow ran from 10 to 80 % of
    the axis, so it read as a statement about those amplitudes only): a band from the bottom (0) down to the
    backward extreme (-A in angle past the bottom, -90 deg in cycle phase) over the whole x range, and the
    arrow from within 2 % of its left end to within 2 % of its right end, pointing down."""
    from swingbullet.inspection import phase_amplitude as pa
    from swingbullet.mpl import pyplot
    plt = pyplot()
    fig, ax = plt.subplots()
    try:
        getattr(pa, panel)(ax, _seated_data(), "seated")
        lo, top = ax.get_xlim()
        v, (x0, y0, x1, y1) = _people(ax)
        assert lo == 0.0 and v[:, 0].min() == pytest.approx(0.0) and v[:, 0].max() == pytest.approx(top)
        assert v[:, 1].max() == pytest.approx(0.0)
        right = v[np.isclose(v[:, 0], top), 1].min()
        assert right == pytest.approx(-top if panel == "draw_phase_amplitude" else -90.0)
        assert x0 <= 0.02 * top + 1e-9 and x1 >= 0.98 * top - 1e-9
        assert right < y1 < y0 <= 0.0
    finally:
        plt.close(fig)


@pytest.mark.parametrize("panel", ["draw_phase_amplitude", "draw_cycle_phase", "draw_body_phase"])
def test_the_standing_panels_have_no_people_band(panel):
    """The standing rider's reference is the exact-map optimum (a level line), not people's trend."""
    from swingbullet.inspection import phase_amplitude as pa
    from swingbullet.mpl import pyplot
    data = _seated_data()
    data["kind"] = "stand"
    plt = pyplot()
    fig, ax = plt.subplots()
    try:
        getattr(pa, panel)(ax, data, "standing")
        assert not [c for c in ax.collections if c.get_label() == pa.PEOPLE_LABEL]
        assert not [t for t in ax.texts if getattr(t, "arrow_patch", None) is not None]
    finally:
        plt.close(fig)


def test_one_owner_turns_an_override_value_into_its_text():
    """params.override_text is the one conversion of a Python override value to the command line's text: the
    API's params= (recorded in run.json) and a resume's comparison with the run's overrides both call it (the
    resume check kept its own copy); no other module of the package converts a bool to text on its own."""
    from pathlib import Path

    from swingbullet import api, params
    from swingbullet.evolution import resume_check
    values = {"rider.arms": True, "rider.x": False, "swing.length": 2.2, "sim.physics_hz": np.int64(960),
              "sim.theta0_deg": np.float64(0.1), "swing.kind": "chain", "sim.duration": 1e-20}
    texts = api._overrides(values)
    assert texts == {"rider.arms": "true", "rider.x": "false", "swing.length": "2.2", "sim.physics_hz": "960",
                     "sim.theta0_deg": "0.1", "swing.kind": "chain", "sim.duration": "1e-20"}
    assert texts == {k: params.override_text(v) for k, v in values.items()}
    assert not hasattr(resume_check, "_text") and resume_check.override_text is params.override_text
    pkg = Path(params.__file__).parent
    copies = [str(p.relative_to(pkg)) for p in sorted(pkg.rglob("*.py"))
              if "lower() if isinstance(" in p.read_text(encoding="utf-8")]
    assert copies == ["params.py"], copies


def _scan_tool():
    import importlib.util
    from pathlib import Path
    spec = importlib.util.spec_from_file_location(
        "seated_phase_scan", Path(__file__).resolve().parents[1] / "tools" / "seated_phase_scan.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool


def _cycles(*rows):
    return [{"t_s": float(k), "amplitude_deg": a, "centre_phase_deg": c, "halfway_phase_deg": c - 90.0, "gain_J": g}
            for k, (a, c, g) in enumerate(rows)]


def test_the_phase_scan_compares_every_knob_in_the_best_knobs_amplitude_bin():
    """A start angle's knobs are compared over the cycles in one amplitude bin (the best knob's counted
    amplitudes, BIN_TOL wider each side): a knob whose cycles all lie far below it is left out, and one that
    crossed into it from below counts only its cycles inside (the old scan averaged both in, at their own
    smaller amplitudes)."""
    tool = _scan_tool()
    assert tool.BIN_TOL == 0.1
    runs = [_cycles((9.5, 20.0, 20.0), (15.0, 20.0, 20.0)),          # inside: 9.5 >= 0.9 * 10
            _cycles((10.0, 0.0, 50.0), (12.0, 0.0, 50.0), (14.0, 0.0, 50.0)),  # the best knob: bin 9-15.4 deg
            _cycles((5.0, -20.0, 0.0), (11.0, -20.0, 30.0), (13.0, -20.0, 30.0)),  # 5 deg is far below it
            _cycles((3.0, -40.0, 5.0), (4.0, -40.0, 5.0))]             # never reaches it
    b = tool.scan_row(runs)
    assert b["bin_deg"] == pytest.approx((9.0, 15.4)) and b["knobs"] == 3
    assert b["amplitude_deg"] == pytest.approx(12.0) and b["gain_J_per_cycle"] == 50.0
    # the parabola through 20, 50, 30 J at centres +20, 0, -20: its top 0.1 knob toward -20
    assert b["centre_phase_deg"] == pytest.approx(-2.0)
    assert b["half_window_deg"] == (-20.0, 0.0)  # the third knob gains 30 J in the bin (>= 25), 20 over all cycles
    assert tool.scan_row(runs[:2]) is None  # fewer than 3 knobs


def test_the_phase_scan_counts_the_fitted_whole_cycles_of_a_run():
    """counted_cycles: the cycles body_phase fits (not the first), each whole, the last one too (the old scan
    dropped it), their gains summing to the swing energy gained from the first counted cycle's start to the
    last backward extreme."""
    from swingbullet.inspection.body_phase import backward_extremes, body_phase_per_cycle
    tool = _scan_tool()
    from seated_smooth_pump import SmoothPump  # tools/ is on sys.path once the tool is loaded
    from swingbullet.episode import run_episode
    from swingbullet.params import load_params
    from swingbullet.world import SwingWorld
    with SwingWorld(load_params("seated", overrides={"sim.theta0_deg": "10"})) as world:
        world.reset(math.radians(10.0))
        rec = run_episode(world, SmoothPump(world, 4.0, 270.0), 12.0)
    counted = tool.counted_cycles(rec)
    cycles = body_phase_per_cycle(rec)["cycles"]
    assert len(cycles) >= 3 and not cycles[0]["fitted"]
    assert [c["t_s"] for c in counted] == [c["t_s"] for c in cycles if c["fitted"]]
    assert counted[-1]["t_s"] == cycles[-1]["t_s"]
    ext = backward_extremes(rec)
    e0, e1 = np.interp([counted[0]["t_s"], ext[-1]], rec.t, rec.energy)
    assert sum(c["gain_J"] for c in counted) == pytest.approx(e1 - e0, rel=1e-9)
