"""The Python API's errors in the API's words on the paths it shares with the command line: a video
(``video=``), the evolve output directory (``out=``), ``workers=`` / ``cluster=``, ``gui=True``, a
resumed run (``resume=True``), a genome replayed in another model's parameters (``params=``). Each
API message names the keyword argument and no command-line option; the command line keeps its own
wording (one stderr line, exit code 2). Each API check fails on the code before the fix (the messages
named ``--video``, ``--out``, ``--workers``, ``--cluster``, ``--gui``, ``--resume``, ``--model``,
``--episode``). Nothing evolves more than one generation of the tiny test config."""

from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path

import pytest

import swingbullet as sb
from swingbullet.cli import main
from swingbullet.errors import UserError
from swingbullet.params import load_params
from swingbullet.rundir import DirLock

from evolution_helpers import tiny_config, tiny_neat_run
from hardening_helpers import one_line_failure

GENOME = Path(sb.__file__).parent / "data" / "genomes" / "standing_rising_neat.json"  # a shipped standing genome
_OPTION = re.compile(r"(?<![\w-])--[a-z]")  # a command-line option: --out, --video-fps


def api_error(call) -> str:
    """The message of the UserError ``call()`` raises, checked to name no command-line option (a command
    quoted in backticks, e.g. `swingbullet train --out DIR --resume`, may: it is another command's)."""
    with pytest.raises(UserError) as exc:
        call()
    said = str(exc.value)
    assert not _OPTION.search(re.sub(r"`[^`]*`", "", said)), said
    return said


def cli_failure(capsys, argv: list[str], match: str, last: bool = False) -> str:
    """The command line's failure: exit code 2, its error line (the only stderr line, or with ``last`` the
    last one after the run's log lines), no traceback, containing ``match``."""
    if not last:
        return one_line_failure(capsys, argv, match=match)
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err, (rc, err)
    line = err.strip().splitlines()[-1]
    assert line.startswith("swingbullet: error: ") and match in line, line
    return line


@pytest.fixture
def here(tmp_path, monkeypatch) -> Path:
    """A fresh working directory with a file ``afile``, a dangling link ``dangling`` and a fake run ``r``
    (run.json and checkpoints/: what makes a directory a run's checkpoints)."""
    monkeypatch.chdir(tmp_path)
    Path("afile").write_text("not a directory\n")
    os.symlink(tmp_path / "gone", "dangling")
    Path("r/checkpoints").mkdir(parents=True)
    Path("r/run.json").write_text("{}")
    return tmp_path


# video=: (the value given, the API's words, the command line's for --video the same value)
VIDEO_CASES = {
    "suffix": ("run.avi", "video='run.avi': the file must end in .mp4 or .gif",
               "--video run.avi: the file must end in .mp4 or .gif"),
    "directory": ("adir.gif", "video='adir.gif' is a directory: give a file name ending in .mp4 or .gif",
                  "--video adir.gif is a directory: give a file name ending in .mp4 or .gif"),
    "system": ("/usr/run.gif", "video='/usr/run.gif': /usr is a system directory (/usr): give a directory of "
               "your own, e.g. video='results/run.gif'",
               "--video /usr is a system directory (/usr): give a directory of your own, e.g. --video results/"),
    "in_a_file": ("afile/run.gif", "video='afile/run.gif': afile is a file, not a directory: give a directory",
                  "--video afile/run.gif: afile is a file, not a directory"),
    "under_a_file": ("afile/sub/run.gif", "video='afile/sub/run.gif': afile is a file, so afile/sub cannot be "
                     "created", "--video afile/sub: afile is a file, so afile/sub cannot be created"),
    "dangling": ("dangling/run.gif", "video='dangling/run.gif': dangling is a symbolic link to ",
                 "--video dangling is a symbolic link to "),
    "unwritable": ("/proc/self/x/run.gif", "video='/proc/self/x/run.gif': /proc/self/x is not writable (",
                   "--video /proc/self/x is not writable ("),
    "checkpoints": ("r/checkpoints/run.gif", "video='r/checkpoints/run.gif': r/checkpoints is inside the "
                    "checkpoints of the run ", "--video r/checkpoints is inside the checkpoints of the run "),
}


