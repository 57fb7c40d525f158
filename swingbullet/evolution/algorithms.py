"""The two evolution algorithms behind one interface, so the generation loop never asks which it runs.

An :class:`Algorithm` offers:

- ``generation``: the generation whose genomes ``tasks()`` returns;
- ``tasks() -> [(key, payload)]``: the genomes to evaluate (payload: what a
  worker needs to build the network);
- ``species() -> {species id: size} | None``: the current speciation (NEAT);
- ``tell(fitness)``: give every genome its fitness and make the next generation;
- ``state() -> dict`` / ``make_algorithm(..., state=...)``: checkpoint and restore;
- ``describe(key, payload) -> (best.json network dict, best.pkl object)``;
- ``make_controller(payload, blocks)``: the genome as a controller, with the run's input / output
  blocks (``representation.io_blocks``), exactly as the evaluator builds it.
"""

from __future__ import annotations

from typing import Any, Protocol

from ..errors import UserError
from .genome_io import mlp_network_dict, neat_network_dict
from .run_config import RunConfig


class Algorithm(Protocol):
    name: str
    generation: int

    def tasks(self) -> list[tuple[int, Any]]: ...
    def species(self) -> dict[int, int] | None: ...
    def tell(self, fitness: dict[int, float]) -> None: ...
    def state(self) -> dict[str, Any]: ...
    def describe(self, key: int, payload: Any) -> tuple[dict[str, Any], Any]: ...
    def make_controller(self, payload: Any, blocks: tuple[dict, dict]) -> Any: ...
    def eval_network(self) -> dict | None: ...


class GAAlgorithm:
    """The fixed-structure MLP genetic algorithm (:mod:`.ga`)."""
    name = "ga"

    def __init__(self, rc: RunConfig, io: dict[str, Any], seed: int, state: dict | None) -> None:
        from .ga import GeneticAlgorithm
        if rc.ga is None:
            raise UserError(f"{rc.path}: a GA run needs a [GA] section")
        self.spec = rc.ga.mlp(len(io["inputs"]), len(io["outputs"]))
        self.alg = (GeneticAlgorithm.from_state(rc.ga, self.spec, state["ga"]) if state
                    else GeneticAlgorithm(rc.ga, self.spec, seed))
        self.generation = int(state["generation"]) if state else 0

    def tasks(self) -> list[tuple[int, Any]]:
        return list(self.alg.population.items())

    def species(self) -> None:
        return None

    def tell(self, fitness: dict[int, float]) -> None:
        self.alg.reproduce(fitness)
        self.generation += 1

    def state(self) -> dict[str, Any]:
        return {"generation": self.generation, "ga": self.alg.state()}

    def describe(self, key: int, payload: Any) -> tuple[dict[str, Any], Any]:
        return mlp_network_dict(self.spec, payload), {"weights": payload, "mlp": self.spec.as_dict()}

    def make_controller(self, payload: Any, blocks: tuple[dict, dict]) -> Any:
        from .network import MLP
        from .representation import controller_from_blocks
        return controller_from_blocks(MLP(self.spec, payload), *blocks)

    def eval_network(self) -> dict:
        """What workers need to build the networks (the MLP layout)."""
        return self.spec.as_dict()


class NEATAlgorithm:
    """neat-python, stepped deterministically (:mod:`.neat_run`)."""
    name = "neat"

    def __init__(self, rc: RunConfig, io: dict[str, Any], seed: int, state: dict | None) -> None:
        from .neat_run import NeatAlgorithm, check_io, load_neat_config
        self.network = rc.network
        self.config = load_neat_config(rc.neat_text or "", where=rc.path)
        net_in, net_out = io["blocks"][0]["network_names"], io["blocks"][1]["network_names"]  # representation's
        check_io(self.config, len(net_in), len(net_out), rc.model, rc.path, tuple(net_in), tuple(net_out))
        control = rc.species_control
        self.alg = (NeatAlgorithm.from_state(self.config, state["neat"], control) if state
                    else NeatAlgorithm(self.config, seed, control))

    @property
    def generation(self) -> int:
        return self.alg.generation

    def tasks(self) -> list[tuple[int, Any]]:
        return list(self.alg.population.items())

    def species(self) -> dict[int, int]:
        return self.alg.species_sizes()

    def tell(self, fitness: dict[int, float]) -> None:
        self.alg.tell(fitness)
        self.alg.reproduce()

    def state(self) -> dict[str, Any]:
        return {"generation": self.alg.generation, "neat": self.alg.state()}

    def describe(self, key: int, payload: Any) -> tuple[dict[str, Any], Any]:
        return neat_network_dict(payload, self.config, self.network), payload

    def make_controller(self, payload: Any, blocks: tuple[dict, dict]) -> Any:
        from .neat_run import make_network
        from .representation import controller_from_blocks
        return controller_from_blocks(make_network(payload, self.config, self.network), *blocks, list_input=True)

    def eval_network(self) -> None:
        return None


ALGORITHMS: dict[str, type] = {"ga": GAAlgorithm, "neat": NEATAlgorithm}


def register(name: str, cls: type) -> None:
    """Add an algorithm (a class with the :class:`Algorithm` methods and a ``(rc, io, seed, state)`` constructor)."""
    ALGORITHMS[name] = cls


def make_algorithm(rc: RunConfig, io: dict[str, Any], seed: int, state: dict | None = None) -> Algorithm:
    """The algorithm of ``rc`` for a model with ``io``'s inputs and outputs, fresh or from a checkpoint ``state``."""
    try:
        cls = ALGORITHMS[rc.algo]
    except KeyError:
        raise UserError(f"unknown algorithm {rc.algo!r}: choose one of {', '.join(ALGORITHMS)}") from None
    return cls(rc, io, seed, state)


__all__ = ["ALGORITHMS", "Algorithm", "GAAlgorithm", "NEATAlgorithm", "make_algorithm", "register"]
