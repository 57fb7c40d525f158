"""Hostile-user findings of the review: each bad input is one line, exit 2, nothing written.

Every test here failed on the code before its fix (a traceback, exit 0/1, or a silent wrong run).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from evolution_helpers import evolve, tiny_config
from hardening_helpers import one_line_failure, snapshot


@pytest.fixture(scope="module")
def neat_run(tmp_path_factory):
    base = tmp_path_factory.mktemp("neatrun")
    out = base / "run"
    assert evolve("--config", str(tiny_config(base, generations=1)), "--workers", "1", "--seed", "3",
                  "--out", str(out)) == 0
    return out


def _best_with(neat_run: Path, tmp: Path, change) -> Path:
    doc = json.loads((neat_run / "best.json").read_text())
    change(doc)
    path = tmp / "b.json"
    path.write_text(json.dumps(doc))
    return path


# --- finding 1: config.text of best.json --------------------------------------------------------

def _garbage_text(doc):
    doc["config"]["text"] = "garbage"


def _no_neat_sections(doc):
    doc["config"]["text"] = "[swingbullet]\nepisode = 3\n"


@pytest.mark.parametrize("change", [_garbage_text, _no_neat_sections], ids=["garbage", "no-sections"])
@pytest.mark.parametrize("cmd", ["inspect", "replay", "export", "compare"])
def test_best_json_with_bad_config_text_is_refused(cmd, change, neat_run, tmp_path, capsys):
    best = _best_with(neat_run, tmp_path, change)
    out = tmp_path / "X"
    argv = {"inspect": ["inspect", str(best)],
            "replay": ["replay", str(best), "--duration", "1", "--out", str(out)],
            "export": ["export", str(best), "--format", "json", "--out", str(out)],
            "compare": ["compare", str(best), str(neat_run), "--duration", "1", "--out", str(out)]}[cmd]
    one_line_failure(capsys, argv, match="config.text")
    assert not out.exists()
