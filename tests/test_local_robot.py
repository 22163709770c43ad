"""The 4WD differential robot: Eq. (7) values, its inverse, limits, exact arc integration."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ibjps.local import FourWheelDiffDrive, wrap_angle

ROBOT = FourWheelDiffDrive(half_wheelbase_m=0.1, half_track_m=0.103)


def test_eq7_values_by_hand():
    # a + b = 0.203: V_A = V_B = v - w (a+b), V_C = V_D = v + w (a+b)
    va, vb, vc, vd = ROBOT.wheel_speeds(1.0, 2.0)
    assert (va, vb) == pytest.approx((1.0 - 0.406, 1.0 - 0.406))
    assert (vc, vd) == pytest.approx((1.406, 1.406))
    assert ROBOT.wheel_speeds(0.0, 0.0) == (0.0, 0.0, 0.0, 0.0)
    # turning on the spot: the two sides run in opposite directions
    va, _, vc, _ = ROBOT.wheel_speeds(0.0, 1.0)
    assert va == pytest.approx(-0.203) and vc == pytest.approx(0.203)


@settings(max_examples=200, deadline=None)
@given(st.floats(-2, 2), st.floats(-3, 3))
def test_inverse_kinematics_round_trip(v, w):
    assert ROBOT.body_velocity(*ROBOT.wheel_speeds(v, w)) == pytest.approx((v, w), abs=1e-12)


def test_inverse_is_least_squares_when_sides_disagree():
    v, w = ROBOT.body_velocity(1.0, 0.8, 1.2, 1.4)
    assert v == pytest.approx(1.1)
    assert w == pytest.approx((1.3 - 0.9) / (2 * 0.203))


def test_wheel_speeds_vectorised():
    va, vb, vc, vd = ROBOT.wheel_speeds(np.array([0.0, 1.0]), np.array([1.0, 0.0]))
    assert va.shape == (2,) and np.allclose(vc, [0.203, 1.0])


@settings(max_examples=300, deadline=None)
@given(st.floats(-5, 5), st.floats(-8, 8))
def test_clamp_respects_every_limit_and_keeps_the_curvature(v, w):
    cv, cw = ROBOT.clamp(v, w)
    assert ROBOT.feasible(cv, cw)
    for wheel in ROBOT.wheel_speeds(cv, cw):
        assert abs(wheel) <= ROBOT.max_wheel_vel + 1e-9
    # one scale factor for both: the arc w / v is kept
    assert cv * w == pytest.approx(cw * v, abs=1e-9)
    if ROBOT.feasible(v, w):
        assert (cv, cw) == (v, w)


def test_clamp_turns_nan_into_a_stop():
    assert ROBOT.clamp(float("nan"), 1.0) == (0.0, 0.0)


def test_integrate_is_the_exact_arc():
    # a quarter circle of radius 1: start at the origin facing +x, turn left
    x, y, th = FourWheelDiffDrive.integrate((0.0, 0.0, 0.0), 1.0, 1.0, math.pi / 2)
    assert (x, y, th) == pytest.approx((1.0, 1.0, math.pi / 2))
    # many small steps agree with one large step
    pose = (0.3, -0.2, 0.5)
    for _ in range(1000):
        pose = FourWheelDiffDrive.integrate(pose, 0.7, -0.4, 0.002)
    assert pose == pytest.approx(FourWheelDiffDrive.integrate((0.3, -0.2, 0.5), 0.7, -0.4, 2.0), abs=1e-9)
    assert FourWheelDiffDrive.integrate((1, 2, 3), 0.0, 0.0, 1.0) == pytest.approx((1, 2, wrap_angle(3)))


def test_wrap_angle():
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi / 2 - 2 * math.pi) == pytest.approx(-math.pi / 2)
    assert np.allclose(wrap_angle(np.array([0.0, 7.0])), [0.0, 7.0 - 2 * math.pi])


def test_rectangular_footprint_is_covered_by_its_circles():
    r = FourWheelDiffDrive(footprint_m=(0.6, 0.3))
    c = r.collision_circles()
    rng = np.random.default_rng(0)
    pts = rng.uniform([-0.3, -0.15], [0.3, 0.15], size=(2000, 2))
    inside = np.min(np.hypot(pts[:, None, 0] - c[None, :, 0], pts[:, None, 1] - c[None, :, 1]) - c[None, :, 2],
                    axis=1) <= 1e-12
    assert inside.all()
    assert r.outer_radius_m >= math.hypot(0.3, 0.15) - 1e-12


@pytest.mark.parametrize("bad", [dict(max_vel_x=0), dict(robot_radius=-1), dict(acc_lim_x=float("nan")),
                                 dict(min_vel_x=5.0), dict(escape_vel=0.1), dict(footprint_m=(1.0,))])
def test_bad_robot_parameters_are_refused(bad):
    with pytest.raises(ValueError):
        FourWheelDiffDrive(**bad)
