"""Simulation parameters: TOML file -> dataclasses -> world constructor.

Every parameter has a dotted name ``section.field`` (``swing.length``), a unit
and a default. A rider (:mod:`swingbullet.riders`) names its sections: the
shared ones here (``sim``, ``swing``) and its own, defined in its module with
:func:`param`. ``load_params`` builds the parameter set of one rider from an
optional TOML file and ``KEY=VALUE`` overrides, refusing unknown keys and
impossible values with a :class:`~swingbullet.errors.UserError`. Every mass is at most
:data:`MAX_MASS_KG` (10 000 kg), every length at most :data:`MAX_LENGTH_M` (100 m) and every torque
(muscle caps, friction) at most :data:`MAX_TORQUE_NM` (10 000 N m) in size
unless its field says otherwise (the riders' inertias follow from these); a rider checks its
own geometry on top (:meth:`~swingbullet.riders.base.Rider.check`).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from .errors import UserError

TORQUE_MODE_MIN_HZ = 960.0  # Hz: below this a humanoid limb under full torque runs > 3 deg past its stop


def param(default: Any, unit: str, doc: str, *, positive: bool = False,
          nonneg: bool = False, choices: tuple[str, ...] | None = None,
          minimum: float | None = None, maximum: float | None = None) -> Any:
    """A dataclass field carrying its unit, description and validity rule (``minimum``/``maximum`` inclusive)."""
    return field(default=default, metadata={
        "unit": unit, "doc": doc, "positive": positive, "nonneg": nonneg,
        "choices": choices, "minimum": minimum, "maximum": maximum})


MAX_PHYSICS_HZ = 30000.0  # Hz: the 64-link chain's 4x convergence check needs 26640; a 30 s episode there takes hours
MAX_DURATION_S = 86400.0  # s: one simulated day
MAX_LINKS = 64  # chain links: PyBullet's multibody stays stable up to here (longer chains fail to load)
MAX_SOLVER_ITERATIONS = 10000
MAX_MASS_KG = 1.0e4  # kg: ten tonnes, a loaded truck on the swing; beyond it the physics overflows
MAX_LENGTH_M = 100.0  # m: 40x a playground swing; beyond it the physics overflows
# N m: 20x the strongest human joint (knee or hip extension of a strong adult, about 300-500 N m); a torque cap
# above it is no muscle, and at 1e308 N m the torque-mode physics overflows (NaN states)
MAX_TORQUE_NM = 1.0e4
UNIT_MAXIMA = {"kg": MAX_MASS_KG, "m": MAX_LENGTH_M, "N m": MAX_TORQUE_NM}  # every mass / length / torque
# parameter without its own maximum
_UNIT_REASON = {"kg": "ten tonnes; beyond it the physics overflows", "m": "40x a playground swing; beyond it the "
                "physics overflows", "N m": "20x the strongest human joint, about 500 N m"}


@dataclass(frozen=True)
class SimParams:
    """Time stepping and start state."""
    physics_hz: float = param(240.0, "Hz", "physics rate (stepSimulation calls per second)", positive=True,
                              maximum=MAX_PHYSICS_HZ)
    control_hz: float = param(60.0, "Hz", "controller rate; physics_hz / control_hz must be a whole number", positive=True,
                              maximum=MAX_PHYSICS_HZ)
    duration: float = param(30.0, "s", "episode length (at least one control step)", positive=True,
                            maximum=MAX_DURATION_S)
    theta0_deg: float = param(10.0, "deg", "initial swing angle (pivot-to-seat line from vertical)",
                              minimum=-180.0, maximum=180.0)
    solver_iterations: int = param(100, "-", "constraint solver iterations per step", positive=True,
                                   maximum=MAX_SOLVER_ITERATIONS)
    solver_residual: float = param(1e-7, "-", "the constraint solver stops iterating once its least-squares "
                                   "residual (squared velocity error, (m/s)^2 or (rad/s)^2) is below this "
                                   "(PyBullet's default 1e-7)", positive=True)
    control_mode: str = param("target", "-", "target: actions are joint targets for a PD law; torque: actions are torques",
                              choices=("target", "torque"))
    ragdoll: bool = param(False, "-", "report ragdollEnabled: all body motors off (limbs go limp)")
    limits: bool = param(True, "-", "the report's constrainJointAngles: enforce anatomical joint limits")
    muscles: str = param("bullet", "-", "bullet: joint servos solved inside PyBullet, Python once per control step "
                         "(swingbullet.muscles); python: the explicit PD law in Python at every physics step",
                         choices=("bullet", "python"))
    work_rule: str = param("physics", "-", "sim.muscles = bullet: physics = one stepSimulation per physics step, muscle "
                           "work summed per physics step (exact trapezoid); hold = the same, except that a control "
                           "step in which every muscle holds still runs as one stepSimulation (numSubSteps), its torque "
                           "taken linear in time (same motion at power-of-two substeps; swingbullet.work_rules); "
                           "control = one stepSimulation per control step, work from its last torque (wrong by kJ "
                           "while pumping; for comparison)", choices=("physics", "control", "hold"))

    @property
    def substeps(self) -> int:
        """Physics steps per control step (checked to be whole by validate)."""
        return int(round(self.physics_hz / self.control_hz))


@dataclass(frozen=True)
class HumanoidSimParams(SimParams):
    """Time stepping for the humanoids (240 Hz with the implicit muscles; sim.muscles = python needs
    960 Hz, since at 240 Hz its explicit PD runs a limb up to 12 deg into a joint stop)."""


@dataclass(frozen=True)
class SwingParams:
    """The swing: one rigid rod or a chain of rigid links, pivot at the top."""
    kind: str = param("chain", "-", "rod (one rigid link) or chain (links rigid links)", choices=("rod", "chain"))
    links: int = param(2, "-", "number of chain links (chain only); with hands on the rope the lowest link ends at the grip",
                       positive=True, maximum=MAX_LINKS)
    length: float = param(2.2, "m", "pivot to seat length (playground 1.9-2.6 m)", positive=True)
    rope_mass: float = param(2.0, "kg", "total mass of the rod or chain, spread evenly along it", positive=True)
    seat_mass: float = param(2.0, "kg", "mass of the seat", positive=True)
    seat_width: float = param(0.45, "m", "seat depth along the direction of swinging", positive=True)
    pivot_height: float = param(2.7, "m", "height of the pivot above the ground", positive=True)
    pivot_viscous: float = param(0.0, "N m s/rad", "viscous pivot friction coefficient", nonneg=True)
    pivot_coulomb: float = param(0.0, "N m", "dry (Coulomb) pivot friction torque", nonneg=True)


@dataclass(frozen=True)
class StandingSwingParams(SwingParams):
    """The standing rider's swing: a rigid rod by default. With the hands on a chain, the hinge at the hands
    leaves the five servos of the closed hand loop (ankle to elbow) fighting one another, and the pumping is
    not converged in the physics step at any rate measured (240-3840 Hz; ``swingbullet validate``, issue 9)."""
    kind: str = param("rod", "-", "rod (one rigid link) or chain (links rigid links; with the hands on it the "
                      "pumping is not converged in the physics step)", choices=("rod", "chain"))


@dataclass(frozen=True)
class StandingSimParams(HumanoidSimParams):
    """The standing rider's time stepping: 600 Hz. Bullet's semi-implicit Euler step loses energy in
    proportion to the step while the joints move fast (which term, the hand loop's velocity-level
    constraint or the velocity forces taken at the step's start, is not isolated): the swing gets less of
    the muscles' work the coarser the step (12 s of the heuristic from 20 deg, its 1200 Hz decisions
    replayed: 27 / 15 / 7.8 / 2.0 J of 540 J at 300 / 600 / 1200 / 4800 Hz), first order. Half-cycle amplitudes over 12 s, the default rate vs 4x, worst share of the
    allowance (2 % or 0.5 deg) from 2 / 5 / 10 / 20 / 30 deg (``swingbullet validate --only convergence``):
    at 300 Hz 0.18 / 0.85 / 0.55 / 1.23 / 0.90 closed loop and 0.13 / 0.75 / 1.20 / 1.44 / 1.54 with the
    decisions held fixed; at 600 Hz 0.24 / 0.30 / 0.66 / 0.32 / 0.59 and 0.10 / 0.35 / 0.67 / 0.77 / 0.82
    (480 Hz: open loop 0.97 from 30 deg; 600 Hz from 35 deg: 1.30 / 1.15, not converged). The joint stops
    act only once a joint is past them, and each re-impact runs in by about the closing speed x the step
    (the shoulder pressed by the loop: 0.28 deg at 240 Hz, 0.14 at 300; limit 0.25).

    25 constraint-solver iterations per step (the other riders: 100). The closed hand loop keeps Bullet's
    sequential-impulse solver (Coumans, Bullet Physics SDK, btSequentialImpulseConstraintSolver: it stops
    early once its least-squares residual is below ``solver_residual``) iterating to the cap at every
    step; the seated rider's solver stops early, so its cap does not matter. Measured (issue 9): at 300 Hz
    25 iterations stepped the standing rider 1.18x as fast as 100 (``tools/bench.py``); at 600 Hz 15 pass
    every row too and 10 and 20 fail a joint-stop row (4.0 deg past under full torque; the chain's shoulder
    0.41 deg once pressed), for 7 % less CPU than 25, so 25 stay."""
    physics_hz: float = param(600.0, "Hz", "physics rate (stepSimulation calls per second)", positive=True,
                              maximum=MAX_PHYSICS_HZ)
    solver_iterations: int = param(25, "-", "constraint solver iterations per step (the hand loop uses them all)",
                                   positive=True, maximum=MAX_SOLVER_ITERATIONS)


@dataclass(frozen=True)
class SeatedSimParams(HumanoidSimParams):
    """The seated rider's time stepping: 960 Hz. On its 2-link chain the seat and rider pitch about the chain's
    hinge (a 1.9 Hz mode); the pumping excites it, its loads exceed the hip's 300 N m cap, and the trunk gives
    way and strikes the hip's stop: events whose timing is first order in the step with a large constant.
    Half-cycle amplitudes over 12 s of the heuristic, default rate vs 4x, worst as a share of the allowance
    (2 % or 0.5 deg), from 13 start angles 2-35 deg: 0.48-2.76 at 480 Hz (0.49-2.33 without the braking
    muscles, seated.eccentric_ratio = 1), 0.22-1.05 at 960 Hz (0.25 from the default 10 deg). Over completed
    half cycles only (issue 9, later) from 9 starts 2-35 deg: 0.35-2.59 at 480 Hz, 0.18-1.05 at 960 Hz,
    0.08-0.98 at 1920 Hz. On a rod (``swing.kind = rod``) 0.15-0.39 at 480 Hz and 0.33-0.86 at 240 Hz
    from 2, 5, 10, 20 and 30 deg."""
    physics_hz: float = param(960.0, "Hz", "physics rate (stepSimulation calls per second)", positive=True,
                              maximum=MAX_PHYSICS_HZ)


@dataclass(frozen=True)
class Params:
    """The full parameter set of one rider: ``model`` (the rider's name) plus one dataclass per section."""
    model: str
    sections: dict[str, Any]

    def __getattr__(self, name: str) -> Any:
        try:
            return self.sections[name]
        except KeyError:
            raise AttributeError(name) from None

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """Nested plain dict, for summary.json and run.json."""
        return {name: dataclasses.asdict(sec) for name, sec in self.sections.items()}

    def flat(self) -> dict[str, Any]:
        """``{"section.field": value}`` for every parameter."""
        return {f"{s}.{k}": v for s, d in self.as_dict().items() for k, v in d.items()}


def _sections(model: str) -> dict[str, type]:
    from .riders import get_rider
    return get_rider(model).sections


def describe(model: str) -> list[tuple[str, Any, str, str]]:
    """Rows ``(dotted name, default, unit, description)`` of every parameter of ``model``."""
    rows = []
    for sname, cls in _sections(model).items():
        for f in dataclasses.fields(cls):
            rows.append((f"{sname}.{f.name}", f.default, f.metadata["unit"], f.metadata["doc"]))
    return rows


def coerce_value(value: Any, ftype: type, name: str) -> Any:
    """Convert a TOML value or a command-line string to ``ftype``; UserError naming ``name`` if it cannot."""
    if ftype is bool:
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "1", "yes", "on"):
            return True
        if isinstance(value, str) and value.lower() in ("false", "0", "no", "off"):
            return False
        raise UserError(f"parameter {name} must be true or false, got {value!r}")
    if isinstance(value, bool) and ftype in (int, float):  # a TOML true / false: float(True) would be 1.0
        raise UserError(f"parameter {name} must be a {'whole number' if ftype is int else 'number'}, "
                        f"got {str(value).lower()} (a boolean)")
    if ftype is int:
        try:
            f = float(value)
            if not f.is_integer():
                raise ValueError
            return int(f)
        except (TypeError, ValueError):
            raise UserError(f"parameter {name} must be a whole number, got {value!r}") from None
    if ftype is float:
        try:
            out = float(value)
        except (TypeError, ValueError):
            raise UserError(f"parameter {name} must be a number, got {value!r}") from None
        if not math.isfinite(out):
            raise UserError(f"parameter {name} must be finite, got {value!r}")
        return out
    return str(value)


