"""--help of every verb is plain text (no reStructuredText markup) and states the defaults used."""

from __future__ import annotations

import argparse
import re

from swingbullet.cli import COMMANDS, build_parser
from swingbullet.helptext import plain
from swingbullet.params import load_params
from swingbullet.riders import rider_names

MARKUP = re.compile(r"``|:(mod|func|class|meth|attr|data|ref):|`|^\.\. ", re.M)


def _helps() -> dict[str, str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = {"swingbullet": parser.format_help()}
    out.update({name: p.format_help() for name, p in sub.choices.items()})
    return out


def test_every_verb_has_plain_help():
    helps = _helps()
    assert set(helps) == {"swingbullet", *(name for name, _ in COMMANDS)}
    for name, text in helps.items():
        bad = MARKUP.search(text)
        assert bad is None, f"{name} --help shows markup {bad.group(0)!r}: ...{text[max(0, bad.start() - 60):bad.end() + 60]}..."
        assert len(text.splitlines()) > 5, f"{name} --help says almost nothing"


def test_plain_strips_rst():
    assert plain("Runs ``swingbullet x`` (:mod:`swingbullet.validation`), see `params`.") == \
        "Runs swingbullet x (swingbullet.validation), see 'params'."


def test_defaults_in_help_are_the_ones_used():
    helps = _helps()
    sim = " ".join(helps["simulate"].split())
    d = {str(load_params(m).sim.duration) for m in rider_names()}
    t = {str(load_params(m).sim.theta0_deg) for m in rider_names()}
    assert len(d) == 1 and len(t) == 1  # otherwise the help lists them per model
    assert f"simulated seconds (default {d.pop()})" in sim
    assert f"initial swing angle in degrees (default {t.pop()})" in sim
    rep = " ".join(helps["replay"].split())
    assert "simulated seconds (default 30" not in rep and "(default: the genome's evolution episode)" in rep
