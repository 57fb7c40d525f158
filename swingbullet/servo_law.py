"""The implicit muscles' servo law: what PyBullet's joint motor solves, when it is stable, how it brakes.

``sim.muscles = bullet`` (:mod:`.muscles` steps it). Each actuated joint is a PyBullet POSITION_CONTROL
motor, which Bullet solves as a velocity constraint with a force cap at every physics step
(btMultiBodyJointMotor): it asks for the joint rate

    v* = v_ref + (q_ref - q) / tau          (first-order servo, time constant tau s)

and gets it with whatever torque |T| <= T_max that takes, computed implicitly with the whole body's inertia.
So the muscle is stable at any physics step below tau (``MAX_STEP_OVER_TAU``, :func:`check_rate`),
approaches its target exponentially (slowing before it instead of slamming into it; the discrete gain
:func:`position_gain`), holds a posture without the ringing of a stiff explicit PD, and saturates at its
torque cap.

Eccentric capacity. A muscle that brakes (its torque opposes the joint's motion,
the muscle lengthening) holds more than its isometric force: 1.5-1.9 times in
isolated muscle (Katz 1939, J. Physiol. 96, 45), 1.4-1.7 times in people's knee
muscles under electrical stimulation, but only 0.9-1.2 times in their maximal
voluntary torques (Pain, Young, Kim & Forrester 2013, J. Biomech. 46, 645; the
"differential activation" of Yeadon, King & Wilson 2006, J. Biomech. 39, 476).
Per control step, a servo joint whose drive v* - v (v* the rate the servo asks
for) opposes its rate v gets the cap T_max (1 + (e - 1) min(1, |v| / ECC_RAMP)), e the
rider's ``eccentric`` ratio per joint (1: the symmetric cap; the concentric side
keeps T_max, no Hill drop with speed, a stated simplification). The cap is set
once per control step (1/60 s, about a muscle's activation time constant,
10-40 ms: Zajac 1989, Crit. Rev. Biomed. Eng. 17, 359), so a torque that
reverses within a step keeps it for that step. Measured (seated heuristic, issue 9): re-evaluated at every
physics step, or smoothed over a band of the drive, the half-cycle amplitudes converge in the step no
better; what does not converge at 480 Hz is the chain's pitch mode (see ``SeatedSimParams``).

Source of the servo law: the velocity-constraint motor of Featherstone
multibodies in Bullet (Coumans, Bullet Physics SDK, btMultiBodyJointMotor);
a first-order position servo with a torque limit is the "rate-limited PD with
a torque limit" joint-level muscle of e.g. Anderson & Pandy 2001 (J. Biomech.
Eng. 123, 381) simplified to one time constant.
"""

from __future__ import annotations

import math

from .errors import UserError

MAX_STEP_OVER_TAU = 0.5  # physics step / servo time constant above which the servo is refused (stable < 1)
# rad/s (m/s): lengthening speed at which the eccentric cap reaches its plateau (Katz 1939: the force rises
# steeply at small lengthening speeds, about a tenth of the maximal shortening speed, ~10 rad/s at hip and knee)
ECC_RAMP = 1.0


def check_rate(physics_hz: float, tau: float, what: str) -> None:
    """UserError when the physics step is too coarse for a servo of time constant ``tau`` s."""
    if tau <= 0:
        raise UserError(f"{what} must be > 0 s, got {tau:g}")
    if 1.0 / physics_hz > MAX_STEP_OVER_TAU * tau:
        need = 1.0 / (MAX_STEP_OVER_TAU * tau)
        raise UserError(f"sim.physics_hz = {physics_hz:g} is too coarse for the implicit muscles ({what} = "
                        f"{tau:g} s needs a physics step under {MAX_STEP_OVER_TAU:g} tau): raise sim.physics_hz "
                        f"to at least {math.ceil(need):g}, or {what}, or use sim.muscles = python")


def position_gain(dt: float, tau: float) -> float:
    """Bullet's positionGain for a servo of time constant ``tau`` s at physics step ``dt`` s: 1 - exp(-dt/tau).

    It makes the discrete servo decay exactly as exp(-t/tau) at every physics step (dt/tau, the Euler gain,
    makes it ~dt/(2 tau) faster: 5 % at 240 Hz, tau = 0.04 s).
    """
    return float(-math.expm1(-dt / float(tau)))


__all__ = ["ECC_RAMP", "MAX_STEP_OVER_TAU", "check_rate", "position_gain"]
