"""Shared helpers of the evolution tests: tiny configs and in-process CLI runs."""

from __future__ import annotations

import re
from pathlib import Path

from swingbullet.cli import main
from swingbullet.evolution.run_config import config_dir

TINY_EPISODE_S = 3.0  # s: a few half cycles of the pendulum
TINY_POP = 8


def tiny_config(tmp: Path, name: str = "neat_pendulum.ini", pop: int = TINY_POP,
                episode: float = TINY_EPISODE_S, generations: int = 3, **replace: str) -> Path:
    """A copy of a shipped config with a tiny population and short episodes."""
    text = (config_dir() / name).read_text()
    text = re.sub(r"(?m)^pop_size\s*=.*$", f"pop_size = {pop}", text)
    text = re.sub(r"(?m)^population_size\s*=.*$", f"population_size = {pop}", text)
    text = re.sub(r"(?m)^episode\s*=.*$", f"episode = {episode}", text)
    text = re.sub(r"(?m)^generations\s*=.*$", f"generations = {generations}", text)
    text = re.sub(r"(?m)^hidden_layers\s*=.*$", "hidden_layers = 6", text)
    text = re.sub(r"(?m)^compatibility_threshold\s*=.*$", "compatibility_threshold = 6.0", text)
    text = re.sub(r"(?m)^min_species_size\s*=.*$", "min_species_size = 1", text)
    for key, val in replace.items():
        text = re.sub(rf"(?m)^{key}\s*=.*$", f"{key} = {val}", text)
    path = tmp / f"tiny_{name}"
    path.write_text(text)
    return path


def evolve(*argv: str) -> int:
    return main(["evolve", *argv])


def tiny_neat_run(base: Path, generations: int, seed: int = 3) -> Path:
    """A finished tiny NEAT pendulum run in ``base/run`` (serial), for tests that read a run's files."""
    out = base / "run"
    assert evolve("--config", str(tiny_config(base, generations=generations)), "--workers", "1", "--seed",
                  str(seed), "--out", str(out)) == 0
    return out


def stats(out: Path) -> str:
    return (out / "stats.csv").read_text()
