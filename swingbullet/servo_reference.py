"""The servo reference of the implicit muscles: q_ref and v_ref, moved once per control step.

Each servo (:mod:`.servo_law`) follows a reference that moves toward the commanded target at no more than
the muscle's speed and acceleration (:func:`.servo_profile.trapezoid` per joint, the same rate limit as
``sim.muscles = python``). With the standing rider's hand loop (:mod:`.hand_loop`) the loop's leaders move
on one straight line in joint space and its followers follow their references. The servo is sent the
reference's mid-step position at its rate over the step (no lag, no lead on average).
"""

from __future__ import annotations

from .servo_profile import trapezoid


class ServoReference:
    """The reference's move per control step, as methods of :class:`.muscles.ImplicitMuscles` (its state).

    State used: ``ref`` and ``ref_rate`` (rad or m, rad/s or m/s, per actuated joint), ``_n`` joints,
    ``_T`` the control step s, ``_vmax`` / ``_amax`` the muscles' speeds and accelerations, and the hand
    loop's ``_coupling``, ``_leaders`` and ``_followers``.
    """

    def _advance_reference(self, target: list[float]) -> list[float]:
        """The reference's move over this control step toward ``target`` (:func:`trapezoid` per joint), the hand
        loop's leaders on one straight line in joint space (their speed and acceleration scaled by their share)."""
        T = self._T
        out = [0.0] * self._n
        share = self._sync_shares(target) if self._leaders else None
        for k in range(self._n):
            a, vmax = self._amax[k], self._vmax[k]
            if share is not None and k in share:
                vmax *= share[k]
                a *= share[k] if share[k] > 0.0 else 1.0
            out[k], self.ref_rate[k] = trapezoid(target[k] - self.ref[k], self.ref_rate[k], a, vmax, T)
        return out

    def _reference_step(self, target: list[float]) -> tuple[list[float], list[float]]:
        """Without a hand loop: the reference moved toward ``target`` (:func:`trapezoid`); returns the servo's
        mid-step positions and rates, rad (m) and rad/s (m/s), as :meth:`send` sends them."""
        T, ref, rate, amax, vmax = self._T, self.ref, self.ref_rate, self._amax, self._vmax
        pos, vel, new = [], [], []
        for k in range(self._n):
            r = ref[k]
            dr, rate[k] = trapezoid(target[k] - r, rate[k], amax[k], vmax[k], T)
            pos.append(r + 0.5 * dr)
            vel.append(dr / T)
            new.append(r + dr)
        self.ref = new
        return pos, vel

    def _sync_shares(self, target: list[float]) -> dict[int, float]:
        """Leaders (hand loop): each one's speed share, its remaining distance over the largest one's (0-1)."""
        dist = {k: abs(target[k] - self.ref[k]) for k in self._leaders}
        far = max(dist.values())
        return {k: (d / far if far > 0.0 else 1.0) for k, d in dist.items()}

    def _follow_step(self, dr: list[float]) -> tuple[list[float], list[float]]:
        """Hand loop: the followers' move over this step and mid-step positions from the leaders' references."""
        ref, T = self.ref, self._T
        mid = [ref[k] + 0.5 * dr[k] for k in range(self._n)]
        end = [ref[k] + dr[k] for k in range(self._n)]
        for k, m, e in zip(self._followers, self._coupling.follow(mid), self._coupling.follow(end)):
            mid[k], dr[k] = m, e - ref[k]
            self.ref_rate[k] = dr[k] / T
        return dr, mid