_TYPES = {"float": float, "int": int, "bool": bool, "str": str}


def field_type(f: dataclasses.Field) -> type:
    """The Python type of a :func:`param` field (annotations may be strings)."""
    return _TYPES[f.type] if isinstance(f.type, str) else f.type


def check_field(f: dataclasses.Field, v: Any, name: str) -> None:
    """Apply a :func:`param` field's rules (positive, nonneg, minimum, maximum, choices) to ``v``; UserError."""
    md = f.metadata
    if md.get("positive") and not v > 0:
        raise UserError(f"parameter {name} must be positive, got {v}")
    if md.get("nonneg") and v < 0:
        raise UserError(f"parameter {name} must not be negative, got {v}")
    unit = "" if md.get("unit", "-") == "-" else f" {md['unit']}"
    if md.get("minimum") is not None and v < md["minimum"]:
        raise UserError(f"parameter {name} must be at least {md['minimum']:g}{unit}, got {v:g}")
    if md.get("maximum") is not None and v > md["maximum"]:
        raise UserError(f"parameter {name} must be at most {md['maximum']:g}{unit}, got {v:g}")
    top = UNIT_MAXIMA.get(md.get("unit", "-"))
    if md.get("maximum") is None and top is not None and abs(v) > top:
        raise UserError(f"parameter {name} must be at most {top:g}{unit} in size ({_UNIT_REASON[md['unit']]}), "
                        f"got {v:g}")
    if md.get("choices") and v not in md["choices"]:
        raise UserError(f"parameter {name} must be one of {', '.join(md['choices'])}, got {v!r}")


