"""Bit-identical behaviour across refactorings: fixed-seed runs against stored numbers.

The numbers in ``REFERENCE`` were measured at commit e1552ea (the code before
the rider registry: riders/, SwingWorld reduced to physics) with
``PYTHONPATH=. python tests/test_reference.py``, which prints them. (They were
first measured at a346a89; f123c52 summed the step work as t * (v_mean dt)
instead of (t v_mean) dt, which moved some work and energy-balance numbers in
their last digit and nothing else.) A change
that is meant to change the physics, the controllers or evolution (not a
refactoring) re-measures them the same way and says so in its commit.
"""

from __future__ import annotations

import csv
import io
import json
import sys
from pathlib import Path

import pytest

if __package__ in (None, ""):  # run as a script: find the helpers beside this file
    sys.path.insert(0, str(Path(__file__).resolve().parent))

from evolution_helpers import tiny_config  # noqa: E402

from swingbullet.cli import main  # noqa: E402

_SUMMARY_KEYS = ("max_amplitude_deg", "pumps", "initial_energy_J", "final_energy_J", "positive_work_J",
                 "negative_work_J", "max_energy_balance_error_J")

# name -> simulate arguments (short episodes of every model variant and both control modes)
SIMULATIONS = {
    "pendulum_bangbang": ["--model", "pendulum", "--controller", "bangbang", "--duration", "6"],
    "pendulum_flywheel": ["--model", "pendulum", "--controller", "heuristic", "--duration", "3",
                          "--param", "pendulum.flywheel=true"],
    "standing_heuristic": ["--model", "standing", "--controller", "heuristic", "--duration", "2"],
    "standing_rod_torque": ["--model", "standing", "--controller", "heuristic", "--duration", "1.5",
                            "--swing", "rod", "--param", "sim.control_mode=torque"],
    "seated_heuristic": ["--model", "seated", "--controller", "heuristic", "--duration", "3"],
    "seated_arms": ["--model", "seated", "--controller", "heuristic", "--duration", "2",
                    "--param", "seated.arms=true"],
}

# name -> (shipped config, tiny_config keywords, evolve arguments)
EVOLUTIONS = {
    "neat_pendulum": ("neat_pendulum.ini", {"generations": 2}, []),
    "ga_pendulum": ("ga_pendulum.ini", {"generations": 2}, []),
    "neat_standing": ("neat_standing.ini", {"generations": 1, "pop": 4, "episode": 1.0}, []),
    "ga_seated": ("ga_seated.ini", {"generations": 2, "pop": 4, "episode": 1.5}, []),
}
REPLAYED = "neat_standing"  # the run whose best genome is replayed (pump phase, effort)


def simulate_summary(name: str, tmp: Path) -> dict:
    out = tmp / f"sim_{name}"
    assert main(["simulate", *SIMULATIONS[name], "--out", str(out)]) == 0
    doc = json.loads((out / "summary.json").read_text())
    return {k: doc[k] for k in _SUMMARY_KEYS}


def evolve_run(name: str, tmp: Path) -> tuple[str, Path]:
    cfg_name, kw, extra = EVOLUTIONS[name]
    cfg = tiny_config(tmp, cfg_name, **kw)
    out = tmp / f"evo_{name}"
    assert main(["evolve", "--config", str(cfg), "--seed", "3", "--workers", "1", "--out", str(out), *extra]) == 0
    return (out / "stats.csv").read_text(), out


def replay_summary(run_dir: Path, tmp: Path) -> dict:
    out = tmp / "replay"
    assert main(["replay", str(run_dir), "--duration", "3", "--out", str(out)]) == 0
    doc = json.loads((out / "summary.json").read_text())
    got = {k: doc[k] for k in _SUMMARY_KEYS}
    got["pump_phase"] = {kind: {k: st[k] for k in ("count", "angle_past_bottom_mean_deg", "phase_mean_deg")}
                         for kind, st in doc["pump_phase"].items()}
    got["reference_max_deg"] = doc["amplitude"]["reference_max_deg"]
    got["model_effort_J"] = doc["effort"]["model_effort_J"]
    got["fitness_replayed"] = doc["fitness_replayed"]["total"]
    return got


