"""Simulation parameters: TOML file -> dataclasses -> world constructor.

Every parameter has a dotted name ``section.field`` (``swing.length``), a unit
and a default. ``load_params`` builds the parameter set of one model from an
optional TOML file and ``KEY=VALUE`` overrides, refusing unknown keys and
impossible values with a :class:`~swingbullet.errors.UserError`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import UserError

MODELS = ("pendulum", "standing", "seated")
TORQUE_MODE_MIN_HZ = 960.0  # Hz: below this a humanoid limb under full torque runs > 3 deg past its stop


def _p(default: Any, unit: str, doc: str, *, positive: bool = False,
       nonneg: bool = False, choices: tuple[str, ...] | None = None,
       minimum: float | None = None, maximum: float | None = None) -> Any:
    """A dataclass field carrying its unit, description and validity rule (``minimum``/``maximum`` inclusive)."""
    return field(default=default, metadata={
        "unit": unit, "doc": doc, "positive": positive, "nonneg": nonneg,
        "choices": choices, "minimum": minimum, "maximum": maximum})


MAX_PHYSICS_HZ = 20000.0  # Hz: 20x the humanoids' 960 Hz; beyond it a 30 s episode takes hours
MAX_DURATION_S = 86400.0  # s: one simulated day
MAX_LINKS = 64  # chain links: PyBullet's multibody stays stable up to here (longer chains fail to load)
MAX_SOLVER_ITERATIONS = 10000


@dataclass(frozen=True)
class SimParams:
    """Time stepping and start state."""
    physics_hz: float = _p(240.0, "Hz", "physics rate (stepSimulation calls per second)", positive=True,
                           maximum=MAX_PHYSICS_HZ)
    control_hz: float = _p(60.0, "Hz", "controller rate; physics_hz / control_hz must be a whole number", positive=True,
                           maximum=MAX_PHYSICS_HZ)
    duration: float = _p(30.0, "s", "episode length (at least one control step)", positive=True,
                         maximum=MAX_DURATION_S)
    theta0_deg: float = _p(10.0, "deg", "initial swing angle (pivot-to-seat line from vertical)",
                           minimum=-180.0, maximum=180.0)
    solver_iterations: int = _p(100, "-", "constraint solver iterations per step", positive=True,
                                maximum=MAX_SOLVER_ITERATIONS)
    control_mode: str = _p("target", "-", "target: actions are joint targets for a PD law; torque: actions are torques",
                           choices=("target", "torque"))
    ragdoll: bool = _p(False, "-", "seed ragdollEnabled: all body motors off (limbs go limp)")
    limits: bool = _p(True, "-", "seed constrainJointAngles: enforce anatomical joint limits")
    muscles: str = _p("bullet", "-", "bullet: joint servos solved inside PyBullet, Python once per control step "
                      "(swingbullet.muscles); python: the explicit PD law in Python at every physics step",
                      choices=("bullet", "python"))
    work_rule: str = _p("physics", "-", "sim.muscles = bullet: physics = one stepSimulation per physics step, muscle "
                        "work summed per physics step (exact trapezoid); control = one stepSimulation per control "
                        "step (numSubSteps), work from the step's end states and last torque (faster, "
                        "energy balance several times worse)", choices=("physics", "control"))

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
    kind: str = _p("chain", "-", "rod (one rigid link) or chain (links rigid links)", choices=("rod", "chain"))
    links: int = _p(2, "-", "number of chain links (chain only); with hands on the rope the lowest link ends at the grip",
                    positive=True, maximum=MAX_LINKS)
    length: float = _p(2.2, "m", "pivot to seat length (playground 1.9-2.6 m)", positive=True)
    rope_mass: float = _p(2.0, "kg", "total mass of the rod or chain, spread evenly along it", positive=True)
    seat_mass: float = _p(2.0, "kg", "mass of the seat", positive=True)
    seat_width: float = _p(0.45, "m", "seat depth along the direction of swinging", positive=True)
    pivot_height: float = _p(2.7, "m", "height of the pivot above the ground", positive=True)
    pivot_viscous: float = _p(0.0, "N m s/rad", "viscous pivot friction coefficient", nonneg=True)
    pivot_coulomb: float = _p(0.0, "N m", "dry (Coulomb) pivot friction torque", nonneg=True)


@dataclass(frozen=True)
class PendulumParams:
    """The seed's variable-length pendulum (ML1, section 3.4)."""
    l_stand: float = _p(2.5, "m", "pivot-to-bob length when standing (short)", positive=True)
    l_squat: float = _p(3.5, "m", "pivot-to-bob length when squatting (long)", positive=True)
    mass: float = _p(70.0, "kg", "bob mass", positive=True)
    rope_mass: float = _p(0.01, "kg", "mass of the rope link (kept small: an ideal massless rope)", positive=True)
    length_kp: float = _p(20000.0, "N/m", "PD stiffness of the length muscle", nonneg=True)
    length_kd: float = _p(2000.0, "N s/m", "PD damping of the length muscle", nonneg=True)
    length_overdrive: float = _p(0.25, "m", "PD target beyond each length stop, so the muscle holds the bob "
                                 "against the stop instead of bouncing on its own spring", nonneg=True)
    length_force: float = _p(5000.0, "N", "force cap of the length muscle", positive=True)
    length_speed: float = _p(1e3, "m/s", "fastest the length muscle moves (sim.muscles = bullet)", positive=True)
    length_accel: float = _p(30.0, "m/s^2", "fastest the length muscle speeds up or slows down (sim.muscles = "
                             "bullet): it slows before its target instead of hitting it", positive=True)
    length_tau: float = _p(0.02, "s", "time constant of the length servo (sim.muscles = bullet): the muscle "
                           "closes its distance to the target at distance / tau", positive=True)
    flywheel: bool = _p(False, "-", "add the seed's rotating disk with a torque motor")
    flywheel_mass: float = _p(10.0, "kg", "flywheel disk mass", positive=True)
    flywheel_radius: float = _p(0.2, "m", "flywheel disk radius", positive=True)
    flywheel_torque: float = _p(50.0, "N m", "flywheel motor torque cap", positive=True)
    pivot_viscous: float = _p(0.0, "N m s/rad", "viscous pivot friction coefficient", nonneg=True)
    pivot_coulomb: float = _p(0.0, "N m", "dry (Coulomb) pivot friction torque", nonneg=True)


