"""The report's fixed-structure genetic algorithm (section 3.6.3, table 3), done right.

A population of weight vectors of one fixed MLP (:mod:`.network`); what the
network sees and what its outputs mean is the ``[GA]`` representation
(``inputs = full | seed | rising``, ``output = continuous | binary``,
:mod:`.representation`). Each generation:

- the best ``selection_percentile`` of the population form the parent pool;
  parents are drawn from it with probability proportional to fitness (shifted
  so the worst genome of the generation has weight zero; equal fitness ->
  uniform, so an all-zero generation is fine: the report's code crashed there);
- a child of two *distinct* parents (whenever the pool holds two) is their
  ``crossover_method``: ``uniform`` (each weight from either parent), ``average``
  (the mean of the two; the report's "mean" crossover returned a copy of parent
  two) or ``none`` (a copy of parent one); then each weight is perturbed with
  probability ``mutation_rate`` by a normal step of ``mutation_power`` (the
  report's code added one uniform +-0.25 scalar to a whole weight matrix);
- with ``elitist_enabled`` the best ``elite_count`` genomes pass unchanged
  (the report: one);
- with ``random_enabled`` a ``random_share`` of the population are fresh
  random genomes. The report describes newcomers as a minority; the report's code
  made 16 children, 183 newcomers and 1 elite of 200 (``random_share = 0.915``
  reproduces that split).

Table 3's starred parameters are ``crossover_method``, ``elitist_enabled`` and
``random_enabled`` (what ``swingbullet sweep`` varies for Table 4).

All randomness comes from one ``numpy.random.Generator`` (PCG64) seeded by the
run's seed; its state is part of the checkpoint.
"""

from __future__ import annotations

import configparser
import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..errors import UserError
from .best_doc import MAX_LAYERS, MAX_NODES, MAX_WEIGHTS
from .network import ACTIVATIONS, MLPSpec
from .representation import Representation

CROSSOVERS = ("uniform", "average", "none")

# The report's configuration names (table 3) accepted as aliases of ours.
_SEED_ALIASES = {
    "populationSize": "population_size", "hiddenLayers": "hidden_layers", "randomEnabled": "random_enabled",
    "mutationRate": "mutation_rate", "selectionPercentile": "selection_percentile",
    "crossoverMethod": "crossover_method", "elitistEnabled": "elitist_enabled",
}


MAX_WEIGHT_STD = 100.0  # weight units: beyond it every unit's input is |z| >> 10, so sigmoid / tanh only saturate;
# at 1e308 the products overflow (inf / NaN weights and fitness)


def _short(sizes: tuple[int, ...]) -> str:
    """A layer list for a message, cut after 8 entries."""
    return str(list(sizes)) if len(sizes) <= 8 else f"[{', '.join(map(str, sizes[:8]))}, ...] ({len(sizes)} layers)"


