"""The numbers of a neat-python config, checked before a run starts (neat-python checks only their types).

As the GA's ``[GA]`` checks (:class:`~swingbullet.evolution.ga.GAConfig`): every number
finite; mutation rates and probabilities in [0, 1]; standard deviations, mutation powers,
distance coefficients non-negative and the compatibility threshold positive; each gene
attribute's ``min_value`` <= ``max_value``; and no magnitude above :data:`MAX_MAGNITUDE`
(a weight of 1e308 overflows the first activation). Each failure is one
:class:`~swingbullet.errors.UserError` naming the file, the section and the key.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from ..errors import UserError

MAX_MAGNITUDE = 1.0e6  # |value| of a gene attribute's bounds, means, stdevs and powers (the shipped ones are <= 30)
GENE_ATTRIBUTES = ("bias", "response", "weight", "time_constant")


def check_neat_numbers(config: Any, where: str) -> None:
    """Refuse impossible or absurd numbers in a loaded ``neat.Config``; UserError naming section and key."""
    sections = (("NEAT", config), ("DefaultGenome", config.genome_config),
                ("DefaultSpeciesSet", config.species_set_config),
                ("DefaultStagnation", config.stagnation_config),
                ("DefaultReproduction", config.reproduction_config))
    for section, obj in sections:
        for key, value in vars(obj).items():
            if isinstance(value, float):
                _check(where, section, key, value)
    for section, obj, key, least in (("DefaultStagnation", config.stagnation_config, "max_stagnation", 1),
                                     ("DefaultStagnation", config.stagnation_config, "species_elitism", 0),
                                     ("DefaultReproduction", config.reproduction_config, "elitism", 0),
                                     ("DefaultReproduction", config.reproduction_config, "min_species_size", 1)):
        value = getattr(obj, key)
        if value < least:
            raise UserError(f"{where}: [{section}] {key} must be at least {least}, got {value}")


def check_gene_bounds(genome: Mapping[str, str], where: str) -> None:
    """Each gene attribute's ``min_value`` <= ``max_value`` in the raw ``[DefaultGenome]`` section (neat-python's
    own message for this is the unformatted 'Invalid min/max configuration for {self.name}')."""
    for attr in GENE_ATTRIBUTES:
        try:
            lo, hi = float(genome[f"{attr}_min_value"]), float(genome[f"{attr}_max_value"])
        except (KeyError, ValueError):
            continue  # neat-python names a missing or ill-typed key itself
        if lo > hi:
            raise UserError(f"{where}: [DefaultGenome] {attr}_min_value = {lo:g} is above {attr}_max_value = "
                            f"{hi:g}: give min <= max")


def _check(where: str, section: str, key: str, value: float) -> None:
    """One float of ``[section] key``: finite, and in the range its name says."""
    name = f"{where}: [{section}] {key}"
    if not math.isfinite(value):
        raise UserError(f"{name} must be a finite number, got {value}")
    if key.endswith(("_rate", "_prob")) or key == "survival_threshold":
        lo = -1.0 if key.startswith("enabled_rate_to_") else 0.0  # added to enabled_mutate_rate
        if not lo <= value <= 1.0:
            raise UserError(f"{name} must be in [{lo:g}, 1] (a probability), got {value:g}")
        return
    if key == "fitness_threshold":
        return  # any finite number: a fitness to stop at
    if key == "compatibility_threshold" and not value > 0:
        raise UserError(f"{name} must be positive (a genomic distance), got {value:g}")
    if key.endswith(("_stdev", "_power", "_coefficient")) and value < 0:
        raise UserError(f"{name} must not be negative, got {value:g}")
    if abs(value) > MAX_MAGNITUDE:
        raise UserError(f"{name} = {value:g} is beyond +-{MAX_MAGNITUDE:g}: an absurd magnitude for a "
                        f"network (the shipped configs use at most 30)")
