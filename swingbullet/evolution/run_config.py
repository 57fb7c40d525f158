"""One evolution config file -> :class:`RunConfig`.

A config file in ``neat_configs/`` is an INI file with:

- ``[swingbullet]``: ``model``, ``fitness`` (preset name), ``episode`` (s),
  ``theta0_deg`` (start angle; empty = the model's default), ``generations``,
  ``network`` (NEAT only: feedforward | recurrent) and ``params`` (optional
  world parameter overrides, ``section.field=value`` separated by spaces);
- ``[fitness]``: weights of the presets (:class:`.fitness.FitnessWeights`);
- either ``[GA]`` (:class:`.ga.GAConfig`) or the five neat-python sections
  (``[NEAT]``, ``[DefaultGenome]``, ...), every key written out, and optionally
  ``[SpeciesControl]`` (:class:`.species_control.SpeciesControl`).

Unknown sections and keys are refused with a UserError naming the file.
"""

from __future__ import annotations

import configparser
import logging
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..params import parse_overrides
from ..resources import data_dir
from ..riders import RIDERS
from .fitness import FitnessWeights, get_preset
from .ga import GAConfig
from .neat_run import NEAT_SECTIONS, NETWORKS, split_neat_text
from .representation import FULL, Representation
from .species_control import SpeciesControl

ALGOS = ("neat", "ga")
MAX_CONFIG_BYTES = 1 << 20  # an evolution config is a few KiB
MAX_EPISODE_S = 3600.0  # s: one genome's episode
MAX_GENERATIONS = 1_000_000
log = logging.getLogger(__name__)
_RUN_KEYS = ("model", "fitness", "episode", "theta0_deg", "generations", "network", "params")


def config_dir() -> Path:
    """The shipped evolution configs (``neat_configs/``, package data of an installed wheel)."""
    return data_dir("neat_configs")


def default_config_path(algo: str, model: str, network: str = "feedforward") -> Path:
    """The shipped config for ``algo`` and ``model`` (``neat_pendulum.ini``, ``ga_standing.ini``, ...)."""
    suffix = "_recurrent" if algo == "neat" and network == "recurrent" else ""
    return config_dir() / f"{algo}_{model}{suffix}.ini"


@dataclass(frozen=True)
class RunConfig:
    """Everything an evolution run is configured with (after CLI overrides)."""
    algo: str
    model: str
    fitness: str
    episode_s: float
    theta0_deg: float | None
    generations: int
    network: str
    param_overrides: dict[str, str]
    weights: FitnessWeights
    ga: GAConfig | None
    neat_text: str | None
    path: str
    text: str = field(repr=False, default="")
    species_control: SpeciesControl = SpeciesControl()  # NEAT: [SpeciesControl]
    neat_representation: Representation | None = None  # NEAT: [Representation] (None: full / continuous)

    @property
    def representation(self) -> Representation:
        """What the network sees and what its outputs mean (GA: its [GA] keys; NEAT: [Representation])."""
        if self.ga is not None:
            return self.ga.representation
        return self.neat_representation or FULL

    def with_overrides(self, **kw: Any) -> "RunConfig":
        """Copy with the given fields replaced (None values ignored), re-validated."""
        kw = {k: v for k, v in kw.items() if v is not None}
        out = replace(self, **kw)
        _validate(out)
        return out


def _validate(rc: RunConfig) -> None:
    get_preset(rc.fitness)
    if rc.model not in RIDERS:
        raise UserError(f"{rc.path}: unknown model {rc.model!r}: choose one of {', '.join(RIDERS)}")
    if not 0 < rc.episode_s <= MAX_EPISODE_S:
        raise UserError(f"episode length must be positive and at most {MAX_EPISODE_S:g} s, got {rc.episode_s:g}")
    if not 1 <= rc.generations <= MAX_GENERATIONS:
        raise UserError(f"generations must be between 1 and {MAX_GENERATIONS}, got {rc.generations}")
    if rc.theta0_deg is not None and not -180.0 <= rc.theta0_deg <= 180.0:
        raise UserError(f"{rc.path}: theta0_deg must be between -180 and 180 deg, got {rc.theta0_deg:g}")
    if rc.network not in NETWORKS:
        raise UserError(f"{rc.path}: network must be one of {', '.join(NETWORKS)}, got {rc.network!r}")


def resolve_config_path(path: str | Path) -> Path:
    """``path`` itself when it exists; else, for a bare shipped name (``ga_pendulum.ini``) or the source
    checkout's ``neat_configs/ga_pendulum.ini`` given outside a checkout, the shipped copy (the run records
    its full path)."""
    path = Path(path)
    if path.exists() or path.is_absolute() or path.parent not in (Path("."), Path("neat_configs")):
        return path
    shipped = config_dir() / path.name
    if not shipped.is_file():
        return path
    log.debug("config %s: not in %s, using the shipped %s", path, Path.cwd(), shipped)  # run.json names it
    return shipped