@dataclass(frozen=True)
class StandingParams:
    """Standing stickman (seed tables 1 and 2), scaled to height and mass."""
    height: float = _p(1.75, "m", "rider height (sets all segment lengths, seed table 1)", positive=True)
    mass: float = _p(70.0, "kg", "rider mass (sets all segment masses, seed table 1)", positive=True)
    grip_height: float = _p(1.9, "m", "height of the hands on the rope above the seat", positive=True)
    kp: float = _p(3000.0, "N m/rad", "PD stiffness of ankle, knee and hip (target mode)", nonneg=True)
    kd: float = _p(20.0, "N m s/rad", "PD damping of ankle, knee and hip (explicit: keep kd*physics_dt/I < 2)", nonneg=True)
    muscle_tau: float = _p(0.04, "s", "time constant of every joint servo (sim.muscles = bullet; kp and kd are "
                           "the sim.muscles = python gains)", positive=True)
    max_accel_deg: float = _p(1e5, "deg/s^2", "fastest a joint target speeds up or slows down (sim.muscles = "
                              "bullet): movements slow before their end instead of overshooting", positive=True)
    max_speed_deg: float = _p(360.0, "deg/s", "fastest a joint target moves (muscle speed); the PD "
                              "tracks the moving target", positive=True)
    ankle_torque: float = _p(300.0, "N m", "ankle torque cap (both feet)", positive=True)
    knee_torque: float = _p(600.0, "N m", "knee torque cap (both legs)", positive=True)
    hip_torque: float = _p(600.0, "N m", "hip torque cap (both legs)", positive=True)
    shoulder_torque: float = _p(150.0, "N m", "shoulder torque cap", positive=True)
    elbow_torque: float = _p(150.0, "N m", "elbow torque cap", positive=True)
    arm_kp: float = _p(500.0, "N m/rad", "PD stiffness of shoulder and elbow: compliant, since with the hands "
                       "on the rope the legs already fix the loop's 3 degrees of freedom", nonneg=True)
    arm_kd: float = _p(2.0, "N m s/rad", "PD damping of shoulder and elbow", nonneg=True)
    joint_friction: float = _p(0.0, "N m", "dry friction torque in every body joint", nonneg=True)
    ankle_min_deg: float = _p(-20.0, "deg", "ankle limit: plantarflexion (shank tilted back)")
    ankle_max_deg: float = _p(45.0, "deg", "ankle limit: dorsiflexion (shank tilted forward)")
    knee_min_deg: float = _p(-15.0, "deg", "knee limit: extension (table 2)")
    knee_max_deg: float = _p(130.0, "deg", "knee limit: flexion (table 2)")
    hip_min_deg: float = _p(-30.0, "deg", "hip limit: extension (table 2)")
    hip_max_deg: float = _p(120.0, "deg", "hip limit: flexion (table 2, 110-130)")
    shoulder_min_deg: float = _p(-60.0, "deg", "shoulder limit: extension (table 2)")
    shoulder_max_deg: float = _p(180.0, "deg", "shoulder limit: flexion (table 2)")
    elbow_min_deg: float = _p(0.0, "deg", "elbow limit: full extension (table 2)")
    elbow_max_deg: float = _p(150.0, "deg", "elbow limit: flexion (table 2)")
    squat_knee_deg: float = _p(80.0, "deg", "knee flexion of the squat posture (heuristic, action scale)")


