"""How many local processes a command may start: at least 1, at most a few per core.

More worker processes than cores only adds start-up time and memory on one machine; a
mistyped ``--workers 100000`` would otherwise fork until the machine stalls. Spreading over
more machines is what ``--cluster`` (Dask) is for.
"""

from __future__ import annotations

import os

from .errors import UserError

PER_CORE = 4  # local worker processes allowed per core


def max_local_workers() -> int:
    """The most local worker processes a command starts on this machine (``PER_CORE`` x cores)."""
    return PER_CORE * (os.cpu_count() or 1)


def check_workers(n: int | None, flag: str = "--workers", cluster: bool = True) -> int | None:
    """``n`` unchanged when it is None (the default: every core) or 1..``max_local_workers()``;
    else a UserError naming ``flag`` and the range (and ``--cluster`` where the command has it)."""
    if n is None:
        return None
    top = max_local_workers()
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise UserError(f"{flag} must be at least 1, got {n!r}")
    if n > top:
        raise UserError(f"{flag} {n} is more than {PER_CORE} processes per core on this machine "
                        f"({os.cpu_count() or 1} cores): give 1 to {top}"
                        + (", or --cluster ADDRESS to use more machines" if cluster else ""))
    return n


__all__ = ["PER_CORE", "max_local_workers", "check_workers"]
