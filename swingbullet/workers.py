"""How many local processes a command may start (at least 1, at most a few per core), and their lifetime.

More worker processes than cores only adds start-up time and memory on one machine; a
mistyped ``--workers 100000`` would otherwise fork until the machine stalls. Spreading over
more machines is what ``--cluster`` (Dask) is for. A worker process ends with the command that
started it (:func:`exit_with_parent`), even when that one is killed with ``kill -9``.
"""

from __future__ import annotations

import os
import threading
import time

from .errors import UserError

PER_CORE = 4  # local worker processes allowed per core
PARENT_POLL_S = 0.5  # s: how often a worker checks that the process that started it is alive


def max_local_workers() -> int:
    """The most local worker processes a command starts on this machine (``PER_CORE`` x cores)."""
    return PER_CORE * (os.cpu_count() or 1)


def check_workers(n: int | None, flag: str = "--workers", cluster: bool = True, api: str | None = None) -> int | None:
    """``n`` unchanged when it is None (the default: every core) or 1..``max_local_workers()``;
    else a UserError naming ``flag`` and the range (and ``--cluster`` where the command has it).

    ``api``: ``flag`` in the Python API's words, written right before the number (``workers=``); None: the
    command line's words only."""
    if n is None:
        return None
    top = max_local_workers()
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise UserError(f"{flag} must be at least 1, got {n!r}", api=None if api is None else
                        f"{api}{n!r}: give at least 1")
    if n > top:
        said = (f" is more than {PER_CORE} processes per core on this machine ({os.cpu_count() or 1} cores): "
                f"give 1 to {top}")
        raise UserError(f"{flag} {n}{said}" + (", or --cluster ADDRESS to use more machines" if cluster else ""),
                        api=None if api is None else
                        f"{api}{n}{said}" + (", or cluster=ADDRESS to use more machines" if cluster else ""))
    return n


def exit_with_parent(parent_pid: int, poll_s: float = PARENT_POLL_S) -> None:
    """In a worker process: end this process (exit code 1) within ``poll_s`` s once ``parent_pid`` is gone.

    A daemon thread polls ``os.getppid()``: an orphan is re-parented (to init or a subreaper), so its
    parent pid changes when the parent dies by any means, SIGKILL included, where no cleanup runs.
    (prctl's PR_SET_PDEATHSIG is Linux only and fires when the parent's *thread* ends.)
    """
    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(poll_s)
        os._exit(1)  # no cleanup to run: the results would go to a parent that is gone
    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


__all__ = ["PER_CORE", "max_local_workers", "check_workers", "exit_with_parent"]
