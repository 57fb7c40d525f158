"""neat-python 2.0.0 evolution, with its determinism bugs worked around.

neat-python breaks "one seed, one run" three ways (measured with neat-python 2.0.0):

1. Pickling a genome config or species set advances their ID counters
   (``__getstate__`` calls ``next``), so ParallelEvaluator and Checkpointer
   change the run. Here the config is never pickled: workers rebuild it from
   the INI text, and checkpoints store the counters as plain integers read
   with :func:`_peek` (which does not advance them) instead of pickling the
   config, reproduction or species-set objects.
2. ``restore_checkpoint`` re-seeds ``random`` from the config after restoring
   its state. It is not used: :meth:`NeatAlgorithm.from_state` rebuilds the
   objects and restores the random state last.
3. neat-python draws from the global ``random`` module, which anything else
   in the process (a Dask scheduler thread, a library) may also draw from.
   :func:`private_random` points neat-python's modules at a private
   ``random.Random`` for the duration of each NEAT operation, and its state is
   part of the checkpoint.

The generation loop (evaluate, report, reproduce, speciate) is the one of
``neat.Population.run``, driven step by step by :mod:`.runner`.
"""

from __future__ import annotations

import configparser
import contextlib
import io
import os
import random
import re
import tempfile
from itertools import count
from typing import Any, Iterator

import neat
import neat.attributes
import neat.genes
import neat.genome
import neat.reproduction

from ..errors import UserError
from .species_control import SpeciesControl, adjust_spawn_exact

NEAT_SECTIONS = ("NEAT", "DefaultGenome", "DefaultReproduction", "DefaultSpeciesSet", "DefaultStagnation")
NETWORKS = ("feedforward", "recurrent")
MAX_POP = 100_000  # genomes per generation

# neat modules that did ``from random import ...``: the names they bound.
_FROM_IMPORTS = {neat.attributes: ("choice", "gauss", "random", "uniform", "randint"),
                 neat.genes: ("random",), neat.genome: ("choice", "random", "shuffle")}


@contextlib.contextmanager
def private_random(rng: random.Random) -> Iterator[None]:
    """Make neat-python draw from ``rng`` instead of the global ``random`` inside the block."""
    saved = []
    for mod, names in _FROM_IMPORTS.items():
        for name in names:
            if hasattr(mod, name):
                saved.append((mod, name, getattr(mod, name)))
                setattr(mod, name, getattr(rng, name))
    saved.append((neat.reproduction, "random", neat.reproduction.random))
    neat.reproduction.random = rng
    try:
        yield
    finally:
        for mod, name, val in reversed(saved):
            setattr(mod, name, val)


def _peek(counter: Any) -> int | None:
    """Next value of an ``itertools.count`` without advancing it (None for no counter)."""
    if counter is None:
        return None
    m = re.fullmatch(r"count\((-?\d+)\)", repr(counter))
    if not m:  # pragma: no cover - CPython always prints count(N)
        raise RuntimeError(f"cannot read counter {counter!r}")
    return int(m.group(1))


def split_neat_text(parser: configparser.ConfigParser) -> str:
    """The INI text of the neat-python sections only (our own sections removed)."""
    out = configparser.ConfigParser(interpolation=None)
    for s in NEAT_SECTIONS:
        if parser.has_section(s):
            out.add_section(s)
            for k, v in parser.items(s, raw=True):
                out.set(s, k, v)
    buf = io.StringIO()
    out.write(buf)
    return buf.getvalue()


class _Reproduction(neat.DefaultReproduction):
    """neat-python's reproduction with spawn counts that always add up (:mod:`.species_control`)."""

    @staticmethod
    def _adjust_spawn_exact(spawn_amounts: list[int], pop_size: int, min_species_size: int) -> list[int]:
        return adjust_spawn_exact(spawn_amounts, pop_size, min_species_size)


_Reproduction.__name__ = "DefaultReproduction"  # neat.Config reads the section named after the class


def _name_the_key(parser: configparser.ConfigParser, msg: str) -> str:
    """neat-python's bare int()/float() error ("invalid literal for int() with base 10: 'nan'") with the key
    whose value it could not read."""
    found = re.search(r"(?:invalid literal for \w+\(\)[^:]*|could not convert string to \w+): '([^']*)'", msg)
    if found is None:
        return msg
    for sec in parser.sections():
        for key, val in parser[sec].items():
            if val.strip() == found.group(1):
                kind = "a whole number" if "int()" in msg else "a number"
                return f"[{sec}] {key} = {val.strip()} is not {kind} (neat-python: {msg}): give {kind}"
    return msg


