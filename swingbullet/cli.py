"""Command-line entry point: ``swingbullet COMMAND ...``.

Each command lives in its own module under ``swingbullet.commands`` with two
functions: ``add_parser(subparsers)`` and ``run(args) -> int``. This module only
dispatches and maps every failure to one line on stderr: bad input and expected
failures (:class:`UserError`, ``OSError``, ``ValueError``, ``OverflowError``,
``MemoryError``, ``UnicodeDecodeError``, ``pybullet.error``) exit with code 2; an
unexpected exception exits with code 1 and suggests ``--debug``, which shows its
traceback instead.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import logging
import os
import re
import select
import sys
from pathlib import Path

from . import __version__
from .errors import UserError, command_line_wording
from .helptext import clean_parser

# (command, module) in the order ``--help`` lists them.
COMMANDS: tuple[tuple[str, str], ...] = (
    ("simulate", "swingbullet.commands.simulate"),
    ("params", "swingbullet.commands.params"),
    ("model", "swingbullet.commands.model"),
    ("urdf", "swingbullet.commands.urdf"),
    ("evolve", "swingbullet.commands.evolve"),
    ("sweep", "swingbullet.commands.sweep"),
    ("train", "swingbullet.commands.train"),
    ("validate", "swingbullet.commands.validate"),
    ("inspect", "swingbullet.commands.inspect"),
    ("replay", "swingbullet.commands.replay"),
    ("compare", "swingbullet.commands.compare"),
    ("export", "swingbullet.commands.export"),
    ("reproduce", "swingbullet.commands.reproduce"),
    ("pareto", "swingbullet.commands.pareto"),
)


# a negative number in any float notation: argparse's own test (-1, -1.5) misses -1e3, -1E-2, -inf, -nan
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit code 2, and reads ``-1e3``, ``-inf`` and
    ``-nan`` as values (so an option's type check gives its own message), as it reads ``-1``."""

    def _parse_optional(self, arg_string: str):  # argparse's hook deciding "option or value"
        if _NEGATIVE_NUMBER.match(arg_string) and arg_string not in self._option_string_actions \
                and not self._has_negative_number_optionals:
            return None  # a value
        return super()._parse_optional(arg_string)

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"swingbullet: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="swingbullet", description=(
        "Simulate, evolve and analyse a person pumping a playground swing in PyBullet."))
    parser.add_argument("--version", action="version", version=f"swingbullet {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    parser.add_argument("--debug", action="store_true",
                        help="on an unexpected error, show the Python traceback instead of one line")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, modname in COMMANDS:
        importlib.import_module(modname).add_parser(sub)
    clean_parser(parser)  # the commands' docstrings are reStructuredText; --help is plain text
    _refuse_empty_paths(parser)
    return parser


_PATH_DESTS = ("out", "json", "gif", "video", "csv")  # string options that name a file or directory


def _nonempty(text: str) -> str:
    """argparse type of path options: an empty path would silently mean the working directory."""
    if not text.strip():
        raise argparse.ArgumentTypeError("the path is empty: give a file or directory name")
    return text


def _nonempty_path(text: str) -> Path:
    return Path(_nonempty(text))


