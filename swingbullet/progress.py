"""Where a long job stands: tqdm bars on a terminal, one log line per generation otherwise."""

from __future__ import annotations

import logging
import os
import sys
import time
from contextlib import ExitStack, contextmanager
from typing import Any, Iterator

from tqdm import tqdm

log = logging.getLogger("swingbullet.progress")


def bars_wanted() -> bool:
    """Bars when stderr is a terminal (or SWINGBULLET_PROGRESS=1); log lines when it is a file or pipe."""
    if os.environ.get("SWINGBULLET_PROGRESS") == "1":
        return True
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


@contextmanager
def progress_bar(total: int, desc: str, unit: str = "it") -> Iterator[tqdm]:
    """A tqdm bar; shown on a terminal, or always when SWINGBULLET_PROGRESS=1."""
    force = os.environ.get("SWINGBULLET_PROGRESS") == "1"
    bar = tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
               disable=False if force else None, mininterval=0.5)
    try:
        yield bar
    finally:
        bar.close()


def _duration(s: float) -> str:
    if not s == s or s < 0:  # nan
        return "?"
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


class Progress:
    """Progress of an evolution: generation and evaluation bars, or a log line per generation.

    The bars are created when the run starts (after its start line), so the
    start line is never drawn over. ``callbacks(cls)`` returns the runner's
    callbacks object built with ``cls`` (the runner's ``Callbacks``).
    """

    def __init__(self) -> None:
        self.bars = bars_wanted()
        self._stack = ExitStack()
        self._gbar: Any = None
        self._ebar: Any = None
        self._first = self._last = 0
        self._t_start = self._t_gen = 0.0
        self._n = 0
        self._done = 0

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: object) -> None:
        self._stack.close()

    def start(self, first: int, last: int) -> None:
        self._first, self._last = first, last
        self._t_start = time.perf_counter()
        if self.bars:
            self._gbar = self._stack.enter_context(progress_bar(last, "generations", unit="gen"))
            self._gbar.update(first)
            self._ebar = self._stack.enter_context(progress_bar(0, "evaluations", unit="ev"))

    def generation_start(self, gen: int, n: int) -> None:
        self._t_gen, self._n = time.perf_counter(), n
        if self._ebar is not None:
            self._ebar.reset(total=n)
            self._ebar.set_description(f"generation {gen}")

    def evaluation(self, n: int) -> None:
        if self._ebar is not None:
            self._ebar.update(n)

    def generation_end(self, row: dict[str, Any]) -> None:
        self._done += 1
        if self._gbar is not None:
            self._gbar.update(1)
            self._gbar.set_postfix(best=f"{row['best_fitness']:.4g}", mean=f"{row['mean_fitness']:.4g}")
            return
        now = time.perf_counter()
        wall = now - self._t_gen
        per_gen = (now - self._t_start) / self._done
        left = (self._last - row["generation"] - 1) * per_gen
        species = f", {row['species']} species" if "species" in row else ""
        log.info("generation %d/%d: best %.6g, mean %.6g%s, %.3g evaluations/s, about %s left",
                 row["generation"] + 1, self._last, row["best_fitness"], row["mean_fitness"], species,
                 self._n / wall if wall > 0 else float("nan"), _duration(left))

    def callbacks(self, cls: Any) -> Any:
        return cls(start=self.start, generation_start=self.generation_start, evaluation=self.evaluation,
                   generation_end=self.generation_end)