@dataclass(frozen=True)
class SeatedParams:
    """Seated rider (seed table 5, Plagenhoef proportions)."""
    height: float = _p(1.75, "m", "rider height (sets segment lengths, table 5)", positive=True)
    mass: float = _p(70.0, "kg", "rider mass (sets segment masses, table 5)", positive=True)
    arms: bool = _p(False, "-", "arms gripping the chain (closes a loop through the hands)")
    kp: float = _p(3000.0, "N m/rad", "PD stiffness of every body motor (target mode)", nonneg=True)
    kd: float = _p(20.0, "N m s/rad", "PD damping of every body motor (explicit: keep kd*physics_dt/I < 2)", nonneg=True)
    muscle_tau: float = _p(0.04, "s", "time constant of every joint servo (sim.muscles = bullet; kp and kd are "
                           "the sim.muscles = python gains)", positive=True)
    max_accel_deg: float = _p(1e5, "deg/s^2", "fastest a joint target speeds up or slows down (sim.muscles = "
                              "bullet): movements slow before their end instead of overshooting", positive=True)
    max_speed_deg: float = _p(360.0, "deg/s", "fastest a joint target moves (muscle speed); the PD "
                              "tracks the moving target", positive=True)
    hip_torque: float = _p(300.0, "N m", "hip torque cap", positive=True)
    knee_torque: float = _p(150.0, "N m", "knee torque cap", positive=True)
    shoulder_torque: float = _p(100.0, "N m", "shoulder torque cap (arms only)", positive=True)
    elbow_torque: float = _p(100.0, "N m", "elbow torque cap (arms only)", positive=True)
    joint_friction: float = _p(0.0, "N m", "dry friction torque in every body joint", nonneg=True)
    hip_min_deg: float = _p(-70.0, "deg", "hip limit: trunk leaned back from upright")
    hip_max_deg: float = _p(30.0, "deg", "hip limit: trunk leaned forward from upright")
    knee_min_deg: float = _p(0.0, "deg", "knee limit: leg straight out (extension)")
    knee_max_deg: float = _p(130.0, "deg", "knee limit: flexion (shank tucked under the seat)")
    shoulder_min_deg: float = _p(-60.0, "deg", "shoulder limit: extension")
    shoulder_max_deg: float = _p(180.0, "deg", "shoulder limit: flexion")
    elbow_min_deg: float = _p(0.0, "deg", "elbow limit: extension")
    elbow_max_deg: float = _p(150.0, "deg", "elbow limit: flexion")


SECTIONS: dict[str, dict[str, type]] = {
    "pendulum": {"sim": SimParams, "pendulum": PendulumParams},
    "standing": {"sim": HumanoidSimParams, "swing": SwingParams, "standing": StandingParams},
    "seated": {"sim": HumanoidSimParams, "swing": SwingParams, "seated": SeatedParams},
}


@dataclass(frozen=True)
class Params:
    """The full parameter set of one model: ``model`` plus one dataclass per section."""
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


def describe(model: str) -> list[tuple[str, Any, str, str]]:
    """Rows ``(dotted name, default, unit, description)`` of every parameter of ``model``."""
    _check_model(model)
    rows = []
    for sname, cls in SECTIONS[model].items():
        for f in dataclasses.fields(cls):
            rows.append((f"{sname}.{f.name}", f.default, f.metadata["unit"], f.metadata["doc"]))
    return rows


def _check_model(model: str) -> None:
    if model not in SECTIONS:
        raise UserError(f"unknown model {model!r}: choose one of {', '.join(MODELS)}")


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


def _field_type(f: dataclasses.Field) -> type:
    return _TYPES[f.type] if isinstance(f.type, str) else f.type


def parse_override(text: str) -> tuple[str, str]:
    """Split ``KEY=VALUE`` from ``--param``."""
    if "=" not in text:
        raise UserError(f"--param {text!r} is not KEY=VALUE (e.g. --param swing.length=2.2)")
    key, value = text.split("=", 1)
    return key.strip(), value.strip()