@pytest.mark.parametrize("case", list(VIDEO_CASES))
def test_video_errors_name_video_in_the_api_and_video_on_the_command_line(case, here, capsys):
    value, api_words, cli_words = VIDEO_CASES[case]
    Path("adir.gif").mkdir()
    assert api_words in api_error(lambda: sb.simulate("pendulum", duration=0.1, video=value))
    if case in ("suffix", "system"):  # replay checks the same video= before its world is built
        assert api_words in api_error(lambda: sb.replay(GENOME, duration=0.1, video=value))
    cli_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.1", "--video", value, "--out", "s"],
                cli_words)
    assert not Path("s").exists()  # refused before anything was written


def test_gui_without_a_display_names_gui_true(here, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    for call in (lambda: sb.simulate("pendulum", duration=0.1, gui=True),
                 lambda: sb.replay(GENOME, duration=0.1, gui=True)):
        said = api_error(call)
        assert said.startswith("gui=True needs a display, and there is none (DISPLAY is not set): drop gui=True "
                               "and pass video='run.gif' for an animation"), said
    cli_failure(capsys, ["simulate", "--model", "pendulum", "--duration", "0.1", "--out", "s", "--gui"],
                "--gui needs a display, and there is none (DISPLAY is not set): run without --gui and add --gif")


def test_a_genome_in_another_models_params_names_params(here, capsys):
    seated = load_params("seated", overrides={"sim.duration": "0.1"})
    said = api_error(lambda: sb.replay(GENOME, params=seated))
    assert "holds a genome evolved for the standing model, not seated: give params of the standing model (or " \
           "none), or a genome of the seated model" in said
    cli_failure(capsys, ["replay", str(GENOME), "--model", "seated", "--out", "s"],
                "not seated: drop --model or give a genome of the seated model")


# out= of sb.evolve: (setup, out, the API's words, the command line's for --out the same directory)
def _summary(d: Path) -> None:
    Path("sim").mkdir()
    Path("sim/summary.json").write_text("{}")


def _rl(d: Path) -> None:
    from swingbullet.rl.rundir import RUN_FORMAT
    Path("rl").mkdir()
    Path("rl/run.json").write_text(json.dumps({"format": RUN_FORMAT}))


OUT_CASES = {
    "system": (None, "/usr", "out='/usr' is a system directory (/usr): give a directory of your own, e.g. "
               "out='results/'", "--out /usr is a system directory (/usr): give a directory of your own, e.g. "
               "--out results/"),
    "a_file": (None, "afile", "out='afile' is a file, not a directory: give a directory",
               "--out afile is a file, not a directory: give a directory"),
    "under_a_file": (None, "afile/sub", "out='afile/sub': afile is a file, so afile/sub cannot be created",
                     "--out afile/sub: afile is a file, so afile/sub cannot be created"),
    "dangling": (None, "dangling", "out='dangling' is a symbolic link to ", "--out dangling is a symbolic link to "),
    "unwritable": (None, "/proc/self/x", "out='/proc/self/x' is not writable (",
                   "--out /proc/self/x is not writable ("),
    "checkpoints": (None, "r/checkpoints/x", "out='r/checkpoints/x' is inside the checkpoints of the run ",
                    "--out r/checkpoints/x is inside the checkpoints of the run "),
    "results": (_summary, "sim", "out='sim' holds another command's results (summary.json): this command's files "
                "would mix into it; give another directory", "--out sim holds another command's results "
                "(summary.json): this command's files would mix into it; give another directory"),
}


@pytest.mark.parametrize("case", list(OUT_CASES))
def test_evolve_out_errors_name_out_in_the_api_and_out_on_the_command_line(case, here, capsys):
    setup, out, api_words, cli_words = OUT_CASES[case]
    if setup is not None:
        setup(here)
    cfg = tiny_config(here, generations=1)
    assert api_words in api_error(lambda: sb.evolve(out=out, config=cfg, workers=1))
    cli_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "1", "--out", out], cli_words)


def test_evolve_into_a_directory_in_use_names_out(here, capsys):
    cfg = tiny_config(here, generations=1)
    Path("busy").mkdir()
    with DirLock("busy"):  # another holder: flock conflicts between two open descriptions, even in one process
        said = api_error(lambda: sb.evolve(out="busy", config=cfg, workers=1))
        cli_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "1", "--out", "busy"],
                    "--out busy is in use by another swingbullet process: wait for it to finish")
    assert said == ("out='busy' is in use by another swingbullet process: wait for it to finish, or choose "
                    "another directory")
    assert os.listdir("busy") == []


