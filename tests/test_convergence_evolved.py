"""The ``convergence_evolved`` check (issue 9): shipped evolved humanoid riders closed loop at the default rate vs 4x;
that it is measured on the genomes as evolved, and that it fails where the motion is not converged."""

from __future__ import annotations

from swingbullet.params import load_params
from swingbullet.validation import CHECKS, run_check
from swingbullet.validation.genome_checks import FIXTURES, genome_rows, load_fixture


def test_the_fixtures_are_evolved_riders_of_the_default_models():
    """Each shipped genome was evolved at its model's default parameters (no overrides, the default rate) and
    pumps: its recorded evolution gained amplitude."""
    for model in FIXTURES:
        doc = load_fixture(model)
        assert doc["model"] == model and doc["algo"] == "neat" and doc["param_overrides"] == {}
        assert doc["params"]["sim"]["physics_hz"] == load_params(model).sim.physics_hz
        info = doc["fitness"]["info"]
        assert info["theta_max_deg"] > info["theta_init_deg"] + 15.0


def test_the_full_check_passes_and_reproduces_the_evolved_fitness():
    """Full mode (each genome's 15 s episode): the checked 12 s rows pass at the defaults, the whole-episode rows are
    information, and at the default rate each genome's fitness is the one its evolution recorded, bit for bit."""
    rows = {r.name: r for r in run_check(CHECKS["convergence_evolved"], quick=False).rows}
    assert len(rows) == 3 * len(FIXTURES)
    for model in FIXTURES:
        name = f"convergence_evolved.{model}"
        assert rows[name].tolerance == 1.0 and rows[name].passed, rows[name].notes
        assert "12 s at" in rows[name].notes
        assert rows[f"{name}.episode"].tolerance is None and rows[f"{name}.fitness"].tolerance is None
        assert rows[f"{name}.fitness"].measured == load_fixture(model)["fitness"]["total"]
        assert "(exactly)" in rows[f"{name}.fitness"].notes


def test_standing_genome_at_300_hz_is_not_converged():
    """The check fails where the motion is not converged: the evolved standing rider at 300 Hz vs 1200 Hz over 12 s
    (measured 1.19 of the allowance; 600 vs 2400 Hz: 0.68)."""
    doc = load_fixture("standing")
    rows, _ = genome_rows("standing", doc, 12.0, 12.0, hz=300.0)
    assert rows[0].name == "convergence_evolved.standing"
    assert not rows[0].passed and rows[0].error > 1.1, rows[0].notes
