"""Plain-text ``--help``: command docstrings are reStructuredText, a terminal is not.

:func:`plain` turns the markup docstrings use (double backquotes, roles such as
``:mod:`x```, interpreted text) into plain text; :func:`clean_parser` applies it
to every description, epilog and argument help of a parser and its sub-commands.
"""

from __future__ import annotations

import argparse
import re

_ROLE = re.compile(r":[a-z]+:`~?([^`]+)`")  # :mod:`swingbullet.validation` -> swingbullet.validation
_LITERAL = re.compile(r"``([^`]+)``")  # ``--out DIR`` -> --out DIR
_INTERPRETED = re.compile(r"`([^`]+)`")  # `swingbullet params` -> 'swingbullet params'


def plain(text: str | None) -> str | None:
    """``text`` without reStructuredText markup (None stays None)."""
    if not text:
        return text
    text = _ROLE.sub(lambda m: m.group(1).split(".")[-1] if m.group(1).startswith(".") else m.group(1), text)
    text = _LITERAL.sub(r"\1", text)
    return _INTERPRETED.sub(r"'\1'", text)


def clean_parser(parser: argparse.ArgumentParser) -> None:
    """Make every help text of ``parser`` and its sub-commands plain (in place)."""
    parser.description = plain(parser.description)
    parser.epilog = plain(parser.epilog)
    for action in parser._actions:  # argparse keeps no public list of a parser's actions
        if isinstance(action.help, str):
            action.help = plain(action.help)
        if isinstance(action, argparse._SubParsersAction):
            for choice in action._choices_actions:
                choice.help = plain(choice.help)
            for sub in action.choices.values():
                clean_parser(sub)