def test_resuming_a_reinforcement_learning_run_names_resume_true(here, capsys):
    _rl(here)
    said = api_error(lambda: sb.evolve(out="rl", resume=True))
    assert said.startswith("resume=True: 'rl' is a reinforcement-learning run (sb.evolve continues evolution "
                           "runs only): continue it with `swingbullet train --out rl --resume`"), said
    cli_failure(capsys, ["evolve", "--out", "rl", "--resume"],
                "--resume: rl is a reinforcement-learning run: continue it with `swingbullet train --out rl --resume`")


def test_resuming_an_edited_run_names_out_in_every_part(here, capsys):
    run = tiny_neat_run(here, 1)  # one generation of 8 genomes x 3 s
    doc = json.loads((run / "run.json").read_text())
    doc["config_hash"] = "0" * len(doc["config_hash"])
    (run / "run.json").write_text(json.dumps(doc))
    capsys.readouterr()
    said = api_error(lambda: sb.evolve(out=str(run), resume=True, workers=1))
    assert "does not match its recorded hash (edited by hand?): start a new run with another out=: the run " \
           "cannot be resumed; restore its run.json, or choose another out=" in said
    cli_failure(capsys, ["evolve", "--out", str(run), "--resume", "--workers", "1"],
                "start a new run in another --out directory: the run cannot be resumed; restore its run.json, or "
                "choose a new --out")


def test_too_many_workers_names_workers_and_cluster(here, capsys):
    cfg = tiny_config(here, generations=1)
    said = api_error(lambda: sb.evolve(out="w", config=cfg, workers=100000))
    assert re.fullmatch(r"workers=100000 is more than \d+ processes per core on this machine \(\d+ cores\): give "
                        r"1 to \d+, or cluster=ADDRESS to use more machines", said), said
    cli_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "100000", "--out", "w"],
                "--workers 100000 is more than ")
    said = api_error(lambda: sb.evolve(out="c", config=cfg, cluster="local:100000"))
    assert said.startswith("cluster='local:100000': K = 100000 is more than ") and \
        said.endswith(", or cluster=ADDRESS to use more machines"), said
    line = cli_failure(capsys, ["evolve", "--config", str(cfg), "--cluster", "local:100000", "--out", "c"],
                       "--cluster local:K with K = 100000 is more than ")
    assert line.endswith(", or --cluster ADDRESS to use more machines")
    assert not Path("w").exists() and not Path("c").exists()


def test_a_cluster_without_dask_names_cluster(here, monkeypatch, capsys):
    cfg = tiny_config(here, generations=1)
    monkeypatch.setitem(sys.modules, "distributed", None)  # importlib finds no such module: Dask not installed
    said = api_error(lambda: sb.evolve(out="d", config=cfg, cluster="tcp://127.0.0.1:9"))
    assert said.startswith("cluster='tcp://127.0.0.1:9' needs Dask, which is not installed: pip install"), said
    cli_failure(capsys, ["evolve", "--config", str(cfg), "--cluster", "tcp://127.0.0.1:9", "--out", "d"],
                "--cluster needs Dask, which is not installed: pip install")


def test_an_unreachable_scheduler_names_cluster(here, capsys):
    pytest.importorskip("distributed", reason="the [dask] extra is not installed")
    cfg = tiny_config(here, generations=1)
    said = api_error(lambda: sb.evolve(out="u", config=cfg, cluster="tcp://127.0.0.1:9"))  # nothing listens: 5 s
    assert said.startswith("cannot reach the Dask scheduler at tcp://127.0.0.1:9") and \
        said.endswith("start it with `dask scheduler` or use cluster='local:K'"), said
    line = cli_failure(capsys, ["evolve", "--config", str(cfg), "--cluster", "tcp://127.0.0.1:9", "--out", "u"],
                       "cannot reach the Dask scheduler at tcp://127.0.0.1:9", last=True)
    assert line.endswith("start it with `dask scheduler` or use --cluster local:K")


def test_every_genome_failing_names_params_and_episode(here, monkeypatch, capsys):
    from swingbullet.evolution import context
    monkeypatch.setattr(context._Context, "score",  # every episode comes apart, as a blowup would (both paths score)
                        lambda self, rec: context.EvalResult(float("nan"), status="blowup: test"))
    cfg = tiny_config(here, generations=1)
    # the command line first: its logging handler is on this test's stderr when sb.evolve logs its start
    cli_failure(capsys, ["evolve", "--config", str(cfg), "--workers", "1", "--out", "f"],
                "blowup: test): check the model parameters and --episode", last=True)
    said = api_error(lambda: sb.evolve(out="f", config=cfg, workers=1))
    assert said.endswith(": blowup: test): check the model parameters (params=) and episode="), said
    assert not Path("f").exists()
