"""The multi-target tracker, driven by ray-cast laser scans of discs and boxes with realistic noise: range
noise, angular jitter and missing returns, from a sensor that may itself move."""

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest

from ibjps.local.params import DWAParams
from ibjps.local.tracker import KalmanTracker, Track, cluster_points, enclosing_circle

BEAMS = 180  # a coarse 360-degree laser: neighbouring hits 0.21 m apart at 6 m
INC = 2 * math.pi / BEAMS
RANGE_M = 8.0
RANGE_NOISE = 0.02  # m, standard deviation
ANGLE_JITTER = 0.1 * INC  # rad, standard deviation of the true beam direction about the nominal one
MISSING = 0.05  # fraction of returns lost
DT = 0.1  # scan period, s
SEEDS = range(3)


@dataclass(frozen=True)
class Disc:
    x: float
    y: float
    r: float


@dataclass(frozen=True)
class Box:
    x: float
    y: float
    half: float
    yaw: float = 0.0


def _ray_disc(ox, oy, c, s, d: Disc):
    fx, fy = ox - d.x, oy - d.y
    b = fx * c + fy * s
    disc = b * b - (fx * fx + fy * fy - d.r * d.r)
    out = np.full(c.shape, np.inf)
    ok = disc >= 0
    t = -b[ok] - np.sqrt(disc[ok])
    out[ok] = np.where(t > 0, t, np.inf)
    return out


def _ray_box(ox, oy, c, s, b: Box):
    # slab test in the box's frame
    cy, sy = math.cos(b.yaw), math.sin(b.yaw)
    px, py = (ox - b.x) * cy + (oy - b.y) * sy, -(ox - b.x) * sy + (oy - b.y) * cy
    dx, dy = c * cy + s * sy, -c * sy + s * cy
    with np.errstate(divide="ignore", invalid="ignore"):
        t1x, t2x = (-b.half - px) / dx, (b.half - px) / dx
        t1y, t2y = (-b.half - py) / dy, (b.half - py) / dy
    tmin = np.maximum(np.minimum(t1x, t2x), np.minimum(t1y, t2y))
    tmax = np.minimum(np.maximum(t1x, t2x), np.maximum(t1y, t2y))
    return np.where((tmax >= tmin) & (tmin > 0), tmin, np.inf)


def scan(shapes, origin, rng, beams=BEAMS) -> np.ndarray:
    """(N, 2) world hits of a 360-degree laser at ``origin``: exact ranges to the nearest surface along a
    jittered beam, Gaussian range noise, some returns missing; reported at the nominal beam angle."""
    ox, oy = origin
    nominal = np.arange(beams) * (2 * math.pi / beams)
    true = nominal + rng.normal(0.0, ANGLE_JITTER, beams)
    c, s = np.cos(true), np.sin(true)
    rng_m = np.full(beams, np.inf)
    for sh in shapes:
        rng_m = np.minimum(rng_m, _ray_disc(ox, oy, c, s, sh) if isinstance(sh, Disc) else _ray_box(ox, oy, c, s, sh))
    rng_m = rng_m + rng.normal(0.0, RANGE_NOISE, beams)
    keep = (rng_m < RANGE_M) & (rng.random(beams) >= MISSING)
    return np.stack([ox + rng_m[keep] * np.cos(nominal[keep]), oy + rng_m[keep] * np.sin(nominal[keep])], 1)


def run(world, until, origin=lambda t: (0.0, 0.0), params=None, rng=None, tracker=None, t0=0.0):
    """Scan ``world(t)`` (a list of shapes) every DT from ``t0`` to ``until``; yields (t, tracker, labels)."""
    tracker = tracker or KalmanTracker(params or DWAParams())
    for k in range(int(round((until - t0) / DT)) + 1):
        t = t0 + k * DT
        o = origin(t)
        labels = tracker.update(scan(world(t), o, rng), t, origin=o, angle_increment=INC)
        yield t, tracker, labels


def confirmed(tracker) -> list[Track]:
    return [tr for tr in tracker.tracks() if tr.confirmed]


# --- pieces ---------------------------------------------------------------------------------------------