def load_params(model: str, config: str | Path | None = None,
                overrides: dict[str, Any] | None = None) -> Params:
    """Build and validate the parameters of ``model``.

    ``config`` is an optional TOML file with one table per section; ``overrides``
    maps dotted names to values (strings from the command line are converted).
    Raises :class:`UserError` on unknown keys, wrong types or impossible values.
    """
    _check_model(model)
    values: dict[str, dict[str, Any]] = {s: {} for s in SECTIONS[model]}
    if config is not None:
        path = Path(config)
        if not path.is_file():
            raise UserError(f"config file {path} not found: give the path of a TOML file")
        try:
            data = tomllib.loads(path.read_text())
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise UserError(f"config file {path} is not valid TOML ({exc}): fix the syntax") from None
        for sname, table in data.items():
            if sname not in values:
                raise UserError(f"config file {path}: unknown section [{sname}] for model {model} "
                                f"(sections: {', '.join(values)})")
            if not isinstance(table, dict):
                raise UserError(f"config file {path}: {sname} must be a table [{sname}]")
            for key, val in table.items():
                values[sname][key] = (val, f"{sname}.{key}")
    for dotted, val in (overrides or {}).items():
        sname, _, key = dotted.partition(".")
        if sname not in values or not key:
            raise UserError(f"unknown parameter {dotted!r} for model {model}: "
                            f"see `swingbullet params --model {model}`")
        values[sname][key] = (val, dotted)
    sections = {}
    for sname, cls in SECTIONS[model].items():
        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for key, (val, dotted) in values[sname].items():
            if key not in fields:
                raise UserError(f"unknown parameter {dotted!r} for model {model}: "
                                f"see `swingbullet params --model {model}`")
            f = fields[key]
            v = coerce_value(val, _field_type(f), dotted)
            md = f.metadata
            if md["positive"] and not v > 0:
                raise UserError(f"parameter {dotted} must be positive, got {v}")
            if md["nonneg"] and v < 0:
                raise UserError(f"parameter {dotted} must not be negative, got {v}")
            unit = "" if md["unit"] == "-" else f" {md['unit']}"
            if md.get("minimum") is not None and v < md["minimum"]:
                raise UserError(f"parameter {dotted} must be at least {md['minimum']:g}{unit}, got {v:g}")
            if md.get("maximum") is not None and v > md["maximum"]:
                raise UserError(f"parameter {dotted} must be at most {md['maximum']:g}{unit}, got {v:g}")
            if md["choices"] and v not in md["choices"]:
                raise UserError(f"parameter {dotted} must be one of {', '.join(md['choices'])}, got {v!r}")
            kwargs[key] = v
        sections[sname] = cls(**kwargs)
    params = Params(model, sections)
    _check_consistency(params)
    return params


def _check_consistency(params: Params) -> None:
    """Cross-field rules: limit order, whole control period, geometry."""
    sim = params.sim
    ratio = sim.physics_hz / sim.control_hz
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise UserError(f"control period is not a whole number of physics steps: physics_hz/control_hz = "
                        f"{sim.physics_hz:g}/{sim.control_hz:g} = {ratio:.4g}; choose sim.control_hz dividing "
                        f"sim.physics_hz (e.g. 60 with 240)")
    if params.model != "pendulum" and sim.control_mode == "torque" and sim.physics_hz < TORQUE_MODE_MIN_HZ:
        raise UserError(f"sim.control_mode = torque needs sim.physics_hz >= {TORQUE_MODE_MIN_HZ:g} for the "
                        f"humanoids' joint stops to hold (PyBullet's stops act only once a joint is past them: "
                        f"at 240 Hz a limb under full torque runs 16 deg in); got {sim.physics_hz:g}")
    if sim.muscles == "bullet":
        from .muscles import check_rate  # the implicit muscles' own stability rule
        tau, what = ((params.pendulum.length_tau, "pendulum.length_tau") if params.model == "pendulum" else
                     (params.sections[params.model].muscle_tau, f"{params.model}.muscle_tau"))
        check_rate(sim.physics_hz, tau, what)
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
    if params.model == "pendulum":
        p = params.pendulum
        if p.l_squat <= p.l_stand:
            raise UserError(f"pendulum.l_squat ({p.l_squat:g} m) must be longer than pendulum.l_stand "
                            f"({p.l_stand:g} m): squatting lowers the centre of mass")
    else:
        sw = params.swing
        if sw.length >= sw.pivot_height:
            raise UserError(f"swing.length ({sw.length:g} m) must be shorter than swing.pivot_height "
                            f"({sw.pivot_height:g} m) so the seat clears the ground")
        if params.model == "standing" and params.standing.grip_height >= sw.length:
            raise UserError(f"standing.grip_height ({params.standing.grip_height:g} m) must be below the "
                            f"pivot: less than swing.length ({sw.length:g} m)")