def load_neat_config(text: str, where: str = "NEAT config") -> neat.Config:
    """neat.Config from INI text; every error becomes a one-line UserError naming ``where``.

    Also refuses unknown keys in [DefaultGenome] (neat-python ignores them) and
    missing neat sections.
    """
    parser = configparser.ConfigParser(interpolation=None)
    parser.read_string(text)
    missing = [s for s in NEAT_SECTIONS if not parser.has_section(s)]
    if missing:
        raise UserError(f"{where}: missing section(s) {', '.join('[' + s + ']' for s in missing)}")
    from .neat_checks import check_gene_bounds, check_neat_numbers
    check_gene_bounds(parser["DefaultGenome"], where)
    fd, tmp = tempfile.mkstemp(suffix=".ini", prefix="swingbullet-neat-")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        try:
            config = neat.Config(neat.DefaultGenome, _Reproduction, neat.DefaultSpeciesSet,
                                 neat.DefaultStagnation, tmp)
        except Exception as exc:  # neat raises bare Exception / RuntimeError / NameError for bad configs
            msg = _name_the_key(parser, " ".join(str(exc).split()))
            raise UserError(f"{where}: {msg}") from None
    finally:
        os.unlink(tmp)
    if not 2 <= config.pop_size <= MAX_POP:
        raise UserError(f"{where}: [NEAT] pop_size must be between 2 and {MAX_POP}, got {config.pop_size}")
    check_neat_numbers(config, where)
    known = {p.name for p in config.genome_config._params}
    unknown = [k for k in parser["DefaultGenome"] if k not in known]
    if unknown:
        raise UserError(f"{where}: unknown key(s) in [DefaultGenome]: {', '.join(unknown)} "
                        f"(neat-python would silently ignore them; check the spelling)")
    return config


def check_io(config: neat.Config, n_inputs: int, n_outputs: int, model: str, where: str,
             input_names: tuple[str, ...], output_names: tuple[str, ...]) -> None:
    """Refuse a config whose num_inputs / num_outputs do not match the model."""
    gc = config.genome_config
    if gc.num_inputs != n_inputs or gc.num_outputs != n_outputs:
        raise UserError(
            f"{where}: num_inputs = {gc.num_inputs}, num_outputs = {gc.num_outputs} but model {model} needs "
            f"num_inputs = {n_inputs} ({', '.join(input_names)}) and num_outputs = {n_outputs} "
            f"({', '.join(output_names)})")


def make_network(genome: Any, config: neat.Config, kind: str) -> Any:
    """A neat-python network for ``genome``: feed-forward or recurrent (which has ``reset``)."""
    if kind == "recurrent":
        return neat.nn.RecurrentNetwork.create(genome, config)
    return neat.nn.FeedForwardNetwork.create(genome, config)


class _Quiet(neat.reporting.BaseReporter):
    """No-op reporter (neat-python's StdOutReporter prints; the library must not)."""


