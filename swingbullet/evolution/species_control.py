"""NEAT species arithmetic that cannot end a run: exact spawn counts and a bounded species count.

neat-python 2.0.0 ends a run with "Internal error adjusting spawn counts: could
not match pop_size=... with min_species_size=..." whenever the offspring counts
it computed overshoot the population by more than one per species: its
``DefaultReproduction._adjust_spawn_exact`` stops after one pass over the
species even when more of them could still give up a genome.
:func:`adjust_spawn_exact` is the same rule (take from the largest species
first, add to the smallest first, never below the minimum) carried on until the
total is exact; it fails only when ``species x minimum > pop_size``, which the
threshold control below prevents.

The species count is kept near ``target_species`` by adapting the
compatibility threshold after each speciation (as rtNEAT does: Stanley, Bryant &
Miikkulainen 2005, IEEE Trans. Evol. Comput. 9(6), 653; the original NEAT of
Stanley & Miikkulainen 2002 fixes it by hand): one ``threshold_step`` up when there are
more species than the target, one step down when fewer, within
[``threshold_min``, ``threshold_max``]. Before reproduction, if the species could
not all keep their minimum size, the threshold is raised and the population
re-speciated until they can. Everything is arithmetic on the run's own state
(the threshold is in the checkpoint), so one seed still gives one run.

Config: the ``[SpeciesControl]`` section of a NEAT config file (optional;
without it the threshold is fixed as neat-python has it, but spawn counts are
still exact).
"""

from __future__ import annotations

import configparser
from dataclasses import dataclass, fields
from typing import Any

from ..errors import UserError


@dataclass(frozen=True)
class SpeciesControl:
    """``[SpeciesControl]``: target species count and how the compatibility threshold moves."""
    target_species: int = 0  # species wanted; 0 = fixed threshold (neat-python's behaviour)
    threshold_step: float = 0.3  # change of the compatibility threshold per generation
    threshold_min: float = 0.3  # lowest threshold
    threshold_max: float = 100.0  # highest threshold

    def __post_init__(self) -> None:
        if self.target_species < 0:
            raise UserError(f"[SpeciesControl] target_species must be >= 0, got {self.target_species}")
        if not 0 < self.threshold_min <= self.threshold_max or self.threshold_step < 0:
            raise UserError("[SpeciesControl] needs 0 < threshold_min <= threshold_max and threshold_step >= 0")

    @classmethod
    def from_section(cls, section: configparser.SectionProxy | None, where: str) -> "SpeciesControl":
        if section is None:
            return cls()
        known = {f.name: f for f in fields(cls)}
        kw: dict[str, Any] = {}
        for key in section:
            if key not in known:
                raise UserError(f"{where}: unknown key {key!r} in [SpeciesControl] (known: {', '.join(known)})")
            text = section[key].strip()
            try:
                kw[key] = int(text) if known[key].type in (int, "int") else float(text)
            except ValueError:
                raise UserError(f"{where}: [SpeciesControl] {key} = {text!r} is not a number") from None
        return cls(**kw)

    def adapt(self, threshold: float, n_species: int) -> float:
        """The next generation's compatibility threshold given this generation's species count."""
        if self.target_species <= 0:
            return threshold
        if n_species > self.target_species:
            threshold += self.threshold_step
        elif n_species < self.target_species:
            threshold -= self.threshold_step
        return min(self.threshold_max, max(self.threshold_min, threshold))


def adjust_spawn_exact(spawn_amounts: list[int], pop_size: int, min_species_size: int) -> list[int]:
    """Per-species offspring counts summing exactly to ``pop_size``, none below ``min_species_size``.

    Removes from the largest species first and adds to the smallest first (as
    neat-python intends), round after round until the total is exact. Raises
    RuntimeError only when ``len(spawn_amounts) * min_species_size > pop_size``.
    """
    spawn = [max(int(s), min_species_size) for s in spawn_amounts]
    if len(spawn) * min_species_size > pop_size:
        raise RuntimeError(f"population size {pop_size} is less than {len(spawn)} species x "
                           f"min_species_size {min_species_size}")
    diff = pop_size - sum(spawn)
    while diff != 0:
        if diff > 0:
            order = sorted(range(len(spawn)), key=lambda i: (spawn[i], i))
            for i in order[:diff]:
                spawn[i] += 1
            diff = pop_size - sum(spawn)
        else:
            order = sorted(range(len(spawn)), key=lambda i: (-spawn[i], i))
            can = [i for i in order if spawn[i] > min_species_size]
            for i in can[:-diff]:
                spawn[i] -= 1
            diff = pop_size - sum(spawn)
    return spawn
