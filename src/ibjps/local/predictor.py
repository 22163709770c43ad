"""Where tracked obstacles will be: capsules over time for the DWA (``DWAPlanner.compute(moving=...)``).

A :class:`Predictor` turns tracks (:class:`~ibjps.local.tracker.Track`) into an array (K, len(times), 6) of
rows ``[ax, ay, bx, by, radius, speed]``: at ``times[k]`` seconds ahead the obstacle is within ``radius`` of
the segment a-b, and none of its points moves faster than ``speed`` (the DWA's test between two steps
relies on it). Other motion models (along a corridor, social forces ...) are other predictors.

:class:`ConstantVelocityPredictor`: the centre goes on at the track's velocity (end a of the capsule), but
the obstacle may stop or turn back at any moment: its speed along its line is anywhere in
``[-predict_reversal * v, v]``, so end b is where it would be coming back (a real obstacle's turning back is
what constant velocity gets most wrong, and nothing says when it comes). The radius grows
with the time ahead ``t`` for two reasons: the position's uncertainty, ``predict_sigma`` standard
deviations of the position covariance that the same constant-velocity model propagates (the largest
eigenvalue of the position block of ``F P F^T + Q(t)``), and the turning allowance ``moving_uncertainty *
speed * t`` (a person may turn aside whatever the velocity says); together capped at
``predict_max_growth_m``, and never shrinking with ``t``. ``speed`` is the track's speed plus the fastest
growth of the radius next to that step.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from ibjps.local.params import DWAParams
from ibjps.local.tracker import Track, cv_transition_stack


@runtime_checkable
class Predictor(Protocol):
    """A motion model of tracked obstacles."""

    def predict(self, tracks: Sequence[Track], times, now: float | None = None) -> np.ndarray:
        """(K, len(times), 6) ``[ax, ay, bx, by, radius, speed]`` of the moving ones among ``tracks`` at
        ``times`` seconds after ``now`` (each track's own time ``Track.t`` when None)."""
        ...


def constant_velocity_capsules(tracks: Sequence[Track], times, params: DWAParams,
                               now: float | None = None) -> np.ndarray:
    """(len(tracks), len(times), 6) the constant-velocity prediction of every one of ``tracks`` (moving or
    not) at ``times`` (ascending, >= 0) seconds after ``now`` (default: each track's time ``Track.t``)."""
    times = np.asarray(times, dtype=float).reshape(-1)
    if len(times) and (not np.isfinite(times).all() or times[0] < 0 or np.any(np.diff(times) < 0)):
        raise ValueError("prediction times must be finite, >= 0 and ascending")
    out = np.empty((len(tracks), len(times), 6))
    for k, tr in enumerate(tracks):
        ahead = times + (0.0 if now is None else max(0.0, now - tr.t))
        cx = tr.x + tr.vx * ahead
        cy = tr.y + tr.vy * ahead
        growth = _growth(tr, ahead, params)
        out[k, :, 0], out[k, :, 1] = cx, cy
        # it may stop or turn back: the capsule reaches back along its line of motion to where it would be
        # coming back at predict_reversal times its speed
        back = params.predict_reversal * ahead
        out[k, :, 2] = tr.x - tr.vx * back
        out[k, :, 3] = tr.y - tr.vy * back
        out[k, :, 4] = tr.radius + growth
        out[k, :, 5] = tr.speed + _adjacent_rate(growth, ahead)
    return out


def _growth(tr: Track, ahead: np.ndarray, params: DWAParams) -> np.ndarray:
    """Radius growth at each time ahead: covariance term plus turning allowance, capped, non-decreasing."""
    # every time ahead at once: F(t) P F(t)^T + Q(t), stacked, its position block's largest eigenvalue
    F, Q = cv_transition_stack(ahead, params.track_accel_noise)
    Pp = (F @ tr.cov @ np.swapaxes(F, 1, 2) + Q)[:, :2, :2]
    sd = np.sqrt(np.maximum(np.linalg.eigvalsh(Pp)[:, -1], 0.0)) if len(ahead) else np.empty(0)
    growth = params.predict_sigma * sd + params.moving_uncertainty * tr.speed * ahead
    # the propagated covariance may shrink at first (negative position-velocity correlation): never let the
    # radius do so, the DWA's between-step test assumes no faster growth than ``speed`` says
    return np.minimum(np.maximum.accumulate(growth), params.predict_max_growth_m) if len(growth) else growth


def _adjacent_rate(growth: np.ndarray, ahead: np.ndarray) -> np.ndarray:
    """At each step the faster of the radius growth rates over the intervals before and after it."""
    if len(growth) < 2:
        return np.zeros(len(growth))
    dt = np.diff(ahead)
    rate = np.where(dt > 0, np.diff(growth) / np.where(dt > 0, dt, 1.0), 0.0)
    before = np.concatenate([[rate[0]], rate])
    after = np.concatenate([rate, [rate[-1]]])
    return np.maximum(before, after)


class ConstantVelocityPredictor:
    """Constant-velocity prediction of the moving tracks (see the module docstring)."""

    def __init__(self, params: DWAParams | None = None):
        self.params = params or DWAParams()

    def predict(self, tracks: Sequence[Track], times, now: float | None = None) -> np.ndarray:
        return constant_velocity_capsules([tr for tr in tracks if tr.moving], times, self.params, now)

    def capsules(self, tracks: Sequence[Track], times, now: float | None = None) -> np.ndarray:
        """The same array for every one of ``tracks``, moving or not, over any ``times`` (a longer horizon
        to decide whether to wait or go round)."""
        return constant_velocity_capsules(tracks, times, self.params, now)