class NeatAlgorithm:
    """neat-python population stepped one generation at a time, deterministically.

    ``population`` maps genome key -> genome; ``tell(fitness)`` sets the
    fitness of every genome; ``reproduce()`` makes the next generation and
    speciates it. ``state()`` / ``from_state`` snapshot everything that
    decides the future of the run as plain data.
    """

    def __init__(self, config: neat.Config, seed: int, control: SpeciesControl | None = None,
                 _restoring: bool = False) -> None:
        self.config = config
        self.control = control or SpeciesControl()
        self.rng = random.Random(seed)
        self.reporters = neat.reporting.ReporterSet()
        self.reporters.add(_Quiet())
        self.stagnation = config.stagnation_type(config.stagnation_config, self.reporters)
        self.reproduction = config.reproduction_type(config.reproduction_config, self.reporters, self.stagnation)
        self.species = config.species_set_type(config.species_set_config, self.reporters)
        self.generation = 0
        self.extinctions = 0
        self.population: dict[int, Any] = {}
        if not _restoring:
            with private_random(self.rng):
                self.population = self.reproduction.create_new(config.genome_type, config.genome_config,
                                                               config.pop_size)
                self.species.speciate(config, self.population, self.generation)
            sc = config.species_set_config
            sc.compatibility_threshold = self.control.adapt(sc.compatibility_threshold, len(self.species.species))

    def tell(self, fitness: dict[int, float]) -> None:
        for k, g in self.population.items():
            g.fitness = float(fitness[k])

    def reproduce(self) -> None:
        """Next generation (as in neat.Population.run, including reset_on_extinction)."""
        cfg = self.config
        with private_random(self.rng):
            self._fit_species_minimum()
            try:
                self.population = self.reproduction.reproduce(cfg, self.species, cfg.pop_size, self.generation)
            except RuntimeError as exc:  # neat-python reports config conflicts as RuntimeError
                raise UserError(f"NEAT: {' '.join(str(exc).split())}") from None
            if not self.species.species:
                self.extinctions += 1
                if not cfg.reset_on_extinction:
                    raise UserError("NEAT: every species went extinct; set reset_on_extinction = True "
                                    "or raise max_stagnation in [DefaultStagnation]")
                self.population = self.reproduction.create_new(cfg.genome_type, cfg.genome_config, cfg.pop_size)
            self.species.speciate(cfg, self.population, self.generation + 1)
        sc = cfg.species_set_config
        sc.compatibility_threshold = self.control.adapt(sc.compatibility_threshold, len(self.species.species))
        self.generation += 1

    def _fit_species_minimum(self) -> None:
        """Merge the weakest species into their nearest neighbours until every species can keep its minimum size.

        (neat-python never dissolves a species in speciation, so a small
        threshold could otherwise leave more species than pop_size allows.)
        """
        cfg = self.config
        rc = cfg.reproduction_config
        limit = max(1, cfg.pop_size // max(rc.min_species_size, rc.elitism, 1))
        sp = self.species.species
        if len(sp) <= limit:
            return
        gc = cfg.genome_config
        ranked = sorted(sp, key=lambda sid: (-max(m.fitness for m in sp[sid].members.values()), sid))
        keep = ranked[:limit]
        for sid in sorted(ranked[limit:]):
            for gid, g in sp.pop(sid).members.items():
                near = min(keep, key=lambda k: (sp[k].representative.distance(g, gc), k))
                sp[near].members[gid] = g
                self.species.genome_to_species[gid] = near

    @property
    def threshold(self) -> float:
        """The compatibility threshold the next speciation uses."""
        return float(self.config.species_set_config.compatibility_threshold)

    def species_sizes(self) -> dict[int, int]:
        return {sid: len(s.members) for sid, s in sorted(self.species.species.items())}

    def state(self) -> dict[str, Any]:
        """Plain snapshot: counters as ints (never by pickling the objects that own them)."""
        return {
            "generation": self.generation,
            "extinctions": self.extinctions,
            "population": self.population,
            "species": self.species.species,
            "genome_to_species": self.species.genome_to_species,
            "species_next": _peek(self.species.indexer),
            "genome_next": _peek(self.reproduction.genome_indexer),
            "node_next": _peek(self.config.genome_config.node_indexer),
            "ancestors": self.reproduction.ancestors,
            "innovation": (self.reproduction.innovation_tracker.global_counter,
                           dict(self.reproduction.innovation_tracker.generation_innovations)),
            "random": self.rng.getstate(),
            "compatibility_threshold": self.threshold,
        }

    @classmethod
    def from_state(cls, config: neat.Config, state: dict[str, Any],
                   control: SpeciesControl | None = None) -> "NeatAlgorithm":
        alg = cls(config, 0, control, _restoring=True)
        if "compatibility_threshold" in state:
            config.species_set_config.compatibility_threshold = float(state["compatibility_threshold"])
        alg.generation = int(state["generation"])
        alg.extinctions = int(state["extinctions"])
        alg.population = state["population"]
        alg.species.species = state["species"]
        alg.species.genome_to_species = state["genome_to_species"]
        alg.species.indexer = count(state["species_next"]) if state["species_next"] is not None else None
        alg.reproduction.genome_indexer = count(state["genome_next"])
        nn = state["node_next"]
        config.genome_config.node_indexer = count(nn) if nn is not None else None
        alg.reproduction.ancestors = state["ancestors"]
        tracker = alg.reproduction.innovation_tracker
        tracker.global_counter, gen_inn = state["innovation"]
        tracker.generation_innovations = dict(gen_inn)
        config.genome_config.innovation_tracker = tracker
        alg.rng.setstate(state["random"])
        n_in = {k for g in alg.population.values() for k in g.connections for k in k if k < 0}
        if n_in and min(n_in) < -config.genome_config.num_inputs:
            raise UserError("checkpoint genomes use more inputs than the NEAT config declares: resume with "
                            "the config the run started with")
        return alg