def convert_field(f: dataclasses.Field, raw: Any, name: str) -> Any:
    """A TOML value or command-line string for field ``f``: converted to its type and checked."""
    v = coerce_value(raw, field_type(f), name)
    check_field(f, v, name)
    return v


def parse_override(text: str) -> tuple[str, str]:
    """Split ``KEY=VALUE`` from ``--param``."""
    if "=" not in text:
        raise UserError(f"--param {text!r} is not KEY=VALUE (e.g. --param swing.length=2.2)")
    key, value = text.split("=", 1)
    return key.strip(), value.strip()


def parse_overrides(texts: Iterable[str]) -> dict[str, str]:
    """Every ``--param KEY=VALUE`` as {key: value} (a later key wins); UserError on the first that is not."""
    return dict(parse_override(t) for t in texts)


def override_text(value: Any) -> str:
    """A parameter override given as a Python value, as the command line gives it: True -> "true", 2.2 ->
    "2.2" (``str`` otherwise). The one conversion: the API's ``params=`` (recorded in run.json) and a
    resume's comparison with the run's overrides both use it."""
    return str(value).lower() if isinstance(value, bool) else str(value)


def episode_overrides(param_overrides: Any, episode_s: float,
                      theta0_deg: float | None = None) -> dict[str, Any]:
    """The world parameters of one evolution episode as dotted overrides.

    ``param_overrides`` (a mapping or ``(key, value)`` pairs) are the run's own, then
    the episode length ``episode_s`` (s) and start angle ``theta0_deg`` (deg; None:
    the rider's ``sim.theta0_deg``). Evolution, replay and compare all build a
    genome's world from this.
    """
    over = dict(param_overrides)
    over["sim.duration"] = episode_s
    if theta0_deg is not None:
        over["sim.theta0_deg"] = theta0_deg
    return over