def check_config_file(path: Path) -> None:
    """Refuse a config path that is missing, a directory, not a regular file (/dev/null) or empty; one line each."""
    from ..input_files import check_input_file
    check_input_file(path, "config file", f"give an evolution INI file (shipped configs: {config_dir()})",
                     empty_ok=False)


def load_run_config(path: str | Path) -> RunConfig:
    """Parse and validate one config file; raises UserError with one clear line."""
    path = resolve_config_path(path)
    check_config_file(path)
    if path.stat().st_size > MAX_CONFIG_BYTES:
        raise UserError(f"config file {path} is larger than {MAX_CONFIG_BYTES >> 10} KiB: not an evolution config")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise UserError(f"config file {path} is not a text (UTF-8) INI file") from None
    return parse_run_config(text, str(path))


def parse_run_config(text: str, where: str) -> RunConfig:
    """Parse and validate the text of one config file (``where`` names it in messages)."""
    path = where
    parser = configparser.ConfigParser(interpolation=None)
    try:
        parser.read_string(text, source=where)
    except configparser.Error as exc:
        msg = " ".join(str(exc).split())
        raise UserError(f"config file {path} is not a valid INI file: {msg}") from None
    sections = set(parser.sections())
    has_ga = "GA" in sections
    has_neat = bool(sections & set(NEAT_SECTIONS))
    if has_ga == has_neat:
        raise UserError(f"{where}: a config needs either a [GA] section or the neat-python sections "
                        f"({', '.join(NEAT_SECTIONS)}), not {'both' if has_ga else 'neither'}")
    allowed = {"swingbullet", "fitness"} | ({"GA"} if has_ga else
                                          set(NEAT_SECTIONS) | {"SpeciesControl", "Representation"})
    extra = sorted(sections - allowed)
    if extra:
        raise UserError(f"{where}: unknown section(s) {', '.join('[' + s + ']' for s in extra)}")
    if "swingbullet" not in sections:
        raise UserError(f"{where}: missing section [swingbullet] (model, fitness, episode, generations)")
    run = parser["swingbullet"]
    for key in run:
        if key not in _RUN_KEYS:
            raise UserError(f"{where}: unknown key {key!r} in [swingbullet] (known: {', '.join(_RUN_KEYS)})")
    if "model" not in run:
        raise UserError(f"{where}: [swingbullet] needs model = {' | '.join(RIDERS)}")
    try:
        episode = float(run.get("episode", "20"))
        generations = int(run.get("generations", "30"))
        th = run.get("theta0_deg", "").strip()
        theta0 = float(th) if th else None
    except ValueError as exc:
        raise UserError(f"{where}: [swingbullet] has a bad number ({exc})") from None
    overrides = _params_line(run.get("params", ""), where)
    weights = FitnessWeights.from_mapping(dict(parser["fitness"]) if "fitness" in sections else {},
                                          where=f"{where} [fitness]")
    # configparser lower-cases keys: map back the capital weight names (A, B, C, D, W_model, W_work)
    algo = "ga" if has_ga else "neat"
    rc = RunConfig(
        algo=algo, model=run["model"].strip(), fitness=run.get("fitness", "eq71").strip(), episode_s=episode,
        theta0_deg=theta0, generations=generations, network=run.get("network", "feedforward").strip(),
        param_overrides=overrides, weights=weights,
        ga=GAConfig.from_section(parser["GA"], where) if has_ga else None,
        neat_text=split_neat_text(parser) if has_neat else None, path=where, text=text,
        species_control=SpeciesControl.from_section(
            parser["SpeciesControl"] if "SpeciesControl" in sections else None, where),
        neat_representation=_representation(parser, where) if "Representation" in sections else None)
    _validate(rc)
    return rc


def _params_line(line: str, where: str) -> dict[str, str]:
    """``[swingbullet] params``: ``section.field=value`` entries separated by spaces, as {key: value} (a later
    key wins); UserError naming the file and the entry that is not ``KEY=VALUE`` (not ``--param``: the
    command line's own overrides are parsed by :func:`swingbullet.params.parse_overrides`)."""
    for entry in line.split():
        if "=" not in entry:
            raise UserError(f"{where}: [swingbullet] params: {entry!r} is not KEY=VALUE (e.g. swing.length=2.2: "
                            f"no spaces around =, entries separated by spaces)")
    return parse_overrides(line.split())


def _representation(parser: configparser.ConfigParser, where: str) -> Representation:
    """A NEAT config's ``[Representation]`` section (unknown keys refused)."""
    sec = parser["Representation"]
    known = ("inputs", "seed_scale", "output", "binary_read")
    for key in sec:
        if key not in known:
            raise UserError(f"{where}: unknown key {key!r} in [Representation] (known: {', '.join(known)})")
    try:
        return Representation(**{k: sec[k].strip() for k in sec})
    except UserError as exc:
        raise UserError(f"{where}: {str(exc).replace('[GA]', '[Representation]')}") from None


__all__ = ["ALGOS", "RunConfig", "config_dir", "default_config_path", "load_run_config", "resolve_config_path",
           "parse_run_config"]