def test_enclosing_circle_is_the_smallest():
    rng = np.random.default_rng(0)
    for _ in range(20):
        pts = rng.normal(size=(int(rng.integers(2, 60)), 2))
        cx, cy, r = enclosing_circle(pts)
        d = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)
        assert d.max() <= r + 1e-9
        # on the boundary: two diametral points or three not in one half circle; a smaller circle
        # centred anywhere near misses a point
        for dx, dy in ((1e-3, 0), (-1e-3, 0), (0, 1e-3), (0, -1e-3)):
            assert np.hypot(pts[:, 0] - cx - dx, pts[:, 1] - cy - dy).max() > r - 1e-12
    # an arc along the scan order (the cubic worst case of the incremental construction)
    a = np.linspace(0, math.pi / 2, 400)
    assert enclosing_circle(np.stack([np.cos(a), np.sin(a)], 1))[2] == pytest.approx(math.sqrt(2) / 2, abs=1e-9)


def test_clusters_link_at_the_beam_spacing_far_away():
    # one disc 6 m away seen by the coarse laser: 0.21 m between neighbours, more where a return is missing
    rng = np.random.default_rng(1)
    pts = scan([Disc(6.0, 0.0, 0.4)], (0.0, 0.0), rng)
    assert len(set(cluster_points(pts, (0, 0), 0.15, 2.5, INC))) == 1
    # a link shorter than the spacing would split it (the test would pass vacuously otherwise)
    assert len(set(cluster_points(pts, (0, 0), 0.15, 0.0, None))) > 1


# --- behaviour ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("speed", [0.5, 1.0, 1.5])
def test_a_crossing_disc_is_one_moving_track_with_its_velocity(seed, speed):
    rng = np.random.default_rng(seed)
    heading = math.radians(100)
    v = (speed * math.cos(heading), speed * math.sin(heading))
    start = (-1.5, -1.0)
    world = lambda t: [Disc(start[0] + v[0] * t, start[1] + v[1] * t, 0.25)]  # noqa: E731
    origin = lambda t: (-4.0, 0.5)  # noqa: E731
    errors, ids = [], set()
    for t, tracker, labels in run(world, 4.0, origin, rng=rng):
        ids |= set(labels[labels >= 0].tolist())
        if t >= 2.0:  # 20 scans in
            (tr,) = confirmed(tracker)
            assert tr.moving
            errors.append(math.hypot(tr.vx - v[0], tr.vy - v[1]))
            x, y = world(t)[0].x, world(t)[0].y
            assert math.hypot(tr.x - x, tr.y - y) < 0.1
            assert 0.25 <= tr.radius < 0.25 + 0.15
    assert len(ids) == 1
    # measured over 10 seeds: 0.04-0.05 m/s rms, worst single scan 0.17 m/s; position 0.03 m rms, 0.06 max;
    # confidently moving after 0.2-0.5 s at 1-1.5 m/s, up to 1.9 s at 0.5 m/s
    assert max(errors) < 0.2 and math.sqrt(np.mean(np.square(errors))) < 0.1


@pytest.mark.parametrize("seed", SEEDS)
def test_two_discs_passing_keep_their_ids(seed):
    # opposite ways on parallel lines 0.8 m apart (0.3 m between surfaces), the near one hiding the far one
    # from the sensor while they pass (measured: no swap down to 0.5 m, surfaces touching, over 10 seeds:
    # the merged cluster goes to one track, the other coasts at its velocity)
    rng = np.random.default_rng(seed)
    world = lambda t: [Disc(-3.0 + 1.0 * t, 2.0, 0.25), Disc(3.0 - 1.0 * t, 2.8, 0.25)]  # noqa: E731
    who = {}
    for t, tracker, _ in run(world, 6.0, rng=rng):
        for tr in confirmed(tracker):
            if t - tr.last_seen > 0:
                continue
            a, b = world(t)
            near = 0 if math.hypot(tr.x - a.x, tr.y - a.y) < math.hypot(tr.x - b.x, tr.y - b.y) else 1
            assert who.setdefault(tr.id, near) == near, f"track {tr.id} swapped at t={t:.1f}"
    assert len(who) == 2


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("yaw", [0.0, 0.4, math.pi / 4])
def test_a_static_box_seen_driving_past_never_moves(seed, yaw):
    # the robot drives past at 1 m/s 1.5 m from the box: it sees the front face, a corner, the side, the back
    rng = np.random.default_rng(seed)
    box = Box(0.0, 1.5, 0.25, yaw)
    origin = lambda t: (-4.0 + 1.0 * t, 0.0)  # noqa: E731
    speeds = []
    for _, tracker, _ in run(lambda t: [box], 8.0, origin, rng=rng):
        assert not tracker.moving_tracks()
        assert len(confirmed(tracker)) <= 1
        speeds += [tr.speed for tr in confirmed(tracker) if tr.hits > 10]
    # the estimate (the mixture of the steady and manoeuvre models) once settled (the first scans see the
    # box's near corner, later ones its size); measured: median about 0.06 m/s, at most about 0.3 m/s
    assert speeds and np.median(speeds) < 0.1 and max(speeds) < 0.4


