"""A config file's ``[swingbullet] params`` entry that is not KEY=VALUE: the API and the command line both
said ``--param '...' is not KEY=VALUE (e.g. --param ...)``, a flag the user never typed; now the file and the
entry are named (a real ``--param`` keeps its message). Nothing is written."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import swingbullet as sb
from swingbullet.errors import UserError

from evolution_helpers import tiny_config
from hardening_helpers import one_line_failure


def api_error(call) -> str:
    """The message of the UserError ``call()`` raises, checked to name no command-line option."""
    with pytest.raises(UserError) as exc:
        call()
    said = str(exc.value)
    assert "--" not in said, said
    return said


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
