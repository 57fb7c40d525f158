"""Bad input the API reached with command-line wording or not at all: ``sb.evolve(resume=True, ...)`` with a
setting that differs from the run's (the command line refuses ``--resume --seed 9``; the API ignored seed=9
and resumed), and a config file's ``[swingbullet] params`` entry that is not KEY=VALUE (both said
``--param '...'``, a flag the user never typed). Each refusal names the keyword (or the file and entry),
writes nothing and leaves the run's files as they were (bytes and modification times); what a resume may
change (generations, workers) still continues the run. Each refusal checked here fails on the code before
the fix. Runs: one tiny NEAT pendulum run of one generation (8 genomes x 3 s), extended by one generation
each way in the test of what may change."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

import swingbullet as sb
from swingbullet.cli import main

from swingbullet.errors import UserError

from evolution_helpers import TINY_POP, tiny_config, tiny_neat_run
from hardening_helpers import one_line_failure

SEED = 3  # the run's seed (tiny_neat_run's default), so that the default seed 1 differs from it


def api_error(call) -> str:
    """The message of the UserError ``call()`` raises, checked to name no command-line option."""
    with pytest.raises(UserError) as exc:
        call()
    said = str(exc.value)
    assert "--" not in said, said
    return said


def files(path: Path) -> dict[str, tuple[bytes, int]]:
    """Every file under ``path`` with its bytes and modification time (ns); directories with their mtime."""
    return {str(p.relative_to(path)): (p.read_bytes() if p.is_file() else b"<dir>", p.stat().st_mtime_ns)
            for p in sorted(path.rglob("*"))} | {".": (b"<dir>", path.stat().st_mtime_ns)}


@pytest.fixture(scope="module")
def base(tmp_path_factory) -> Path:
    """A directory holding the finished run ``run`` (1 generation, seed 3) and its config ``tiny_neat_pendulum.ini``."""
    base = tmp_path_factory.mktemp("resume")
    tiny_neat_run(base, 1, seed=SEED)
    return base


@pytest.fixture
def run(base, monkeypatch) -> Path:
    """The run, read-only (the tests check it is left as it was), from its base directory as cwd."""
    monkeypatch.chdir(base)
    return Path("run")


def test_a_differing_seed_is_refused_in_the_api_words_as_on_the_command_line(run, capsys):
    before = files(run)
    said = api_error(lambda: sb.evolve(out=str(run), resume=True, seed=9, workers=1))
    assert said == ("resume=True: seed=9 differs from the run's seed 3 (run/run.json): drop seed= to continue it, "
                    "or pass another out= for a new run")
    line = one_line_failure(capsys, ["evolve", "--out", str(run), "--resume", "--seed", "9"])
    assert line == ("swingbullet: error: --resume continues run as it was started; these differ from it: --seed 9 "
                    "(the run's: 3). Drop them (only --generations, --workers, --cluster may change)")
    assert files(run) == before


# keyword arguments of sb.evolve that differ from the run's: (kwargs, what the message says of each)
CONFLICTS = {
    "algo": ({"algo": "ga"}, "algo='ga' differs from the run's algo 'neat'"),
    "model": ({"model": "seated"}, "model='seated' differs from the run's model 'pendulum'"),
    "network": ({"network": "recurrent"}, "network='recurrent' differs from the run's network 'feedforward'"),
    "fitness": ({"fitness": "eq70"}, "fitness='eq70' differs from the run's fitness 'eq71'"),
    "swing": ({"swing": "chain"}, "swing='chain' differs from the run's swing (not set)"),
    "episode": ({"episode": 5.0}, "episode=5.0 differs from the run's episode 3 s"),
    "params": ({"params": {"pendulum.l_stand": 2.2}},
               "params={'pendulum.l_stand': 2.2} differs from the run's pendulum.l_stand (not set)"),
    "population": ({"population": TINY_POP + 1}, f"population={TINY_POP + 1} differs from the run's population "
                   f"{TINY_POP}"),
}


@pytest.mark.parametrize("case", list(CONFLICTS))
def test_each_differing_setting_is_named_and_nothing_is_written(case, run):
    kwargs, words = CONFLICTS[case]
    before = files(run)
    said = api_error(lambda: sb.evolve(out=str(run), resume=True, workers=1, **kwargs))
    drop = "params" if case == "params" else case
    assert said == (f"resume=True: {words} (run/run.json): drop {drop}= to continue it, or pass another out= for "
                    f"a new run"), said
    assert files(run) == before


def test_another_config_file_and_several_settings_in_one_line(run, tmp_path, capsys):
    other = tiny_config(tmp_path, episode=4.0)  # the same config but for its episode line
    before = files(run)
    said = api_error(lambda: sb.evolve(out=str(run), resume=True, config=other, seed=1, workers=1))
    assert said == (f"resume=True: seed=1 differs from the run's seed 3; config={str(other)!r} differs from the text "
                    f"of the run's config.ini (run/run.json): drop seed=, config= to continue it, or pass another "
                    f"out= for a new run"), said
    one_line_failure(capsys, ["evolve", "--out", str(run), "--resume", "--config", str(other)],
                     match=f"these differ from it: --config {other} (its text differs from the run's config.ini)")
    assert files(run) == before


def test_what_a_resume_may_change_continues_the_run(base, tmp_path, monkeypatch, capsys):
    """generations= (a new total) and workers=, with the other settings equal to the run's, continue it: in
    the API and on the command line, as before."""
    monkeypatch.chdir(tmp_path)
    shutil.copytree(base / "run", "run")
    cfg = base / "tiny_neat_pendulum.ini"
    again = sb.evolve(out="run", resume=True, generations=2, workers=1, seed=SEED, model="pendulum", algo="neat",
                      network="feedforward", fitness="eq71", episode=3.0, population=TINY_POP, config=cfg,
                      params={})
    assert len(again.stats) == 2 and again.run["seed"] == SEED
    assert main(["evolve", "--out", "run", "--resume", "--generations", "3", "--workers", "1", "--seed", str(SEED),
                 "--config", str(cfg), "--episode", "3"]) == 0
    assert len(sb.load_run("run").stats) == 3


# a config file's [swingbullet] params entry that is not KEY=VALUE: named with its file, not as --param
def _bad_params_config(tmp: Path) -> Path:
    return tiny_config(tmp, generations=1, params="pendulum.l_stand 2.2")  # a space where = belongs


def test_a_config_params_entry_without_equals_names_the_file_and_the_entry(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    cfg = _bad_params_config(Path("."))
    words = ("tiny_neat_pendulum.ini: [swingbullet] params: 'pendulum.l_stand' is not KEY=VALUE (e.g. "
             "swing.length=2.2: no spaces around =, entries separated by spaces)")
    assert api_error(lambda: sb.evolve(out="p", config=cfg, workers=1)) == words
    assert one_line_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "1", "--out", "p"]) == \
        f"swingbullet: error: {words}"
    assert sorted(os.listdir(".")) == ["tiny_neat_pendulum.ini"]  # nothing written


def test_a_param_on_the_command_line_keeps_its_message(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    cfg = tiny_config(Path("."), generations=1)
    assert one_line_failure(capsys, ["evolve", "--config", str(cfg), "--param", "swing.length", "--out", "p"]) == \
        "swingbullet: error: --param 'swing.length' is not KEY=VALUE (e.g. --param swing.length=2.2)"
    assert not Path("p").exists()



def test_a_run_started_with_population_resumes(tmp_path, monkeypatch, capsys):
    """sb.evolve(population=N) records population in run.json's overrides, which reading the run refused
    ('unknown override(s) population: the run cannot be resumed'): such a run now resumes in the API (with
    population=N) and on the command line (with the --config it was started from); another population is
    named, and a run.json whose population is not a whole number of at least 2 is refused."""
    monkeypatch.chdir(tmp_path)
    cfg = tiny_config(Path("."), generations=1)
    pop = TINY_POP + 1
    sb.evolve(out="q", config=cfg, population=pop, workers=1)
    again = sb.evolve(out="q", resume=True, generations=2, population=pop, config=cfg, workers=1)
    assert len(again.stats) == 2 and again.run["overrides"]["population"] == pop
    assert main(["evolve", "--out", "q", "--resume", "--generations", "3", "--workers", "1", "--config", str(cfg)]) == 0
    assert len(sb.load_run("q").stats) == 3
    before = files(Path("q"))
    assert api_error(lambda: sb.evolve(out="q", resume=True, population=TINY_POP, workers=1)) == (
        f"resume=True: population={TINY_POP} differs from the run's population {pop} (q/run.json): drop "
        f"population= to continue it, or pass another out= for a new run")
    assert files(Path("q")) == before
    doc = json.loads(Path("q/run.json").read_text())
    doc["overrides"]["population"] = True
    Path("q/run.json").write_text(json.dumps(doc))
    said = api_error(lambda: sb.evolve(out="q", resume=True, workers=1))
    assert said.startswith("q/run.json: override 'population' must be a whole number of at least 2, got True: the "
                           "run cannot be resumed"), said
    kept = {k: v for k, v in before.items() if k not in (".", "run.json")}  # (the probe of out= touches q itself)
    assert {k: v for k, v in files(Path("q")).items() if k not in (".", "run.json")} == kept


# the command line's --resume is sb.evolve's check (one call, resume_check): the flags a run was started with
def test_the_command_line_resumes_with_the_flags_the_run_was_started_with(tmp_path, monkeypatch, capsys):
    """A repeated --param (the later wins, as when the run started) continues the run; the command line
    refused it (--param pendulum.l_stand=2.4 (the run's: 2.3)), since it compared every --param given."""
    monkeypatch.chdir(tmp_path)
    cfg = tiny_config(Path("."), generations=1)
    twice = ["--param", "pendulum.l_stand=2.4", "--param", "pendulum.l_stand=2.3"]
    assert main(["evolve", "--config", str(cfg), "--workers", "1", *twice, "--out", "p"]) == 0
    assert main(["evolve", "--out", "p", "--resume", "--generations", "2", "--workers", "1", *twice]) == 0
    assert len(sb.load_run("p").stats) == 2
    capsys.readouterr()
    line = one_line_failure(capsys, ["evolve", "--out", "p", "--resume", "--param", "pendulum.l_stand=2.4"])
    assert line == ("swingbullet: error: --resume continues p as it was started; these differ from it: --param "
                    "pendulum.l_stand=2.4 (the run's: 2.3). Drop them (only --generations, --workers, --cluster may "
                    "change)")
