"""Bit-identical behaviour across refactorings: fixed-seed runs against stored numbers.

The numbers in ``REFERENCE`` were measured at commit 2551297 (main with the
implicit muscles, sim.muscles = bullet, humanoids at 240 Hz, before it merged the
rider registry) with ``PYTHONPATH=. python tests/test_reference.py``, which
prints them. (They were first measured at a346a89 and re-measured at e1552ea,
where f123c52 had summed the step work as t * (v_mean dt) instead of
(t v_mean) dt; the implicit muscles changed every run's physics. The torque-mode
run states sim.physics_hz = 960, the humanoids' former default, since torque mode
now refuses a coarser rate. The ga_seated and neat_standing stats and the replay were re-measured at
the effort preset's discounted form, issue 12.) Re-measured on branch i9 (issue 9) when the defaults changed
to converge in the physics step: the seated rider at 480 Hz (``swingbullet validate``'s convergence
row). Re-measured again on branch i9 when the standing rider's default became a rod at 300 Hz (the
convergence and joint_stops rows; the chain's closed hand loop does not converge in the step) and its
heuristic's falling test stopped needing |theta * theta_dot| > 0.01 rad^2/s (so it pumps from 5 deg);
the standing chain run was added back, on ``--swing chain``. The seated rows re-measured on branch
i12 (issue 12) when the seated muscles got their braking (eccentric) capacity, seated.eccentric_ratio = 1.2,
and on branch j9f (issue 9) when the seated rider's default rate became 960 Hz (the convergence row).
The standing rows re-measured on branch s9 (issue 9) when the standing rider's default became 25
constraint-solver iterations (the ``solver`` row of ``swingbullet validate``). On branch
s11 (issue 11) neat_pendulum.ini's representation became the report's inputs with a sign output: the
``neat_pendulum`` run states the former full / continuous one (its numbers unchanged), ``neat_pendulum_seed``
is the shipped config, measured at s11. The standing rows (standing_heuristic, standing_chain, neat_standing and
its replay) re-measured on branch s9c (issue 9) when the standing rider's default rate became 600 Hz (the
``convergence`` rows of ``swingbullet validate`` from 2-30 deg).
A change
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
    "standing_chain": ["--model", "standing", "--controller", "heuristic", "--duration", "2", "--swing", "chain"],
    "standing_rod_torque": ["--model", "standing", "--controller", "heuristic", "--duration", "1.5",
                            "--swing", "rod", "--param", "sim.control_mode=torque",
                            "--param", "sim.physics_hz=960"],
    "seated_heuristic": ["--model", "seated", "--controller", "heuristic", "--duration", "3"],
    "seated_arms": ["--model", "seated", "--controller", "heuristic", "--duration", "2",
                    "--param", "seated.arms=true"],
}

# name -> (shipped config, tiny_config keywords, evolve arguments)
EVOLUTIONS = {
    # neat_pendulum.ini's representation before it became seed inputs / sign output (the numbers measured then)
    "neat_pendulum": ("neat_pendulum.ini", {"generations": 2, "inputs": "full", "output": "continuous"}, []),
    "neat_pendulum_seed": ("neat_pendulum.ini", {"generations": 2}, []),  # the shipped one (issue 11)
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


# Measured on branch i9 after the default change (see the module docstring).
REFERENCE: dict = {'evolve': {'ga_pendulum': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude_sq_per_sqrt_pump,mean_amplitude_sq_per_sqrt_pump,best_theta_max_deg,best_theta_init_deg,best_pumps\n'
                                             '0,8,0.0,0.0,0.0,0,0.0,0.0,0.0,0.0,0.0,0.0,0,0.0,0.0,9.989650401936947,10.0,0.0\n'
                                             '1,16,0.0,0.0,0.0,0,0.0,0.0,0.0,0.0,0.0,0.0,0,0.0,0.0,9.989650401936947,10.0,0.0\n',
                              'ga_seated': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude,mean_amplitude,best_model_effort,mean_model_effort,best_metabolic,mean_metabolic,best_switches,mean_switches,best_effort_eq72,mean_effort_eq72,best_theta_max_deg,best_theta_init_deg,best_pumps,best_model_effort_J,best_metabolic_J,best_posture_switches,best_effort_J\n'
                                           '0,4,9.679940402408194,6.119218283086671,3.4897691595666473,3,0.4534161301984828,2.1908543717518194,4.797011734081824,7.171758299870001,8.493964848874848,9.205550180994855,0,9.800917346450577,6.4051353430957025,-0.008458065174988337,-0.01069092323098812,-0.1125188788673938,-0.22258497895967883,-0.0,-0.052641157818364266,0.0,0.0,3.1306416828584163,0.6755519972471248,0.0,349.5089772612288,1162.3922688553034,0.0,1249.7695131706107\n'
                                           '1,8,9.679940402408194,5.38136091968098,3.3127052121772915,3,0.44560353562143307,1.8259200594435638,3.896394845176759,5.699949870347146,7.184915944851367,8.681930619385463,0,9.800917346450577,5.523365021635421,-0.008458065174988337,-0.006635884658477515,-0.1125188788673938,-0.11672386935836038,-0.0,-0.018644347937602918,0.0,0.0,3.1306416828584163,0.6755519972471248,0.0,349.5089772612288,1162.3922688553034,0.0,1249.7695131706107\n',
                              'neat_pendulum': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude_sq_per_sqrt_pump,mean_amplitude_sq_per_sqrt_pump,best_theta_max_deg,best_theta_init_deg,best_pumps,species,species_sizes\n'
                                               '0,8,0.11380600296446365,0.014731436044505072,0.03747129594955266,6,-3.7870581543218225e-05,-3.140040261671509e-05,-2.4284482139324074e-05,0.0,0.0010337050654583198,0.03703617507262238,0,0.11380600296446365,0.014731436044505072,10.504458084359923,10.0,5.0,1,1:8\n'
                                               '1,16,0.5058286644039682,0.11917897588791711,0.15949480921034148,9,0.0,0.0,0.0031011151963749595,0.06501634569416512,0.1352619092445331,0.29148933898050944,0,0.5058286644039682,0.11917897588791711,11.196118520412723,10.0,8.0,1,1:8\n',
                              'neat_pendulum_seed': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude_sq_per_sqrt_pump,mean_amplitude_sq_per_sqrt_pump,best_theta_max_deg,best_theta_init_deg,best_pumps,species,species_sizes\n'
                                                    '0,8,0.0,-7.790349116194944e-06,2.061132638782365e-05,1,-6.232279292955955e-05,-1.8696837878867862e-05,0.0,0.0,0.0,0.0,0,0.0,-7.790349116194944e-06,9.989650401936947,10.0,0.0,1,1:8\n'
                                                    '1,16,0.0,0.0,0.0,8,0.0,0.0,0.0,0.0,0.0,0.0,0,0.0,0.0,9.989650401936947,10.0,0.0,1,1:8\n',
                              'neat_standing': 'generation,evaluations,best_fitness,mean_fitness,stdev_fitness,best_genome,min_fitness,p10_fitness,p25_fitness,median_fitness,p75_fitness,p90_fitness,failures,best_amplitude,mean_amplitude,best_model_effort,mean_model_effort,best_metabolic,mean_metabolic,best_switches,mean_switches,best_effort_eq72,mean_effort_eq72,best_theta_max_deg,best_theta_init_deg,best_pumps,best_model_effort_J,best_metabolic_J,best_posture_switches,best_effort_J,species,species_sizes\n'
                                               '0,4,23.084435716767622,22.32679082913556,0.8927150651166446,2,20.88121426425791,21.304350001771002,21.939053608040638,22.670756667758354,23.05849388885327,23.074058985601884,0,24.93945919052848,25.0606553806957,-0.21175277926236763,-0.25587307345679905,-1.5509329516314196,-2.261986576742876,-0.0923377428670705,-0.21600490136046666,0.0,0.0,4.993942249418637,5.0000000002087885,4.0,3669.1870117242456,6718.522257422489,2.0,8035.819010353551,1,1:4\n'},
                   'replay': {'final_energy_J': 963.1366938702779,
                              'fitness_replayed': 23.083360085762962,
                              'initial_energy_J': 1155.293426769199,
                              'max_amplitude_deg': 5.013239581994562,
                              'max_energy_balance_error_J': 41.16031658907036,
                              'model_effort_J': 3679.639850633487,
                              'negative_work_J': -1030.5660907909864,
                              'positive_work_J': 879.3207285684196,
                              'pump_phase': {'squat': {'angle_past_bottom_mean_deg': -4.6713229381399115,
                                                       'count': 1,
                                                       'phase_mean_deg': 139.27798131887153},
                                             'stand': {'angle_past_bottom_mean_deg': -4.968587166052561,
                                                       'count': 1,
                                                       'phase_mean_deg': 108.61579410557955}},
                              'pumps': 4,
                              'reference_max_deg': 6.353293010937679},
                   'simulate': {'pendulum_bangbang': {'final_energy_J': 1220.8161555793135,
                                                      'initial_energy_J': 1399.801977965579,
                                                      'max_amplitude_deg': 35.25022668216763,
                                                      'max_energy_balance_error_J': 490.95829372428307,
                                                      'negative_work_J': -6727.865718420652,
                                                      'positive_work_J': 7036.485221836495,
                                                      'pumps': 6},
                                'pendulum_flywheel': {'final_energy_J': 1435.014038305994,
                                                      'initial_energy_J': 1599.727876539335,
                                                      'max_amplitude_deg': 15.192102022553222,
                                                      'max_energy_balance_error_J': 255.22693891393072,
                                                      'negative_work_J': -3595.50989997732,
                                                      'positive_work_J': 3678.0433009746193,
                                                      'pumps': 3},
                                'seated_arms': {'final_energy_J': 673.3818958613028,
                                                'initial_energy_J': 607.185682984628,
                                                'max_amplitude_deg': 9.943641436078646,
                                                'max_energy_balance_error_J': 0.8663783232501316,
                                                'negative_work_J': -203.89667361621926,
                                                'positive_work_J': 270.7971183894305,
                                                'pumps': 1},
                                'seated_heuristic': {'final_energy_J': 549.5414161975917,
                                                     'initial_energy_J': 578.3317223959456,
                                                     'max_amplitude_deg': 10.965235469012821,
                                                     'max_energy_balance_error_J': 28.017851671542182,
                                                     'negative_work_J': -268.7433280887203,
                                                     'positive_work_J': 267.6476298115278,
                                                     'pumps': 3},
                                'standing_chain': {'final_energy_J': 1185.9562129695692,
                                                   'initial_energy_J': 1164.49201247562,
                                                   'max_amplitude_deg': 12.632665898945609,
                                                   'max_energy_balance_error_J': 26.39272704637748,
                                                   'negative_work_J': -1886.943541531707,
                                                   'positive_work_J': 1922.5851505970386,
                                                   'pumps': 4},
                                'standing_heuristic': {'final_energy_J': 1163.3964046887627,
                                                       'initial_energy_J': 1164.4920124294893,
                                                       'max_amplitude_deg': 10.51947886586313,
                                                       'max_energy_balance_error_J': 1.3883197731789778,
                                                       'negative_work_J': -1769.2582056524532,
                                                       'positive_work_J': 1769.285176916389,
                                                       'pumps': 4},
                                'standing_rod_torque': {'final_energy_J': 1010.8094877085113,
                                                        'initial_energy_J': 1164.4920124294893,
                                                        'max_amplitude_deg': 11.212824333783166,
                                                        'max_energy_balance_error_J': 2989.219311334031,
                                                        'negative_work_J': -1829.8823323833321,
                                                        'positive_work_J': 4663.592389577568,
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
