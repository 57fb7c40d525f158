"""Exceptions that reach the user as one clear line (exit code 2).

A :class:`UserError` raised by code the command line and the Python API share can carry two wordings
of one check: the command line's (``--out DIR ... add --resume``) and the API's (``out='DIR' ... pass
resume=True``). ``str(error)`` gives the API's unless the command line is reporting
(:func:`command_line_wording`, which ``swingbullet.cli.main`` and the tools' error reporting enter).
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

_cli_depth = 0  # > 0 while the command line runs a command or reports an error


@contextmanager
def command_line_wording() -> Iterator[None]:
    """Within this block a UserError reads in the command line's words (options, not keyword arguments)."""
    global _cli_depth
    _cli_depth += 1
    try:
        yield
    finally:
        _cli_depth -= 1


class UserError(Exception):
    """Bad input: a message that says what is wrong and what to do.

    ``api``: the same message in the Python API's words, when the command line's names options
    (``--resume``) that a Python caller gives as keyword arguments (``resume=True``)."""

    def __init__(self, message: str = "", api: str | None = None) -> None:
        super().__init__(message)
        self.api = api

    def __reduce__(self):  # keep the API's wording across processes (a worker's error reaches the parent)
        if getattr(self, "api", None) is None:
            return super().__reduce__()
        return (_rebuild, (type(self), self.args, self.api))

    @property
    def cli(self) -> str:
        """The command line's wording."""
        return str(self.args[0]) if self.args else ""

    def __str__(self) -> str:
        api = getattr(self, "api", None)
        if api is not None and _cli_depth == 0:
            return api
        return super().__str__()


def _rebuild(cls: type, args: tuple, api: str | None) -> UserError:
    exc = cls.__new__(cls)
    Exception.__init__(exc, *args)
    exc.api = api
    return exc


class SimulationBlowup(RuntimeError):
    """The physics produced NaN/inf or a constraint came apart."""


class EpisodeStopped(Exception):
    """The user asked a running episode to stop (``q`` in the GUI); what was recorded is kept."""