def read_toml(path: Path) -> dict[str, Any]:
    """The tables of the TOML config file ``path``; UserError with one line when it is missing or malformed."""
    from .input_files import check_input_file
    check_input_file(path, "config file", "give the path of a TOML file")
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise UserError(f"config file {path} is not valid TOML ({exc}): fix the syntax") from None


def load_params(model: str, config: str | Path | None = None,
                overrides: dict[str, Any] | None = None) -> Params:
    """Build and validate the parameters of ``model``.

    ``config`` is an optional TOML file with one table per section; ``overrides``
    maps dotted names to values (strings from the command line are converted).
    Raises :class:`UserError` on unknown keys, wrong types or impossible values.
    """
    sections_of = _sections(model)
    values: dict[str, dict[str, Any]] = {s: {} for s in sections_of}
    if config is not None:
        path = Path(config)
        data = read_toml(path)
        for sname, table in data.items():
            if sname not in values:
                raise UserError(f"config file {path}: unknown section [{sname}] for model {model} "
                                f"(sections: {', '.join(values)})")
            if not isinstance(table, dict):
                raise UserError(f"config file {path}: {sname} must be a table [{sname}]")
            for key, val in table.items():
                values[sname][key] = (val, f"{sname}.{key}")
    shadowed: list[tuple[str, str, Any, str]] = []  # the file's values an override replaces: checked too
    for dotted, val in (overrides or {}).items():
        sname, _, key = dotted.partition(".")
        if sname not in values or not key:
            raise UserError(f"unknown parameter {dotted!r} for model {model}: "
                            f"see `swingbullet params --model {model}`")
        if key in values[sname]:
            shadowed.append((sname, key, *values[sname][key]))
        values[sname][key] = (val, dotted)
    for sname, key, val, dotted in shadowed:
        fields = {f.name: f for f in dataclasses.fields(sections_of[sname])}
        if key in fields:  # an unknown key is refused below
            convert_field(fields[key], val, f"{dotted} (config file {config})")
    sections = {}
    for sname, cls in sections_of.items():
        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for key, (val, dotted) in values[sname].items():
            if key not in fields:
                raise UserError(f"unknown parameter {dotted!r} for model {model}: "
                                f"see `swingbullet params --model {model}`")
            kwargs[key] = convert_field(fields[key], val, dotted)
        sections[sname] = cls(**kwargs)
    params = Params(model, sections)
    _check_consistency(params)
    return params