@pytest.mark.parametrize("seed", SEEDS)
def test_a_long_unknown_wall_seen_driving_past_never_moves(seed):
    # what is seen of it slides along with the robot; it is structure, not a body with a visible centre
    rng = np.random.default_rng(seed)
    wall = [Box(x, 1.2, 0.25) for x in np.arange(-3.0, 3.01, 0.5)]
    origin = lambda t: (-4.0 + 1.0 * t, 0.0)  # noqa: E731
    for _, tracker, _ in run(lambda t: wall, 8.0, origin, rng=rng):
        assert not tracker.moving_tracks()


@pytest.mark.parametrize("seed", SEEDS)
def test_a_disc_that_stops_stays_moving_for_the_hold_time(seed):
    p = DWAParams()
    rng = np.random.default_rng(seed)
    stop = 3.0

    def world(t):
        return [Disc(-2.0 + 1.0 * min(t, stop), 2.0, 0.25)]

    last_moving = None
    for t, tracker, _ in run(world, stop + p.track_moving_hold_s + 2.0, params=p, rng=rng):
        (tr,) = confirmed(tracker) or (None,)
        if t > 1.0:
            assert tr is not None
        if tr is not None and tr.moving:
            last_moving = t
        if stop <= t <= stop + 3.0:  # a person stopping in a doorway for 3 s is still a person
            assert tr.moving, t
    # not moving once the speed has settled and the hold is over; measured: the filter is sure it is
    # below the threshold about 0.6 s after the stop
    assert stop + p.track_moving_hold_s <= last_moving < stop + p.track_moving_hold_s + 1.5
    assert not tr.moving and tr.speed < DWAParams().track_moving_speed


@pytest.mark.parametrize("seed", SEEDS)
def test_a_pedestrian_turning_90_degrees_is_followed(seed):
    rng = np.random.default_rng(seed)
    turn, speed = 2.0, 1.2

    def pos(t):
        if t <= turn:
            return -2.0 + speed * t, 1.0
        return -2.0 + speed * turn, 1.0 + speed * (t - turn)

    world = lambda t: [Disc(*pos(t), 0.25)]  # noqa: E731
    origin = lambda t: (0.0, -1.0)  # noqa: E731
    ids = set()
    for t, tracker, labels in run(world, 4.0, origin, rng=rng):
        ids |= set(labels[labels >= 0].tolist())
        if t > 1.0:
            (tr,) = confirmed(tracker)
            x, y = pos(t)
            # measured: at most about 0.15 m behind just after the turn
            assert math.hypot(tr.x - x, tr.y - y) < 0.25, t
            if t >= turn + 1.0:
                assert abs(tr.vx) < 0.2 and abs(tr.vy - speed) < 0.2, t
                assert tr.moving
    assert len(ids) == 1


@pytest.mark.parametrize("seed", SEEDS)
def test_clutter_gives_no_confirmed_track(seed):
    rng = np.random.default_rng(seed)
    tracker = KalmanTracker(DWAParams())
    for k in range(100):
        # scattered single returns (rain, dust, a mixed pixel), up to a few per scan near each other
        pts = rng.uniform(-6, 6, size=(int(rng.integers(0, 30)), 2))
        labels = tracker.update(pts, k * DT, origin=(0.0, 0.0), angle_increment=INC)
        assert labels.shape == (len(pts),)
        assert not confirmed(tracker)


