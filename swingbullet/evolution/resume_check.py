"""A resumed run continues as it was started: the settings given with a resume that differ from the run's.

Only the number of generations (a new total) and where genomes are evaluated (workers, cluster) may
change on a resume. Any other setting given with it (algo, model, network, fitness, seed, swing,
episode, a parameter override, a config file, the API's population) must equal the run's, or the resume
is refused before anything is read further or written: ``swingbullet evolve --resume`` and
``sb.evolve(resume=True)`` each say which, in their own words (:func:`refuse`).
"""

from __future__ import annotations

import configparser
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from ..errors import UserError
from ..params import override_text
from .run_config import RunConfig

MAY_CHANGE = ("generations", "workers", "cluster")  # what a resume may change (and nothing else)


@dataclass(frozen=True)
class Conflict:
    """One setting given with a resume whose value differs from the run's.

    name: the setting (the command line's --NAME, the API's NAME=; ``param`` is the API's params=,
    ``config`` compares the file's text); given: the value given; have: the run's (None: not set);
    key: the dotted parameter of a ``param``."""
    name: str
    given: Any
    have: Any
    key: str = ""


def _default_swing(model: str) -> str | None:
    """The model's default swing.kind (None for a model without a swing section)."""
    from ..params import load_params
    swing = load_params(model).sections.get("swing")
    return None if swing is None else swing.kind


def _same_value(a: str, b: str) -> bool:
    """Two parameter values as equal: as numbers when both are (2.2 == 2.20), else as text, case aside."""
    try:
        return float(a) == float(b)
    except ValueError:
        return str(a).strip().lower() == str(b).strip().lower()


def run_population(rc: RunConfig) -> int:
    """Genomes per generation of the run configured by ``rc`` ([GA] population_size or [NEAT] pop_size)."""
    if rc.ga is not None:
        return rc.ga.population_size
    cp = configparser.ConfigParser(interpolation=None)
    cp.read_string(rc.neat_text or "")
    return int(cp["NEAT"]["pop_size"])


def conflicts(rc: RunConfig, seed: int, *, algo: str | None = None, model: str | None = None,
              network: str | None = None, fitness: str | None = None, given_seed: int | None = None,
              swing: str | None = None, episode: float | None = None,
              params: Iterable[tuple[str, Any]] = (), config: Any = None, config_text: str | None = None,
              population: int | None = None) -> list[Conflict]:
    """The settings given (not None) that differ from the run's ``rc`` and ``seed``, in the command line's order.

    params: (dotted key, value) pairs given; a key the run does not override differs. config: the file
    given, named in the message; config_text: its text (as the run would have recorded it), compared
    with the run's config.ini. population: the API's genomes per generation."""
    out = []
    swing_have = rc.param_overrides.get("swing.kind", _default_swing(rc.model) if swing else None)
    for name, given, have in (("algo", algo, rc.algo), ("model", model, rc.model), ("network", network, rc.network),
                              ("fitness", fitness, rc.fitness), ("seed", given_seed, seed),
                              ("swing", swing, swing_have)):
        if given is not None and given != have:
            out.append(Conflict(name, given, have))
    if episode is not None and not math.isclose(episode, rc.episode_s, rel_tol=0, abs_tol=1e-12):
        out.append(Conflict("episode", episode, rc.episode_s))
    for key, value in params:
        have = rc.param_overrides.get(key)
        if have is None or not _same_value(override_text(value), have):
            out.append(Conflict("param", value, have, key))
    if population is not None and population != run_population(rc):
        out.append(Conflict("population", population, run_population(rc)))
    if config is not None and config_text != rc.text:
        out.append(Conflict("config", config, None))
    return out


def _cli_item(c: Conflict) -> str:
    """One conflict in the command line's words (``--seed 9 (the run's: 3)``)."""
    if c.name == "episode":
        return f"--episode {c.given:g} (the run's: {c.have:g})"
    if c.name == "param":
        return f"--param {c.key}={c.given} (the run's: {c.have if c.have is not None else 'not set'})"
    if c.name == "config":
        return f"--config {c.given} (its text differs from the run's config.ini)"
    return f"--{c.name} {c.given} (the run's: {c.have})"


def _api_item(c: Conflict) -> str:
    """One conflict in the Python API's words (``seed=9 differs from the run's seed 3``)."""
    if c.name == "episode":
        return f"episode={c.given!r} differs from the run's episode {c.have:g} s"
    if c.name == "param":
        have = f"{c.key} {c.have}" if c.have is not None else f"{c.key} (not set)"
        return f"params={{{c.key!r}: {c.given!r}}} differs from the run's {have}"
    if c.name == "config":
        return f"config={str(c.given)!r} differs from the text of the run's config.ini"
    have = f"{c.name} {c.have!r}" if c.have is not None else f"{c.name} (not set)"
    return f"{c.name}={c.given!r} differs from the run's {have}"


def refuse(out: Path, found: list[Conflict]) -> None:
    """UserError naming every conflict in ``found`` (none: return): the command line's words (--seed 9,
    drop them) and the API's (seed=9, drop seed=, or another out=)."""
    if not found:
        return
    cli = (f"--resume continues {out} as it was started; these differ from it: "
           f"{'; '.join(_cli_item(c) for c in found)}. Drop them (only "
           f"{', '.join('--' + m for m in MAY_CHANGE)} may change)")
    drop = ", ".join(dict.fromkeys(("params" if c.name == "param" else c.name) + "=" for c in found))
    api = (f"resume=True: {'; '.join(_api_item(c) for c in found)} ({Path(out) / 'run.json'}): drop {drop} "
           f"to continue it, or pass another out= for a new run")
    raise UserError(cli, api=api)
