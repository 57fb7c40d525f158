"""A sweep's grid: ``SECTION.key=V1,V2`` overrides of one evolution config, crossed, times seeds.

Keys name a section and key of the config file (``GA.random_enabled``,
``NEAT.pop_size``, ``DefaultGenome.conn_add_prob``, ``swingbullet.episode``,
``fitness.smooth_s``, ``SpeciesControl.target_species``). A key must exist in
that section of the file (or be a known ``[GA]`` / ``[SpeciesControl]`` field);
every cell's config is built and validated before anything runs.
"""

from __future__ import annotations

import configparser
import itertools
import math
import re
import tempfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..evolution.ga import GAConfig
from ..evolution.run_config import RunConfig, load_run_config
from ..evolution.species_control import SpeciesControl

_KNOWN_FIELDS = {"GA": {f.name for f in fields(GAConfig)}, "SpeciesControl": {f.name for f in fields(SpeciesControl)}}
_SAFE = re.compile(r"[^A-Za-z0-9.+-]+")
MAX_CELLS = 1_000  # cells of one grid (the product of its value counts)


@dataclass(frozen=True)
class Cell:
    """One combination of grid values: ``name`` (a directory name) and its overrides ((key, value) in grid order)."""
    name: str
    overrides: tuple[tuple[str, str], ...]

    @property
    def label(self) -> str:
        return ", ".join(f"{k.split('.', 1)[1]}={v}" for k, v in self.overrides)


def parse_assignment(text: str, flag: str, many: bool) -> tuple[str, list[str]]:
    """``SECTION.key=V1,V2`` -> (key, values); one line UserError when malformed."""
    if "=" not in text:
        raise UserError(f"{flag} {text!r}: expected SECTION.key=VALUE{'1,VALUE2' if many else ''}, "
                        f"e.g. {'GA.crossover_method=uniform,average' if many else 'GA.population_size=100'}")
    key, _, vals = text.partition("=")
    key = key.strip()
    values = [v.strip() for v in vals.split(",")] if many else [vals.strip()]
    if "." not in key or not key.split(".", 1)[1]:
        raise UserError(f"{flag} {text!r}: the key must be SECTION.key (e.g. GA.random_enabled, NEAT.pop_size)")
    if not values or any(v == "" for v in values):
        raise UserError(f"{flag} {text!r}: empty value")
    if len(set(values)) != len(values):
        raise UserError(f"{flag} {text!r}: a value is repeated")
    return key, values


def set_value(text: str, key: str, value: str) -> str:
    """The config text with ``SECTION.key`` set to ``value`` (comments kept; the key added if missing)."""
    section, name = key.split(".", 1)
    lines = text.splitlines(keepends=True)
    start = next((i for i, ln in enumerate(lines) if ln.strip() == f"[{section}]"), None)
    if start is None:
        raise UserError(f"unknown grid key {key!r}: the config has no [{section}] section")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    pat = re.compile(rf"^\s*{re.escape(name)}\s*[=:]", re.IGNORECASE)
    for i in range(start + 1, end):
        if pat.match(lines[i]):
            lines[i] = f"{name} = {value}\n"
            return "".join(lines)
    lines.insert(start + 1, f"{name} = {value}\n")
    return "".join(lines)


def check_key(text: str, key: str, flag: str = "--grid") -> None:
    """Refuse a key whose section or name the config does not have (``flag`` names the option in the message)."""
    section, name = key.split(".", 1)
    parser = configparser.ConfigParser(interpolation=None)
    parser.read_string(text)
    if not parser.has_section(section):
        raise UserError(f"unknown {flag} key {key!r}: the config has no [{section}] section "
                        f"(it has {', '.join(parser.sections())})")
    if not parser.has_option(section, name) and name not in _KNOWN_FIELDS.get(section, ()):
        known = sorted(set(parser.options(section)) | _KNOWN_FIELDS.get(section, set()))
        raise UserError(f"unknown {flag} key {key!r}: [{section}] has no key {name!r} (known: {', '.join(known)})")
    spelled = _spellings(text, section) | _KNOWN_FIELDS.get(section, set())
    if name not in spelled:  # configparser reads keys in any case; the cells and the duplicate check would not
        right = next((k for k in sorted(spelled) if k.lower() == name.lower()), name.lower())
        raise UserError(f"{flag} key {key!r}: write it as the config does, {section}.{right}")


def _spellings(text: str, section: str) -> set[str]:
    """The keys of ``[section]`` in ``text`` as written there."""
    out, inside = set(), False
    for ln in text.splitlines():
        st = ln.strip()
        if st.startswith("["):
            inside = st == f"[{section}]"
        elif inside and st and not st.startswith(("#", ";")):
            m = re.match(r"([^=:\s]+)\s*[=:]", st)
            if m:
                out.add(m.group(1))
    return out


