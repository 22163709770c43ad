"""The constant-velocity predictor: exact centres, radii that grow with the propagated covariance and the
turning allowance, and the capsule format the DWA takes."""

import math
from dataclasses import replace

import numpy as np
import pytest

from ibjps.local.costmap import LocalMap
from ibjps.local.dwa import DWAPlanner
from ibjps.local.params import DWAParams
from ibjps.local.predictor import ConstantVelocityPredictor, Predictor, constant_velocity_capsules
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.local.tracker import KalmanTracker, Track


def track(x=1.0, y=2.0, vx=0.8, vy=-0.6, radius=0.3, cov=None, moving=True, t=0.0, id=0):
    cov = np.diag([0.01, 0.01, 0.04, 0.04]) if cov is None else cov
    return Track(id, x, y, vx, vy, radius, cov, moving, True, 10, t, t)


def test_it_is_a_predictor():
    assert isinstance(ConstantVelocityPredictor(DWAParams()), Predictor)


def test_centres_are_exact_for_a_noise_free_constant_velocity_track():
    p = replace(DWAParams(), track_accel_noise=1e-20)
    times = np.linspace(0.1, 5.0, 50)
    out = ConstantVelocityPredictor(p).predict([track(cov=np.zeros((4, 4)))], times)
    assert out.shape == (1, 50, 6)
    np.testing.assert_allclose(out[0, :, 0], 1.0 + 0.8 * times, atol=1e-12)
    np.testing.assert_allclose(out[0, :, 1], 2.0 - 0.6 * times, atol=1e-12)
    # the capsule reaches back to where it would be coming back at predict_reversal times its speed
    np.testing.assert_allclose(out[0, :, 2], 1.0 - 0.8 * p.predict_reversal * times, atol=1e-12)
    np.testing.assert_allclose(out[0, :, 3], 2.0 + 0.6 * p.predict_reversal * times, atol=1e-12)
    # without reversal it may still stop: the capsule reaches back to where it is now
    still = ConstantVelocityPredictor(replace(p, predict_reversal=0.0)).predict([track(cov=np.zeros((4, 4)))], times)
    np.testing.assert_allclose(still[0, :, 2:4], np.tile([1.0, 2.0], (50, 1)), atol=1e-12)
    # no uncertainty: only the turning allowance, moving_uncertainty * speed * t
    np.testing.assert_allclose(out[0, :, 4], 0.3 + p.moving_uncertainty * 1.0 * times, atol=1e-9)
    np.testing.assert_allclose(out[0, :, 5], 1.0 + p.moving_uncertainty, atol=1e-9)


def test_the_radius_grows_with_the_propagated_covariance_up_to_the_cap():
    p = DWAParams()
    times = np.linspace(0.05, 8.0, 160)
    tr = track()
    out = constant_velocity_capsules([tr], times, p)
    r = out[0, :, 4]
    assert np.all(np.diff(r) >= 0) and r[0] > tr.radius
    assert r[-1] == pytest.approx(tr.radius + p.predict_max_growth_m)
    # at 1 s: sigma of the position = sqrt(0.01 + 0.04 + q / 3)
    k = int(np.argmin(abs(times - 1.0)))
    sd = math.sqrt(0.01 + 0.04 * times[k] ** 2 + p.track_accel_noise * times[k] ** 3 / 3)
    assert r[k] == pytest.approx(tr.radius + p.predict_sigma * sd + p.moving_uncertainty * tr.speed * times[k])
    # speed bounds every point's motion between steps: centre speed plus the radius' growth rate
    step = np.diff(times)
    growth_rate = np.diff(r) / step
    assert np.all(out[0, 1:, 5] >= tr.speed + growth_rate - 1e-9)
    assert np.all(out[0, :-1, 5] >= tr.speed + growth_rate - 1e-9)


def test_the_radius_never_shrinks_even_when_the_covariance_would():
    # a position-velocity correlation of the wrong sign makes the predicted position covariance shrink at
    # first; the radius must not
    cov = np.array([[0.2, 0, -0.15, 0], [0, 0.2, 0, -0.15], [-0.15, 0, 0.2, 0], [0, -0.15, 0, 0.2]])
    r = constant_velocity_capsules([track(cov=cov, vx=0.0, vy=0.0)], np.linspace(0.0, 2.0, 41), DWAParams())[0, :, 4]
    assert np.all(np.diff(r) >= 0)


def test_only_moving_tracks_are_predicted_but_any_can_be_asked_for():
    pred = ConstantVelocityPredictor(DWAParams())
    tracks = [track(id=0), track(id=1, moving=False)]
    assert pred.predict(tracks, [0.5, 1.0]).shape == (1, 2, 6)
    assert pred.capsules(tracks, np.linspace(0, 10, 11)).shape == (2, 11, 6)
    assert pred.predict([], [0.5, 1.0]).shape == (0, 2, 6)
    with pytest.raises(ValueError):
        pred.predict(tracks, [1.0, 0.5])


def test_now_later_than_the_track_moves_it_on():
    pred = ConstantVelocityPredictor(DWAParams())
    a = pred.predict([track(t=10.0)], [0.5], now=10.3)
    b = pred.predict([track(t=10.0)], [0.8])
    np.testing.assert_allclose(a, b)


def test_the_dwa_takes_the_prediction_and_keeps_clear():
    import ibjps

    p = DWAParams()
    planner = DWAPlanner(FourWheelDiffDrive(), p)
    lm = LocalMap(ibjps.GridMap(np.zeros((30, 30), bool)))
    pose, goal = (5.0, 15.0, 0.0), (8.0, 15.0)
    path = np.array([pose[:2], goal])
    # a person 1.5 m ahead coming straight at the robot
    person = track(x=6.5, y=15.0, vx=-1.0, vy=0.0, radius=0.3)
    moving = ConstantVelocityPredictor(p).predict([person], planner.times())
    assert moving.shape == (1, p.sim_steps, 6)
    free = planner.compute(lm, pose, (0.5, 0.0), goal, path)
    met = planner.compute(lm, pose, (0.5, 0.0), goal, path, moving=moving)
    assert free.status == "ok" and free.v > 0.4
    assert met.status != "ok" or met.v < free.v - 0.1 or abs(met.w) > 0.3


def test_a_tracked_disc_end_to_end():
    # tracker snapshots feed the predictor: a disc at 1 m/s is predicted 1 s ahead within its radius
    p = DWAParams()
    tracker = KalmanTracker(p)
    for k in range(30):
        t = 0.1 * k
        a = np.linspace(-math.pi / 2, math.pi / 2, 15) + math.pi  # the half facing the sensor at the origin
        pts = np.stack([-2.0 + t + 0.25 * np.cos(a) + 2.5, 0.25 * np.sin(a) + 2.0], 1)
        tracker.update(pts, t, origin=(0.0, -1.0))
    (tr,) = tracker.moving_tracks()
    out = ConstantVelocityPredictor(p).predict([tr], [1.0])
    truth = (-2.0 + 2.9 + 1.0 + 2.5, 2.0)
    assert math.hypot(out[0, 0, 0] - truth[0], out[0, 0, 1] - truth[1]) < out[0, 0, 4] - 0.25