# Measured at e1552ea (see the module docstring).
REFERENCE: dict = {'evolve': {'ga_pendulum': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude_sq_per_sqrt_pump,mean_amplitude_sq_per_sqrt_pump,best_theta_max_deg,best_theta_init_deg,best_pumps\n'
                           '0,8,0.0,-1.0432420992022147e-06,2.760159151722035e-06,0,-8.345936793617717e-06,-2.5037810380853145e-06,0.0,0.0,0.0,0.0,0,0.0,-1.0432420992022147e-06,9.989610879284847,10.0,0.0\n'
                           '1,16,0.0,0.0,0.0,0,0.0,0.0,0.0,0.0,0.0,0.0,0,0.0,0.0,9.989610879284847,10.0,0.0\n',
            'ga_seated': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude,mean_amplitude,best_model_effort,mean_model_effort,best_metabolic,mean_metabolic,best_switches,mean_switches,best_effort_eq72,mean_effort_eq72,best_theta_max_deg,best_theta_init_deg,best_pumps,best_model_effort_J,best_metabolic_J,best_posture_switches\n'
                         '0,4,6.877139077997273,-5.559913124569547,11.242291847808763,3,-23.83069870556583,-17.51597666244365,-8.043893597760379,-2.6430464353548153,-0.15906596216398405,4.0626570619327715,0,11.735933135946063,8.56108839336258,-4.858794057948789,-14.121001517932125,-0.0,0.0,-0.0,0.0,0.0,0.0,3.4257748227147187,0.6755519972470986,0.0,485.87940579487895,2077.2026266849234,0.0\n'
                         '1,8,6.877139077997273,3.402572244607045,3.9681193810171655,3,-3.345113784207051,-0.8622551143948516,2.862032890323446,5.039131842318978,5.579671196602577,6.358151925439395,0,11.735933135946063,7.990227009017555,-4.858794057948789,-4.58765476441051,-0.0,0.0,-0.0,0.0,0.0,0.0,3.4257748227147187,0.6755519972470986,0.0,485.87940579487895,2077.2026266849234,0.0\n',
            'neat_pendulum': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude_sq_per_sqrt_pump,mean_amplitude_sq_per_sqrt_pump,best_theta_max_deg,best_theta_init_deg,best_pumps,species,species_sizes\n'
                             '0,8,0.0,-1.173436841411567e-05,1.205748202325158e-05,1,-2.8201340379971204e-05,-2.6987347486510368e-05,-2.157278547039181e-05,-9.632591546921109e-06,0.0,0.0,0,0.0,-1.173436841411567e-05,9.989610281821744,10.0,0.0,1,1:8\n'
                             '1,16,0.0,-1.5124821381038898e-05,3.533880337935429e-05,8,-0.00010793557369511889,-4.152477025577027e-05,-3.2657493382980747e-06,0.0,0.0,0.0,0,0.0,-1.5124821381038898e-05,9.989610281821744,10.0,0.0,1,1:8\n',
            'neat_standing': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude,mean_amplitude,best_model_effort,mean_model_effort,best_metabolic,mean_metabolic,best_switches,mean_switches,best_effort_eq72,mean_effort_eq72,best_theta_max_deg,best_theta_init_deg,best_pumps,best_model_effort_J,best_metabolic_J,best_posture_switches,species,species_sizes\n'
                             '0,4,-34.863250750577436,-58.626681291817924,19.47779012824417,1,-88.88533604289825,-79.68612243103428,-65.88730201323834,-55.37906918689801,-48.118448465477584,-40.165329836537495,0,24.887004458358074,24.894130932014797,-59.750255208935506,-83.52081222383272,-0.0,0.0,-0.0,0.0,0.0,0.0,4.988687648907082,5.000000000208888,4.0,5975.0255208935505,13396.932364944785,0.0,1,1:4\n'},
 'replay': {'final_energy_J': 1075.8143087726637,
            'fitness_replayed': 9.694613197529975,
            'initial_energy_J': 1155.2934268149447,
            'max_amplitude_deg': 11.394448002987945,
            'max_energy_balance_error_J': 68.33732718028921,
            'model_effort_J': 11706.363633782812,
            'negative_work_J': -4972.193399803142,
            'positive_work_J': 4961.05160894115,
            'pump_phase': {'squat': {'angle_past_bottom_mean_deg': 1.5435982617329251,
                                     'count': 12,
                                     'phase_mean_deg': 76.31524565295815},
                           'stand': {'angle_past_bottom_mean_deg': 3.0012522879682124,
                                     'count': 12,
                                     'phase_mean_deg': 64.70143859592791}},
            'pumps': 22,
            'reference_max_deg': 7.415159102446768},
 'simulate': {'pendulum_bangbang': {'final_energy_J': 1257.0990793572275,
                                    'initial_energy_J': 1399.801977965579,
                                    'max_amplitude_deg': 40.84994604912765,
                                    'max_energy_balance_error_J': 3954.9774625465866,
                                    'negative_work_J': -10161.25741304614,
                                    'positive_work_J': 13930.015056959055,
                                    'pumps': 6},
              'pendulum_flywheel': {'final_energy_J': 3096.024878181928,
                                    'initial_energy_J': 1599.727876539335,
                                    'max_amplitude_deg': 15.859561553221814,
                                    'max_energy_balance_error_J': 2103.168850470956,
                                    'negative_work_J': -5066.151659369785,
                                    'positive_work_J': 8616.432647115907,
                                    'pumps': 3},
              'seated_arms': {'final_energy_J': 675.2768021376078,
                              'initial_energy_J': 607.185682984628,
                              'max_amplitude_deg': 9.943641436078735,
                              'max_energy_balance_error_J': 1.1572072258132948,
                              'negative_work_J': -231.7465516440027,
                              'positive_work_J': 300.74014684006755,
                              'pumps': 1},
              'seated_heuristic': {'final_energy_J': 511.3106047137679,
                                   'initial_energy_J': 578.3317223959456,
                                   'max_amplitude_deg': 10.948752615078458,
                                   'max_energy_balance_error_J': 55.831901399156706,
                                   'negative_work_J': -458.4841647883079,
                                   'positive_work_J': 447.05933509954394,
                                   'pumps': 4},
              'standing_heuristic': {'final_energy_J': 1326.4049636810132,
                                     'initial_energy_J': 1164.49201247562,
                                     'max_amplitude_deg': 10.872640938820416,
                                     'max_energy_balance_error_J': 70.88470053143129,
                                     'negative_work_J': -2331.719678455672,
                                     'positive_work_J': 2554.730195038851,
                                     'pumps': 4},
              'standing_rod_torque': {'final_energy_J': 1196.2538625436086,
                                      'initial_energy_J': 1164.4920124294893,
                                      'max_amplitude_deg': 14.724202604215492,
                                      'max_energy_balance_error_J': 2093.319355911338,
                                      'negative_work_J': -2132.8520570007627,
                                      'positive_work_J': 4244.958334229935,
                                      'pumps': 3}}}


