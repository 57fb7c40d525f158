"""Command-line entry point: ``swingbullet COMMAND ...``.

Each command lives in its own module under ``swingbullet.commands`` with two
functions: ``add_parser(subparsers)`` and ``run(args) -> int``. This module only
dispatches and turns :class:`UserError` into one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from . import __version__
from .errors import UserError
from .helptext import clean_parser

# (command, module) in the order ``--help`` lists them.
COMMANDS: tuple[tuple[str, str], ...] = (
    ("simulate", "swingbullet.commands.simulate"),
    ("params", "swingbullet.commands.params"),
    ("model", "swingbullet.commands.model"),
    ("urdf", "swingbullet.commands.urdf"),
    ("evolve", "swingbullet.commands.evolve"),
    ("validate", "swingbullet.commands.validate"),
    ("inspect", "swingbullet.commands.inspect"),
    ("replay", "swingbullet.commands.replay"),
    ("compare", "swingbullet.commands.compare"),
    ("export", "swingbullet.commands.export"),
)


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit code 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"swingbullet: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="swingbullet", description=(
        "Simulate, evolve and analyse a person pumping a playground swing in PyBullet."))
    parser.add_argument("--version", action="version", version=f"swingbullet {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, modname in COMMANDS:
        importlib.import_module(modname).add_parser(sub)
    clean_parser(parser)  # the commands' docstrings are reStructuredText; --help is plain text
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(message)s", stream=sys.stderr, force=True)
    try:
        return int(args.func(args))
    except UserError as exc:
        print(f"swingbullet: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("swingbullet: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