@dataclass(frozen=True)
class GAConfig:
    """``[GA]`` section of a GA config file (report table 3 defaults)."""
    population_size: int = 200  # genomes per generation
    hidden_layers: tuple[int, ...] = (25, 25)  # nodes per hidden layer (the report's [2, 25]: two layers of 25)
    hidden_activation: str = "sigmoid"  # the report: sigmoid
    output_activation: str = "tanh"  # outputs in [-1, 1] = the action range
    weight_init_std: float = 1.0  # standard deviation of initial / newcomer weights
    mutation_rate: float = 0.005  # probability that one weight is perturbed
    mutation_power: float = 0.5  # standard deviation of a perturbation
    selection_percentile: float = 0.05  # share of the population in the parent pool, (0, 1]
    crossover_method: str = "average"  # uniform | average | none
    elitist_enabled: bool = True  # best genomes pass unchanged
    elite_count: int = 1  # how many (with elitist_enabled)
    random_enabled: bool = True  # insert random newcomers
    random_share: float = 0.25  # share of the population that are newcomers
    inputs: str = "full"  # full | seed | rising (representation.py)
    seed_scale: str = "unit"  # seed inputs: radians | unit
    output: str = "continuous"  # continuous | binary
    binary_read: str = "sign"  # binary output: sign (one output) | argmax (two, the report's)

    def __post_init__(self) -> None:
        if not 2 <= self.population_size <= 100_000:
            raise UserError(f"[GA] population_size must be between 2 and 100000, got {self.population_size}")
        if any(h < 1 for h in self.hidden_layers):
            raise UserError(f"[GA] hidden_layers must be positive sizes, got {list(self.hidden_layers)}")
        if len(self.hidden_layers) > MAX_LAYERS - 2 or any(h > MAX_NODES for h in self.hidden_layers):
            raise UserError(f"[GA] hidden_layers must be at most {MAX_LAYERS - 2} layers of 1 to {MAX_NODES} "
                            f"nodes (the bounds best.json is read with), got {_short(self.hidden_layers)}")
        hh = self.hidden_layers
        if sum(a * b + b for a, b in zip(hh, hh[1:])) > MAX_WEIGHTS:
            raise UserError(f"[GA] hidden_layers {_short(hh)} give more than {MAX_WEIGHTS} weights "
                            f"(the bound best.json is read with): use fewer or smaller layers")
        for name in ("mutation_rate", "random_share"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise UserError(f"[GA] {name} must be in [0, 1], got {v}")
        if not 0.0 < self.selection_percentile <= 1.0:
            raise UserError(f"[GA] selection_percentile must be in (0, 1], got {self.selection_percentile}")
        if self.crossover_method not in CROSSOVERS:
            raise UserError(f"[GA] crossover_method must be one of {', '.join(CROSSOVERS)}, "
                            f"got {self.crossover_method!r}")
        for a in (self.hidden_activation, self.output_activation):
            if a not in ACTIVATIONS:
                raise UserError(f"[GA] unknown activation {a!r}: choose one of {', '.join(ACTIVATIONS)}")
        for name, low in (("weight_init_std", 0.0), ("mutation_power", 0.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and (v > low if name == "weight_init_std" else v >= low) and v <= MAX_WEIGHT_STD):
                raise UserError(f"[GA] {name} must be {'above' if name == 'weight_init_std' else 'at least'} 0 and "
                                f"at most {MAX_WEIGHT_STD:g} (a weight's standard deviation: at {MAX_WEIGHT_STD:g} "
                                f"every sigmoid / tanh unit is saturated already), got {v}")
        self.representation  # validates inputs / seed_scale / output / binary_read
        if self.elite_count < 0 or self.n_elite + self.n_random >= self.population_size:
            raise UserError(f"[GA] elites ({self.n_elite}) + newcomers ({self.n_random}) leave no room for "
                            f"children in a population of {self.population_size}")

    @property
    def n_elite(self) -> int:
        return self.elite_count if self.elitist_enabled else 0

    @property
    def n_random(self) -> int:
        return int(round(self.random_share * self.population_size)) if self.random_enabled else 0

    @property
    def pool_size(self) -> int:
        return max(1, int(math.ceil(self.selection_percentile * self.population_size)))

    @classmethod
    def from_section(cls, section: configparser.SectionProxy, where: str) -> "GAConfig":
        """Parse ``[GA]``; unknown keys and bad values raise UserError naming the file."""
        known = {f.name: f for f in fields(cls)}
        kw: dict[str, Any] = {}
        for raw_key in section:
            key = _SEED_ALIASES.get(raw_key, raw_key)
            # configparser lower-cases keys: map the report's camelCase too
            key = {k.lower(): v for k, v in _SEED_ALIASES.items()}.get(key, key)
            if key not in known:
                raise UserError(f"{where}: unknown key {raw_key!r} in [GA] (known: {', '.join(known)})")
            text = section[raw_key].strip()
            default = known[key].default
            try:
                if isinstance(default, bool):
                    kw[key] = section.getboolean(raw_key)
                elif isinstance(default, int):
                    kw[key] = int(text)
                elif isinstance(default, float):
                    kw[key] = float(text)
                elif isinstance(default, tuple):
                    kw[key] = tuple(int(x) for x in text.replace(",", " ").replace("[", " ")
                                    .replace("]", " ").split())
                else:
                    kw[key] = text
            except ValueError:
                raise UserError(f"{where}: [GA] {raw_key} = {text!r} is not a valid "
                                f"{type(default).__name__}") from None
        return cls(**kw)

    @property
    def representation(self) -> Representation:
        return Representation(self.inputs, self.seed_scale, self.output, self.binary_read)

    def mlp(self, n_observations: int, n_actions: int) -> MLPSpec:
        """The network for a world with ``n_observations`` and ``n_actions`` under this representation."""
        rep = self.representation
        return MLPSpec((rep.n_inputs(n_observations), *self.hidden_layers, rep.n_outputs(n_actions)),
                       self.hidden_activation, self.output_activation)


class GeneticAlgorithm:
    """Population state and reproduction of the fixed-structure GA.

    ``population`` maps genome key -> weight vector. ``reproduce(fitness)``
    replaces it with the next generation. ``state()`` / ``from_state`` give a
    picklable snapshot (numpy arrays, ints and the generator state).
    """

    def __init__(self, config: GAConfig, spec: MLPSpec, seed: int) -> None:
        self.config = config
        self.spec = spec
        self.rng = np.random.Generator(np.random.PCG64(seed))
        self.next_key = 0
        self.population: dict[int, np.ndarray] = {}
        for _ in range(config.population_size):
            self._add(self._random())

    def _random(self) -> np.ndarray:
        return self.rng.normal(0.0, self.config.weight_init_std, self.spec.n_weights)

    def _add(self, w: np.ndarray, key: int | None = None) -> None:
        if key is None:
            key, self.next_key = self.next_key, self.next_key + 1
        self.population[key] = w

    def _select(self, pool: list[int], fit: dict[int, float], lowest: float, count: int) -> np.ndarray:
        f = np.array([fit[k] for k in pool], dtype=float) - lowest
        total = f.sum()
        if not np.isfinite(total) or total <= 0.0:
            p = np.full(len(pool), 1.0 / len(pool))
        else:
            p = f / total
        return self.rng.choice(len(pool), size=count, p=p)

    def reproduce(self, fitness: dict[int, float]) -> None:
        """Build the next generation from ``fitness`` (key -> fitness of the current population)."""
        cfg = self.config
        keys = list(self.population)
        order = sorted(keys, key=lambda k: (-fitness[k], keys.index(k)))  # stable: ties by position
        lowest = min(fitness[k] for k in keys)
        pool = order[: max(cfg.pool_size, 2 if cfg.crossover_method != "none" and len(order) > 1 else 1)]
        old = self.population
        self.population = {}
        for k in order[: cfg.n_elite]:
            self._add(old[k], key=k)
        n_children = cfg.population_size - cfg.n_elite - cfg.n_random
        for _ in range(n_children):
            a, b = self._select(pool, fitness, lowest, 2)
            if len(pool) > 1 and b == a:  # two different parents when the pool allows it
                b = (a + 1 + int(self.rng.integers(len(pool) - 1))) % len(pool)
            pa, pb = old[pool[a]], old[pool[b]]
            if cfg.crossover_method == "uniform":
                child = np.where(self.rng.random(pa.size) < 0.5, pa, pb)
            elif cfg.crossover_method == "average":
                child = 0.5 * (pa + pb)
            else:
                child = pa.copy()
            mask = self.rng.random(child.size) < cfg.mutation_rate
            child[mask] += self.rng.normal(0.0, cfg.mutation_power, int(mask.sum()))
            self._add(child)
        for _ in range(cfg.n_random):
            self._add(self._random())

    def state(self) -> dict[str, Any]:
        return {"next_key": self.next_key, "population": {k: v.copy() for k, v in self.population.items()},
                "rng": self.rng.bit_generator.state}

    @classmethod
    def from_state(cls, config: GAConfig, spec: MLPSpec, state: dict[str, Any]) -> "GeneticAlgorithm":
        ga = cls.__new__(cls)
        ga.config, ga.spec = config, spec
        ga.rng = np.random.Generator(np.random.PCG64())
        ga.rng.bit_generator.state = state["rng"]
        ga.next_key = int(state["next_key"])
        ga.population = {int(k): np.asarray(v, dtype=float) for k, v in state["population"].items()}
        for w in ga.population.values():
            if w.shape != (spec.n_weights,):
                raise UserError(f"checkpoint genomes have {w.size} weights but the GA config's network "
                                f"needs {spec.n_weights}: resume with the config the run started with")
        return ga