def _check_consistency(params: Params) -> None:
    """Cross-field rules: whole control period, limit order, then the rider's own (geometry)."""
    sim = params.sim
    ratio = sim.physics_hz / sim.control_hz
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise UserError(f"control period is not a whole number of physics steps: physics_hz/control_hz = "
                        f"{sim.physics_hz:g}/{sim.control_hz:g} = {ratio:.4g}; choose sim.control_hz dividing "
                        f"sim.physics_hz (e.g. 60 with 240)")
    from .riders import get_rider
    rider = get_rider(params.model)
    if sim.control_mode == "torque" and sim.physics_hz < rider.torque_mode_min_hz:
        raise UserError(f"sim.control_mode = torque needs sim.physics_hz >= {rider.torque_mode_min_hz:g} for the "
                        f"{rider.name} rider's joint stops to hold (PyBullet's stops act only once a joint is past "
                        f"them: at 240 Hz a limb under full torque runs 16 deg in); got {sim.physics_hz:g}")
    if sim.muscles == "bullet":
        from .servo_law import check_rate  # the implicit muscles' own stability rule
        check_rate(sim.physics_hz, *rider.muscle_tau(params))
    if sim.duration * sim.control_hz < 1.0 - 1e-9:
        raise UserError(f"sim.duration {sim.duration:g} s is shorter than one control step "
                        f"(1/{sim.control_hz:g} Hz = {1.0 / sim.control_hz:g} s): give a longer duration")
    for sname, sec in params.sections.items():
        d = dataclasses.asdict(sec)
        for key in d:
            if key.endswith("_min_deg"):
                stem = key[: -len("_min_deg")]
                lo, hi = d[key], d.get(stem + "_max_deg")
                if hi is not None and lo > hi:
                    raise UserError(f"joint limit {sname}.{stem}: lower {lo:g} deg > upper {hi:g} deg; "
                                    f"set {sname}.{stem}_min_deg below {sname}.{stem}_max_deg")
    rider.check(params)