def test_empty_and_non_finite_input():
    tracker = KalmanTracker(DWAParams())
    assert tracker.update(np.zeros((0, 2)), 0.0).shape == (0,)
    assert tracker.update([], 0.1).shape == (0,)
    rng = np.random.default_rng(2)
    pts = scan([Disc(2.0, 0.0, 0.3)], (0.0, 0.0), rng)
    bad = np.concatenate([pts, [[np.nan, 1.0], [np.inf, 0.0], [0.0, -np.inf]]])
    labels = tracker.update(bad, 0.2, origin=(0.0, 0.0))
    assert (labels[-3:] == -1).all() and (labels[:-3] >= 0).all()
    (tr,) = tracker.tracks()
    assert all(math.isfinite(v) for v in (tr.x, tr.y, tr.vx, tr.vy, tr.radius)) and np.isfinite(tr.cov).all()
    assert not tr.confirmed and not tr.moving
    with pytest.raises(ValueError):
        tracker.update(pts, math.nan)


@pytest.mark.parametrize("back", [0.0, -1.0])
def test_time_repeating_or_going_back_resets(back):
    rng = np.random.default_rng(3)
    world = lambda t: [Disc(-2.0 + t, 2.0, 0.25)]  # noqa: E731
    *_, (t, tracker, _) = run(world, 2.0, rng=rng)
    assert tracker.moving_tracks()
    tracker.update(scan(world(t), (0, 0), rng), t + back, origin=(0, 0), angle_increment=INC)
    (tr,) = tracker.tracks()
    assert tr.id == 0 and tr.hits == 1 and not tr.moving and np.isfinite(tr.cov).all()


def test_a_track_unseen_for_too_long_is_deleted_and_coasts_before():
    p = DWAParams()
    rng = np.random.default_rng(4)
    world = lambda t: [Disc(-2.0 + t, 2.0, 0.25)] if t < 2.0 else []  # noqa: E731
    for t, tracker, _ in run(world, 2.0 + p.track_max_unseen_s + 0.3, params=p, rng=rng):
        if 2.0 <= t <= 2.0 - DT + p.track_max_unseen_s - DT / 2:  # last seen at 2.0 - DT
            (tr,) = tracker.tracks()
            assert tr.x == pytest.approx(-2.0 + t, abs=0.15)  # coasting at its velocity
    assert not tracker.tracks()


def test_the_angular_resolution_is_estimated_when_not_given():
    rng = np.random.default_rng(5)
    tracker = KalmanTracker(DWAParams())
    for k in range(10):
        pts = scan([Disc(5.5, 0.0, 0.5)], (0.0, 0.0), rng)
        labels = tracker.update(pts, k * DT, origin=(0.0, 0.0))
        assert len(set(labels.tolist()) - {-1}) == 1
    assert len(confirmed(tracker)) == 1


def test_parameters_are_validated():
    for name in ("track_gate_chi2", "track_meas_noise_m", "track_confirm_hits"):
        with pytest.raises(ValueError):
            replace(DWAParams(), **{name: 0})
    with pytest.raises(ValueError):
        replace(DWAParams(), track_moving_hold_s=-1.0)


def test_a_cluster_outside_the_gate_starts_a_new_track():
    # a settled track is predicted to within about 0.1 m; a body 0.7 m off is another body, not it
    rng = np.random.default_rng(6)
    *_, (t, tracker, _) = run(lambda t: [Disc(-2.0 + t, 2.0, 0.25)], 2.0, rng=rng)
    (old,) = confirmed(tracker)
    labels = tracker.update(scan([Disc(-2.0 + t + DT, 2.7, 0.25)], (0, 0), rng), t + DT, angle_increment=INC)
    assert old.id not in labels and (labels >= 0).any()


def test_cluster_points_is_single_linkage_as_a_graph_library_computes_it():
    # the compiled sweep against scipy's connected components of the brute-force link graph, labels included
    from scipy.sparse.csgraph import connected_components

    rng = np.random.default_rng(3)
    for trial in range(200):
        n = int(rng.integers(1, 120))
        pts = rng.uniform(-4, 4, (n, 2)) if trial % 2 else np.round(rng.uniform(-2, 2, (n, 2)), 1)  # ties too
        origin, inc = (0.3, -0.1), (INC if trial % 3 else None)
        rng_m = np.hypot(pts[:, 0] - origin[0], pts[:, 1] - origin[1])
        link = np.maximum(0.25, 2.5 * rng_m * inc) if inc else np.full(n, 0.25)
        d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
        graph = d <= np.maximum(link[:, None], link[None, :])
        want = connected_components(graph, directed=False)[1]
        assert np.array_equal(cluster_points(pts, origin, 0.25, 2.5, inc), want)