def _refuse_empty_paths(parser: argparse.ArgumentParser) -> None:
    """Give every ``type=Path`` option of ``parser`` and its sub-commands the non-empty check (in place)."""
    for action in parser._actions:  # argparse keeps no public list of a parser's actions
        if action.type is Path:
            action.type = _nonempty_path
        elif action.type is None and action.option_strings and action.dest in _PATH_DESTS and action.nargs is None:
            action.type = _nonempty
        if isinstance(action, argparse._SubParsersAction):
            for subparser in action.choices.values():
                _refuse_empty_paths(subparser)


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the process exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help / --version (0) or a usage error, already reported in one line (2)
        return exc.code if isinstance(exc.code, int) else 2
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(message)s", stream=sys.stderr, force=True)
    real_stdout = sys.stdout
    if real_stdout is None:  # fd 1 closed (`cmd >&-`): Python gives no stdout; what would be printed is dropped
        real_stdout = sys.stdout = open(os.devnull, "w")
    sys.stdout = _NamedStdout(real_stdout)
    try:
        with command_line_wording():  # a shared check's error names the options, not the API's arguments
            code = int(args.func(args))
        sys.stdout.flush()  # what is still buffered fails here (a full disk), not unreported at exit
        return code
    except BrokenPipeError:
        if _stdout_closed():  # e.g. `swingbullet params | head -1`: the reader left; end quietly, as cat does
            return 141  # 128 + SIGPIPE, the shell's code for a pipe closed by its reader
        return report_error("swingbullet", BrokenPipeError(errno.EPIPE, "Broken pipe"))
    except KeyboardInterrupt:
        print("swingbullet: interrupted" + _resume_hint(args), file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place every failure becomes one line
        if args.debug and not isinstance(exc, UserError):
            raise
        return report_error("swingbullet", exc)
    finally:
        sys.stdout = real_stdout


def _resume_hint(args: argparse.Namespace) -> str:
    """After Ctrl-C: how to continue, for a command with --resume whose --out already holds something."""
    out = getattr(args, "out", None)
    if not hasattr(args, "resume") or out is None:
        return ""
    try:
        started = Path(out).is_dir() and any(Path(out).iterdir())
    except OSError:
        return ""
    return " (repeat the command with --resume to continue)" if started else ""


class _NamedStdout:
    """``sys.stdout`` while a command runs: a failed write names standard output (``> /dev/full``)."""

    def __init__(self, stream) -> None:
        self._stream = stream

    def _named(self, exc: OSError) -> OSError:
        if not exc.filename:
            exc.filename = "standard output"
        return exc

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise self._named(exc)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as exc:
            raise self._named(exc)

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


def _stdout_closed() -> bool:
    """True when standard output is a pipe its reader has closed (further output is dropped)."""
    try:
        fd = sys.stdout.fileno()
        poller = select.poll()
        poller.register(fd, select.POLLOUT)
        if not any(ev & select.POLLERR for _, ev in poller.poll(0)):  # a pipe without a reader reports POLLERR
            return False
    except (OSError, ValueError, AttributeError):  # stdout closed, replaced, or poll unavailable
        return False
    devnull = os.open(os.devnull, os.O_WRONLY)  # so the interpreter's exit flush does not fail again
    os.dup2(devnull, sys.stdout.fileno())
    return True


_LONGEST_WORD = 200  # characters of one word of an error message; a longer one (a 100 KB --param value) is cut


def _one_line(text: str) -> str:
    """``text`` on one line, each overlong word cut to its start and its length."""
    return " ".join(w if len(w) <= _LONGEST_WORD else f"{w[:60]}...({len(w)} characters)"
                    for w in str(text).split())


def report_error(prog: str, exc: BaseException) -> int:
    """Write ``exc`` to stderr as the one line ``PROG: error: ...`` and return its exit code (2 for bad input).

    The command line's own reporting, shared with the scripts in ``tools/``."""
    message, code = describe_error(exc)
    print(f"{prog}: error: {message}", file=sys.stderr)
    return code


def describe_error(exc: BaseException) -> tuple[str, int]:
    """(one-line message, exit code) for an exception that reached the command line."""
    if isinstance(exc, UserError):
        with command_line_wording():
            return _one_line(exc), 2
    if isinstance(exc, UnicodeDecodeError):
        return (f"a file is not text ({_one_line(exc)}): give a text file (INI, TOML, JSON, URDF) "
                f"of the kind the option asks for"), 2
    if isinstance(exc, OSError):
        what = exc.strerror or _one_line(exc) or type(exc).__name__
        where = f" {exc.filename}" if exc.filename else ""
        hint = {errno.ENOSPC: "free some space or write elsewhere",
                errno.EDQUOT: "free some space or write elsewhere",
                errno.EACCES: "choose a location you can write", errno.EPERM: "choose a location you can write",
                errno.EROFS: "the file system is read-only: write elsewhere",
                errno.ENOENT: "check the path", errno.EISDIR: "give a file name, not a directory",
                errno.ENOTDIR: "check the path"}.get(exc.errno or 0, "check the path and the disk")
        return f"cannot use{where}: {what} ({hint})", 2
    if isinstance(exc, MemoryError):
        return ("out of memory: shorten the run (--duration / --episode), fewer chain links, or a smaller "
                "population"), 2
    if isinstance(exc, OverflowError):
        return f"a number is too large ({_one_line(exc)}): use smaller values", 2
    if isinstance(exc, ValueError):
        return f"bad value ({_one_line(exc)}): check the options and files given", 2
    pb = sys.modules.get("pybullet")
    if pb is not None and isinstance(exc, getattr(pb, "error", ())):
        return f"PyBullet refused the model ({_one_line(exc)}): check the model parameters", 2
    name = type(exc).__name__
    return f"unexpected {name}: {_one_line(exc)} (rerun with swingbullet --debug ... for the traceback)", 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