@pytest.mark.parametrize("name", sorted(SIMULATIONS))
def test_simulate_matches_reference(name, tmp_path):
    assert simulate_summary(name, tmp_path) == REFERENCE["simulate"][name]


@pytest.mark.parametrize("name", sorted(EVOLUTIONS))
def test_evolve_matches_reference(name, tmp_path):
    stats, out = evolve_run(name, tmp_path)
    assert same_columns(stats, REFERENCE["evolve"][name])
    if name == REPLAYED:
        assert replay_summary(out, tmp_path) == REFERENCE["replay"]


def same_columns(stats: str, reference: str) -> bool:
    """Every column of the reference stats.csv, row by row, as text (later columns may be added)."""
    got, ref = (list(csv.DictReader(io.StringIO(text))) for text in (stats, reference))
    return len(got) == len(ref) and all({k: g.get(k) for k in r} == r for g, r in zip(got, ref))


def measure(tmp: Path) -> dict:
    ref: dict = {"simulate": {}, "evolve": {}}
    for name in sorted(SIMULATIONS):
        ref["simulate"][name] = simulate_summary(name, tmp)
    for name in sorted(EVOLUTIONS):
        ref["evolve"][name], out = evolve_run(name, tmp)
        if name == REPLAYED:
            ref["replay"] = replay_summary(out, tmp)
    return ref


if __name__ == "__main__":
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        print(repr(measure(Path(d))))
