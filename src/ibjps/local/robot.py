"""The four-wheel-drive differential (skid-steer) robot of the paper's Fig. 7 and Eq. (7).

The four wheels sit at the corners of a rectangle, parallel to the body's x axis; ``a = D/2`` is half the
wheelbase D (front-rear), ``b = H/2`` half the track H (left-right). For a body twist (v, w) the left wheels
A, B and the right wheels C, D turn at (Eq. 7)::

    V_A = V_B = v - w (a + b)        V_C = V_D = v + w (a + b)

so ``a + b`` acts as the lever arm of the skid-steer model. Positive w turns left (counter-clockwise), the
ROS convention. The inverse (wheels -> twist) is the least-squares solution of the same four equations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ibjps.local.paramspec import check_fields, param


@dataclass(frozen=True)
class FourWheelDiffDrive:
    """Geometry and limits of a 4WD differential robot. Every field is declared with its unit, range and
    meaning (:func:`~ibjps.local.paramspec.param`; listed by :func:`ibjps.local.params.parameter_table`).

    The defaults are the paper's: 0.206 m between the wheel centres of the two sides (its real robot) and a
    top speed of 1.5 m/s (its simulation; the real robot does 1.2 m/s).
    """

    half_wheelbase_m: float = param(
        0.1, unit="m", gt=0,
        doc="a = D/2, half the wheelbase (front-rear distance of the wheel centres), metres.")
    half_track_m: float = param(
        0.103, unit="m", gt=0,
        doc="b = H/2, half the track (left-right distance of the wheel centres), metres.")
    max_vel_x: float = param(1.5, unit="m/s", gt=0, doc="forward speed limit, m/s (ROS ``max_vel_x``).")
    min_vel_x: float = param(
        0.0, unit="m/s", constraint="<= max_vel_x",
        doc="lowest forward speed the local planner may choose, m/s (ROS ``min_vel_x``; < 0 allows reversing).")
    max_vel_theta: float = param(2.0, unit="rad/s", gt=0, doc="angular speed limit, rad/s (ROS ``max_vel_theta``).")
    acc_lim_x: float = param(
        1.5, unit="m/s^2", gt=0,
        doc="linear acceleration limit, m/s^2 (ROS ``acc_lim_x``); also the braking limit.")
    acc_lim_theta: float = param(
        4.0, unit="rad/s^2", gt=0,
        doc="angular acceleration limit, rad/s^2 (ROS ``acc_lim_theta``).")
    max_wheel_vel: float = param(
        2.0, unit="m/s", gt=0,
        doc="limit on every wheel's ground speed |V_A..V_D|, m/s (the motors' limit).")
    robot_radius: float = param(
        0.25, unit="m", gt=0,
        doc="radius of the circle that contains the robot, metres (used when ``footprint_m`` is None).")
    footprint_m: tuple[float, float] | None = param(
        None, unit="m", gt=0,
        doc="optional rectangular footprint ``(length, width)`` in metres, centred on the robot's origin; collision "
            "checks then cover the rectangle with circles (see :meth:`collision_circles`).")
    escape_vel: float = param(-0.2, unit="m/s", lt=0, doc="speed of the back-off recovery, m/s (negative = backwards).")

    def __post_init__(self):
        check_fields(self, "robot")  # each field against its param() declaration
        if not self.min_vel_x <= self.max_vel_x:
            raise ValueError(f"robot parameter min_vel_x must be <= max_vel_x ({self.max_vel_x!r}), "
                             f"got {self.min_vel_x!r}")

    # ------------------------------------------------------------------ Eq. (7)
    @property
    def lever_m(self) -> float:
        """a + b, the lever arm of Eq. (7), metres."""
        return self.half_wheelbase_m + self.half_track_m

    def wheel_speeds(self, v, w):
        """Eq. (7): ground speeds ``(V_A, V_B, V_C, V_D)`` in m/s of the wheels for twist ``(v, w)``
        (A, B on the left, C, D on the right). Scalars or arrays."""
        v = np.asarray(v, dtype=float)
        w = np.asarray(w, dtype=float)
        left = v - w * self.lever_m
        right = v + w * self.lever_m
        out = (left, left.copy(), right, right.copy())
        return tuple(float(x) for x in out) if left.ndim == 0 else out

    def body_velocity(self, v_a, v_b, v_c, v_d):
        """Inverse of Eq. (7): the twist ``(v, w)`` that best explains four wheel speeds (least squares;
        exact when the two wheels of each side agree)."""
        left = (np.asarray(v_a, dtype=float) + np.asarray(v_b, dtype=float)) / 2
        right = (np.asarray(v_c, dtype=float) + np.asarray(v_d, dtype=float)) / 2
        v = (left + right) / 2
        w = (right - left) / (2 * self.lever_m)
        return (float(v), float(w)) if v.ndim == 0 else (v, w)

    def feasible(self, v, w, tol: float = 1e-9):
        """True where ``(v, w)`` respects the speed limits and every wheel's speed limit."""
        v = np.asarray(v, dtype=float)
        w = np.asarray(w, dtype=float)
        return ((v <= self.max_vel_x + tol) & (v >= min(self.min_vel_x, self.escape_vel) - tol)
                & (np.abs(w) <= self.max_vel_theta + tol)
                & (np.abs(v) + np.abs(w) * self.lever_m <= self.max_wheel_vel + tol))

    def clamp(self, v: float, w: float) -> tuple[float, float]:
        """The command ``(v, w)`` brought within the limits while keeping its curvature w/v.

        Scaling both by one factor keeps the robot on the arc it asked for, where clipping each would
        change the turn; a wheel over its limit scales the pair the same way. (Reversing below
        ``min_vel_x`` is allowed down to ``escape_vel``, the back-off recovery's speed.)"""
        v, w = float(v), float(w)
        if not (math.isfinite(v) and math.isfinite(w)):
            return 0.0, 0.0
        scale = 1.0
        vmin = min(self.min_vel_x, self.escape_vel)
        if v > self.max_vel_x:
            scale = min(scale, self.max_vel_x / v)
        if v < vmin:
            scale = min(scale, vmin / v)
        if abs(w) > self.max_vel_theta:
            scale = min(scale, self.max_vel_theta / abs(w))
        wheel = abs(v) + abs(w) * self.lever_m
        if wheel > self.max_wheel_vel:
            scale = min(scale, self.max_wheel_vel / wheel)
        return v * scale, w * scale

    # ------------------------------------------------------------------ motion
    @staticmethod
    def integrate(pose, v: float, w: float, dt: float) -> tuple[float, float, float]:
        """Pose ``(x, y, yaw)`` after driving the twist ``(v, w)`` for ``dt`` seconds (exact arc; the yaw
        is wrapped to (-pi, pi])."""
        x, y, th = (float(c) for c in pose)
        if abs(w) < 1e-9:
            x += v * dt * math.cos(th)
            y += v * dt * math.sin(th)
        else:
            r = v / w
            th1 = th + w * dt
            x += r * (math.sin(th1) - math.sin(th))
            y -= r * (math.cos(th1) - math.cos(th))
            th = th1
        return x, y, wrap_angle(th)

    def collision_circles(self) -> np.ndarray:
        """(K, 3) ``[offset_x, offset_y, radius]`` in the body frame: circles whose union contains the
        footprint (one circle of ``robot_radius`` without a rectangular footprint)."""
        if self.footprint_m is None:
            return np.array([[0.0, 0.0, self.robot_radius]])
        length, width = self.footprint_m
        k = max(1, math.ceil(length / width))  # circles along the long side, each covering a length/k x width box
        seg = length / k
        r = math.hypot(seg / 2, width / 2)
        xs = -length / 2 + seg * (np.arange(k) + 0.5)
        return np.stack([xs, np.zeros(k), np.full(k, r)], axis=1)

    @property
    def outer_radius_m(self) -> float:
        """Radius of a circle around the origin that contains the whole robot, metres."""
        c = self.collision_circles()
        return float(np.max(np.hypot(c[:, 0], c[:, 1]) + c[:, 2]))

    def stopping_distance(self, v: float) -> float:
        """Distance needed to brake from speed ``v`` at ``acc_lim_x`` (metres)."""
        return v * v / (2 * self.acc_lim_x)


def wrap_angle(a):
    """Angle(s) wrapped to (-pi, pi]."""
    out = np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)
    return float(out) if out.ndim == 0 else out