def cells_of(grid: list[tuple[str, list[str]]]) -> list[Cell]:
    """Every combination of the grid's values, first key slowest, as named cells."""
    out = []
    for combo in itertools.product(*[vals for _, vals in grid]):
        pairs = tuple((k, v) for (k, _), v in zip(grid, combo))
        name = "_".join(f"{k.split('.', 1)[1]}-{_SAFE.sub('x', v)}" for k, v in pairs)
        out.append(Cell(name, pairs))
    return out


def cell_config(base_text: str, fixed: list[tuple[str, str]], cell: Cell, where: str) -> tuple[str, RunConfig]:
    """The cell's config text and its validated RunConfig (every error one line naming the override)."""
    text = base_text
    for key, value in list(fixed) + list(cell.overrides):
        text = set_value(text, key, value)
    with tempfile.TemporaryDirectory(prefix="swingbullet-sweep-") as tmp:
        path = Path(tmp) / "cell.ini"
        path.write_text(text)
        try:
            rc = load_run_config(path)
            _check_algorithm(rc)
            _check_world(rc)
        except UserError as exc:
            msg = str(exc).replace(str(path), where)
            raise UserError(f"cell {cell.label or '(no grid)'}: {msg}") from None
    return text, rc.with_overrides(path=where)


def _check_algorithm(rc: RunConfig) -> None:
    """What load_run_config leaves to the run: the neat-python sections must load too."""
    if rc.algo == "neat":
        from ..evolution.neat_run import load_neat_config
        load_neat_config(rc.neat_text or "", where="NEAT config")


def _check_world(rc: RunConfig) -> None:
    """What load_run_config leaves to the run too: the world parameters (``params``, episode, start angle)
    must load for the cell's model."""
    from ..params import episode_overrides, load_params
    load_params(rc.model, overrides=episode_overrides(rc.param_overrides, rc.episode_s, rc.theta0_deg))


def build(base_path: Path, grid_args: list[str], set_args: list[str]) -> tuple[list[tuple[str, list[str]]],
                                                                            list[tuple[str, str]], list[Any]]:
    """Parse and check ``--grid`` / ``--set``; returns (grid, fixed, [(cell, text, rc)])."""
    if not grid_args:
        raise UserError("sweep: the grid is empty: give at least one --grid SECTION.key=V1,V2 "
                        "(e.g. --grid GA.crossover_method=uniform,average)")
    text = base_path.read_text()
    grid = [parse_assignment(g, "--grid", many=True) for g in grid_args]
    fixed = [(k, v[0]) for k, v in (parse_assignment(s, "--set", many=False) for s in set_args)]
    n_cells = math.prod(len(v) for _, v in grid)
    if n_cells > MAX_CELLS:
        raise UserError(f"sweep: the grid has {n_cells} cells, more than {MAX_CELLS}: give fewer values per --grid")
    for k, _ in grid + fixed:
        check_key(text, k, "--grid" if any(k == g for g, _ in grid) else "--set")  # spelled as the config does
    keys = [k.lower() for k, _ in grid] + [k.lower() for k, _ in fixed]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise UserError(f"sweep: {', '.join(dup)} given more than once in --grid / --set")
    for k, _ in grid:
        if k.lower() == "swingbullet.generations":
            raise UserError(f"sweep: --grid {k}: the generations are the sweep's budget, the same for every run "
                            f"(its table compares the cells at the last one): give --generations N")
        if k.lower() in ("swingbullet.model",):
            raise UserError(f"sweep: --grid {k} crosses models, but a sweep's table, plot and length-change counts "
                            f"are for one model: run one sweep per model (--model NAME)")
    for k, v in fixed:
        if k.lower() == "swingbullet.model":
            base_model = load_run_config(base_path).model
            if v != base_model:
                raise UserError(f"sweep: --set {k}={v} would run the {v} rider on {base_path.name}, a {base_model} "
                                f"config (its episode, fitness and network are the {base_model}'s): give --model {v} "
                                f"(its shipped config) or a --config written for {v}")
    cells = []
    named: dict[str, Cell] = {}
    for cell in cells_of(grid):
        other = named.setdefault(cell.name, cell)
        if other is not cell:
            raise UserError(f"sweep: two cells ({other.label}, and another) would share the run directory "
                            f"runs/{cell.name}: a directory name keeps only letters, digits and . + -, so values that "
                            f"differ only in spaces or other characters name the same cell; give each value once")
        ctext, rc = cell_config(text, fixed, cell, f"{base_path} + {cell.label}")
        cells.append((cell, ctext, rc))
    models = sorted({rc.model for _, _, rc in cells})
    if len(models) > 1:
        raise UserError(f"sweep: the cells are of different models ({', '.join(models)}), but a sweep's table is "
                        f"for one model: run one sweep per model")
    return grid, fixed, cells
