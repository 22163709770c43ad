"""Multi-target tracking of obstacles from laser hits: what moves, where, how fast, and how sure we are.

Input, each scan: the hits the static map does not explain (world metres), the sensor's position and the
time. :meth:`KalmanTracker.update` runs, top to bottom:

1. **Euclidean clustering** (:func:`cluster_points`): single linkage, two hits are linked when closer than
   ``track_cluster_link_m`` or than ``track_cluster_beam_gaps`` beam spacings at their range (the spacing
   of neighbouring hits grows with range; the angular resolution is passed in or estimated from the scan,
   :func:`estimate_angle_increment`). Clusters of fewer than ``track_min_points`` hits are noise.
2. **Measurement** (:func:`measure_cluster`): a laser sees only the near side of a body, so the centroid of
   the hits lies on the sensor's side and slides round the body as the viewpoint changes (a static box seen
   from a passing robot would seem to move). The measured centre is instead the centre of the smallest
   enclosing circle of the hits (:func:`enclosing_circle`), pushed away from the sensor by the part of the
   body that is not seen: a chord of half-length ``c`` of a circle of radius ``R`` has its midpoint
   ``sqrt(R^2 - c^2)`` from the circle's centre, where ``R`` is the track's body radius (the largest
   enclosing radius over the last ``track_radius_window_s``; a corner view of a box shows its diagonal).
   Exact for a disc, and for a square seen face-on or corner-on. The measurement covariance
   (:func:`body_centre`) adds to ``track_meas_noise_m`` the edge resolution (the spacing of the hits on the
   body: few hits, larger covariance) and, along the line of sight, how that moves the push.
3. **Association** (:func:`associate`): the squared Mahalanobis distance of each cluster from each track's
   predicted measurement (innovation covariance ``S = H P H^T + R``), gated at the chi-square value
   ``track_gate_chi2`` (2 degrees of freedom), and the global nearest neighbour assignment by the Hungarian
   method (``scipy.optimize.linear_sum_assignment``). An unassigned cluster starts a tentative track.
4. **Constant-velocity Kalman filters, interacting multiple models** (:func:`kf_predict`, :func:`kf_update`,
   :func:`imm_predict`, :func:`imm_update`) on ``(x, y, vx, vy)``: two constant-velocity models with
   white-noise-acceleration process noise (the discretised spectral density over the time between scans),
   steady motion (``track_accel_noise``, small, so a speed is known well enough to tell moving from not)
   and manoeuvre (``track_manoeuvre_noise``: turning, starting, stopping), mixed by the IMM with a switch
   rate ``track_manoeuvre_rate``. The track's estimate is their probability-weighted mixture. Nothing is
   assumed about where obstacles go.
5. **Track management**: a track is confirmed after ``track_confirm_hits`` updates; a tentative track that
   misses a scan is dropped (it has not earned coasting), a confirmed one not seen for ``track_max_unseen_s``.
6. **Moving or not** (:func:`confidently_moving`): at an update a confirmed track is moving when the
   steady-motion model's speed less ``track_moving_sigma`` standard deviations of it (from that model's
   ``P``; the manoeuvre model is broad by design and says little about speed) is above
   ``track_moving_speed``; it stays moving for ``track_moving_hold_s`` after that last held (hysteresis: a
   person who stops is still a person). A static box's speed is near zero and known to a few cm/s, so it
   stays static; a cluster wider than ``track_max_radius_m`` is structure whose centre cannot be seen and
   never moving.

A time that repeats or goes backwards (a new goal, a replayed log) resets the tracker.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.optimize import linear_sum_assignment

from ibjps.local.params import DWAParams

#: the interacting models, by index: steady motion and manoeuvre
STEADY, MANOEUVRE = 0, 1
#: the measurement picks the position out of the state
H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class Track:
    """A snapshot of one track, world metres and seconds; the state is at time ``t`` (the latest scan)."""

    id: int
    x: float
    y: float
    vx: float
    vy: float
    #: the body's radius plus ``track_radius_margin_m``
    radius: float
    #: (4, 4) covariance of (x, y, vx, vy)
    cov: np.ndarray = field(repr=False, compare=False)
    moving: bool
    confirmed: bool
    #: number of measurement updates
    hits: int
    #: time of the last measurement update
    last_seen: float
    #: time the state refers to (the latest scan, later than ``last_seen`` while the track coasts unseen)
    t: float

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)


# --- 1. clustering ---------------------------------------------------------------------------------------

def estimate_angle_increment(points: np.ndarray, origin) -> float | None:
    """The laser's angular resolution, rad, from the bearings of the hits seen from ``origin``: the median
    gap between consecutive bearings (most hits lie on bodies, where neighbours are neighbouring beams).
    None with fewer than two distinct bearings."""
    if len(points) < 2:
        return None
    b = np.sort(np.arctan2(points[:, 1] - origin[1], points[:, 0] - origin[0]))
    gaps = np.diff(b)
    gaps = gaps[gaps > 1e-9]
    return float(np.median(gaps)) if len(gaps) else None


def cluster_points(points: np.ndarray, origin, link_m: float, beam_gaps: float,
                   angle_increment: float | None) -> np.ndarray:
    """(N,) cluster label of each point (single linkage): two points are linked when closer than
    ``link_m``, or than ``beam_gaps`` beam spacings (range x ``angle_increment``) at the farther one's range."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    pts = np.ascontiguousarray(points, dtype=np.float64)
    rng = np.hypot(pts[:, 0] - origin[0], pts[:, 1] - origin[1])
    link = np.full(n, link_m)
    if angle_increment:
        link = np.maximum(link, beam_gaps * rng * angle_increment)
    return _single_linkage(pts, link, np.argsort(pts[:, 0], kind="stable"))


@njit(cache=True)
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving
        i = parent[i]
    return i


@njit(cache=True)
def _single_linkage(pts, link, order):
    """Connected components of the graph linking points i, j closer than max(link[i], link[j]): a sweep
    along x (``order`` sorts the points by x) with union-find. Components are numbered in the order of their
    lowest point index (as scipy's connected_components numbers them)."""
    n = pts.shape[0]
    parent = np.arange(n)
    reach = 0.0
    for i in range(n):
        reach = max(reach, link[i])
    for a in range(n):
        i = order[a]
        for b in range(a + 1, n):
            j = order[b]
            if pts[j, 0] - pts[i, 0] > reach:
                break
            if math.hypot(pts[i, 0] - pts[j, 0], pts[i, 1] - pts[j, 1]) <= max(link[i], link[j]):
                ri, rj = _find(parent, i), _find(parent, j)
                if ri != rj:
                    parent[max(ri, rj)] = min(ri, rj)
    labels = np.empty(n, dtype=np.int64)
    label_of_root = np.full(n, -1, dtype=np.int64)
    count = 0
    for i in range(n):
        r = _find(parent, i)
        if label_of_root[r] < 0:
            label_of_root[r] = count
            count += 1
        labels[i] = label_of_root[r]
    return labels


# --- 2. measurement --------------------------------------------------------------------------------------

def _circle_two(a, b):
    c = (a + b) / 2
    return c, math.hypot(*(a - c))


def _circle_three(a, b, c):
    """The circle through three points; for (nearly) collinear ones the widest pair's diameter circle."""
    bx, by = b - a
    cx, cy = c - a
    d = 2 * (bx * cy - by * cx)
    if abs(d) < 1e-12:
        return max((_circle_two(p, q) for p, q in ((a, b), (a, c), (b, c))), key=lambda cr: cr[1])
    ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d
    uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d
    return a + np.array([ux, uy]), math.hypot(ux, uy)


def enclosing_circle(points: np.ndarray) -> tuple[float, float, float]:
    """``(cx, cy, r)`` of the smallest circle holding all ``points`` (Welzl's incremental construction:
    a point outside the circle of the points before it lies on the boundary of their enclosing circle).
    The points are visited in a golden-ratio stride order rather than along the scan, where every new point
    would extend the circle and the construction would take cubic time."""
    p = np.asarray(points, dtype=float)
    n = len(p)
    if n == 1:
        return float(p[0, 0]), float(p[0, 1]), 0.0
    stride = max(1, int(round(n * 0.6180339887)))
    while math.gcd(stride, n) != 1:
        stride += 1
    p = p[(np.arange(n) * stride) % n]
    eps = 1e-9
    c, r = _circle_two(p[0], p[1])
    for i in range(2, n):
        if math.hypot(*(p[i] - c)) <= r + eps:
            continue
        c, r = p[i].copy(), 0.0
        for j in range(i):
            if math.hypot(*(p[j] - c)) <= r + eps:
                continue
            c, r = _circle_two(p[i], p[j])
            for k in range(j):
                if math.hypot(*(p[k] - c)) > r + eps:
                    c, r = _circle_three(p[i], p[j], p[k])
    return float(c[0]), float(c[1]), float(r)


@dataclass(frozen=True)
class Measurement:
    """One cluster: its hits' enclosing circle (centre cx, cy and radius), the hits' spacing on the body and
    their number."""

    cx: float
    cy: float
    radius: float
    spacing: float
    n: int


def measure_cluster(points: np.ndarray) -> Measurement:
    """The enclosing circle of one cluster's hits and the spacing of the hits along it."""
    cx, cy, r = enclosing_circle(points)
    return Measurement(cx, cy, r, 2 * r / max(1, len(points) - 1), len(points))


def body_centre(m: Measurement, body_radius: float, origin, sigma_m: float) -> tuple[np.ndarray, np.ndarray]:
    """``(z, R)``: the centre of a body of radius ``body_radius`` whose lit side has the enclosing circle of
    ``m``, and its covariance. The centre is that circle's centre pushed away from the sensor by
    ``d = sqrt(body_radius^2 - c^2)`` (a chord of half-length ``c`` of a circle of radius ``body_radius`` has
    its midpoint that far from the centre). Its covariance: ``sigma_m`` (sensor, viewpoint) on each axis;
    the edge resolution, an edge lying anywhere within one hit spacing ``s`` of the outermost hit (a uniform
    error, variance ``s^2 / 12``); and along the line of sight that error of ``c`` carried through the push
    (``dd/dc = -c / d``, at most the body radius: the push is sensitive where it is short)."""
    c = np.array([m.cx, m.cy])
    away = c - np.asarray(origin, dtype=float)
    dist = math.hypot(*away)
    u = away / dist if dist > 1e-9 else np.zeros(2)
    push = math.sqrt(max(body_radius * body_radius - m.radius * m.radius, 0.0))
    var_edge = m.spacing * m.spacing / 12
    gain = m.radius / push if push > 1e-9 else math.inf
    var_push = min(gain * gain * var_edge, body_radius * body_radius)
    R = np.eye(2) * (sigma_m * sigma_m + var_edge) + var_push * np.outer(u, u)
    return c + u * push, R


# --- 3. association --------------------------------------------------------------------------------------

def mahalanobis2(x: np.ndarray, P: np.ndarray, z: np.ndarray, R: np.ndarray) -> float:
    """Squared Mahalanobis distance of measurement ``z`` (covariance ``R``) from the state's ``H x``."""
    S = H @ P @ H.T + R
    nu = z - H @ x
    return float(nu @ np.linalg.solve(S, nu))


def associate(d2: np.ndarray, gate: float) -> list[tuple[int, int]]:
    """(track, cluster) pairs minimising the total squared Mahalanobis distance (Hungarian method), each
    within the chi-square ``gate``. ``d2`` is (tracks, clusters)."""
    if d2.size == 0:
        return []
    # pairs outside the gate get a cost no gated assignment can beat, and are dropped afterwards
    cost = np.where(d2 <= gate, d2, gate * (d2.shape[0] + d2.shape[1] + 1))
    rows, cols = linear_sum_assignment(cost)
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True) if d2[i, j] <= gate]


# --- 4. constant-velocity Kalman filter ------------------------------------------------------------------

def cv_transition(dt: float, q: float) -> tuple[np.ndarray, np.ndarray]:
    """``(F, Q)`` of the constant-velocity model over ``dt`` s, white-noise acceleration of spectral density
    ``q`` (m^2/s^3) on each axis."""
    F, Q = cv_transition_stack([dt], q)
    return F[0], Q[0]


def cv_transition_stack(dts, q: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`cv_transition` for each of ``dts`` (S,): ``(F, Q)`` stacked, (S, 4, 4) each."""
    dts = np.asarray(dts, dtype=float).reshape(-1)
    F = np.tile(np.eye(4), (len(dts), 1, 1))
    F[:, 0, 2] = F[:, 1, 3] = dts
    Q = np.zeros((len(dts), 4, 4))
    Q[:, 0, 0] = Q[:, 1, 1] = q * dts ** 3 / 3
    Q[:, 0, 2] = Q[:, 2, 0] = Q[:, 1, 3] = Q[:, 3, 1] = q * dts ** 2 / 2
    Q[:, 2, 2] = Q[:, 3, 3] = q * dts
    return F, Q


def kf_predict(x: np.ndarray, P: np.ndarray, dt: float, q: float) -> tuple[np.ndarray, np.ndarray]:
    F, Q = cv_transition(dt, q)
    return F @ x, F @ P @ F.T + Q


def kf_update(x: np.ndarray, P: np.ndarray, z: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Kalman update, covariance in the Joseph form (stays symmetric and positive definite)."""
    S = H @ P @ H.T + R
    K = np.linalg.solve(S, H @ P).T
    x = x + K @ (z - H @ x)
    A = np.eye(4) - K @ H
    return x, A @ P @ A.T + K @ R @ K.T


def combine(xs: np.ndarray, Ps: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mean and covariance of the Gaussian mixture of ``xs`` (M, 4), ``Ps`` (M, 4, 4) with weights ``w``."""
    x = w @ xs
    d = xs - x
    return x, np.einsum("m,mij->ij", w, Ps + d[:, :, None] * d[:, None, :])


def imm_predict(xs, Ps, mu, dt: float, qs, switch_rate: float):
    """Interacting multiple models, prediction: mix the models' estimates by the probability of switching
    between them in ``dt`` (a Markov chain leaving each model at ``switch_rate`` per second), predict each
    with its own process noise ``qs``. Returns the predicted ``xs``, ``Ps`` and the models' prior
    probabilities."""
    M = len(mu)
    leave = 1.0 - math.exp(-switch_rate * dt)
    Pi = np.full((M, M), leave / (M - 1))  # Pi[i, j]: from model i to model j
    np.fill_diagonal(Pi, 1.0 - leave)
    c = mu @ Pi
    mix = Pi * mu[:, None] / c[None, :]  # mix[i, j]: probability it was model i given it is model j now
    out_x, out_P = np.empty_like(xs), np.empty_like(Ps)
    for j in range(M):
        out_x[j], out_P[j] = kf_predict(*combine(xs, Ps, mix[:, j]), dt, qs[j])
    return out_x, out_P, c


def imm_update(xs, Ps, c, z, R):
    """Interacting multiple models, update: each model's Kalman update, the models' probabilities in
    proportion to their prior times the likelihood of the innovation."""
    M = len(c)
    log_like = np.empty(M)
    out_x, out_P = np.empty_like(xs), np.empty_like(Ps)
    for j in range(M):
        S = H @ Ps[j] @ H.T + R
        nu = z - H @ xs[j]
        log_like[j] = -0.5 * float(nu @ np.linalg.solve(S, nu)) - 0.5 * math.log(np.linalg.det(S))
        out_x[j], out_P[j] = kf_update(xs[j], Ps[j], z, R)
    w = c * np.exp(log_like - log_like.max())
    return out_x, out_P, w / w.sum()


# --- 6. moving or not ------------------------------------------------------------------------------------

def confidently_moving(x: np.ndarray, P: np.ndarray, threshold: float, n_sigma: float) -> bool:
    """The speed less ``n_sigma`` standard deviations of it is above ``threshold`` (the speed's variance is
    the velocity covariance along the velocity's direction)."""
    speed = math.hypot(x[2], x[3])
    if speed <= threshold:
        return False
    u = x[2:] / speed
    return speed - n_sigma * math.sqrt(max(float(u @ P[2:, 2:] @ u), 0.0)) > threshold


# --- the tracker -----------------------------------------------------------------------------------------

@dataclass
class _State:
    """The filter and bookkeeping of one track."""

    id: int
    #: (M, 4) and (M, 4, 4): each model's estimate; (M,) the models' probabilities
    xs: np.ndarray
    Ps: np.ndarray
    mu: np.ndarray
    hits: int
    last_seen: float
    #: (t, enclosing radius) of the recent measurements, oldest first, kept only while no later one is at least
    #: as large (a sliding-window maximum: the first is the largest of the window)
    radii: list = field(default_factory=list)
    last_moving: float = -math.inf
    structure: bool = False

    @property
    def x(self) -> np.ndarray:
        return self.mu @ self.xs

    @property
    def P(self) -> np.ndarray:
        return combine(self.xs, self.Ps, self.mu)[1]

    def body_radius(self) -> float:
        return self.radii[0][1] if self.radii else 0.0


class KalmanTracker:
    """Tracks obstacles from laser hits (see the module docstring); all parameters from ``DWAParams``."""

    def __init__(self, params: DWAParams | None = None):
        self.params = params or DWAParams()
        self.reset()

    def reset(self) -> None:
        """Forget every track and the time (ids start again at 0)."""
        self._tracks: list[_State] = []
        self._next_id = 0
        self._t: float | None = None
        self._angle_increment: float | None = None

    def update(self, points, t: float, origin=(0.0, 0.0), angle_increment: float | None = None) -> np.ndarray:
        """Take one scan: ``points`` (N, 2) the hits the static map does not explain, ``t`` its time (s),
        ``origin`` the sensor's (x, y), ``angle_increment`` the laser's angular resolution (rad; estimated
        from the hits when not given). Returns (N,) the id of the track each point was assigned to, -1 for
        noise and for non-finite points."""
        p = self.params
        t = float(t)
        origin = (float(origin[0]), float(origin[1]))
        if not (math.isfinite(t) and all(math.isfinite(c) for c in origin)):
            raise ValueError(f"the scan time and origin must be finite, got t={t!r}, origin={origin!r}")
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        labels_out = np.full(len(pts), -1, dtype=np.int64)
        finite = np.isfinite(pts).all(axis=1)
        idx = np.flatnonzero(finite)
        pts = pts[idx]
        if self._t is not None and t <= self._t:
            self.reset()
        dt = 0.0 if self._t is None else t - self._t
        self._t = t

        # 1. clusters
        if angle_increment is None:
            est = estimate_angle_increment(pts, origin)
            if est is not None:  # the resolution does not change: the finest estimate is the least polluted
                self._angle_increment = est if self._angle_increment is None else min(self._angle_increment, est)
            angle_increment = self._angle_increment
        labels = cluster_points(pts, origin, p.track_cluster_link_m, p.track_cluster_beam_gaps, angle_increment)
        groups = [np.flatnonzero(labels == k) for k in range(labels.max() + 1)] if len(labels) else []
        groups = [g for g in groups if len(g) >= p.track_min_points]
        meas = [measure_cluster(pts[g]) for g in groups]

        # 4. (prediction) every track to the scan's time
        qs = (p.track_accel_noise, p.track_manoeuvre_noise)
        for tr in self._tracks:
            tr.xs, tr.Ps, tr.mu = imm_predict(tr.xs, tr.Ps, tr.mu, dt, qs, p.track_manoeuvre_rate)

        # 2. + 3. measurements as seen by each track (its body radius), gated Hungarian assignment
        sig = p.track_meas_noise_m
        d2 = np.full((len(self._tracks), len(meas)), np.inf)
        for i, tr in enumerate(self._tracks):
            x, P, body = tr.x, tr.P, tr.body_radius()
            for j, m in enumerate(meas):
                d2[i, j] = mahalanobis2(x, P, *body_centre(m, max(body, m.radius), origin, sig))
        pairs = associate(d2, p.track_gate_chi2)

        # 4. (update) assigned tracks; 6. their moving state
        assigned_tracks, assigned_clusters = set(), set()
        for i, j in pairs:
            tr, m = self._tracks[i], meas[j]
            self._measure_radius(tr, m, t)
            tr.xs, tr.Ps, tr.mu = imm_update(tr.xs, tr.Ps, tr.mu, *body_centre(m, tr.body_radius(), origin, sig))
            tr.hits += 1
            tr.last_seen = t
            tr.structure = tr.body_radius() > p.track_max_radius_m
            if (tr.hits >= p.track_confirm_hits and not tr.structure
                    and confidently_moving(tr.xs[STEADY], tr.Ps[STEADY], p.track_moving_speed, p.track_moving_sigma)):
                tr.last_moving = t
            assigned_tracks.add(i)
            assigned_clusters.add(j)
            labels_out[idx[groups[j]]] = tr.id

        # 5. track management: drop tentative tracks that missed, confirmed ones unseen too long
        self._tracks = [tr for i, tr in enumerate(self._tracks)
                        if i in assigned_tracks
                        or (tr.hits >= p.track_confirm_hits and t - tr.last_seen <= p.track_max_unseen_s)]
        for j, m in enumerate(meas):
            if j not in assigned_clusters:
                tr = self._new_track(m, t, origin)
                labels_out[idx[groups[j]]] = tr.id
        return labels_out

    def _measure_radius(self, tr: _State, m: Measurement, t: float) -> None:
        radii = tr.radii
        while radii and t - radii[0][0] > self.params.track_radius_window_s:
            radii.pop(0)
        while radii and radii[-1][1] <= m.radius:
            radii.pop()
        radii.append((t, m.radius))

    def _new_track(self, m: Measurement, t: float, origin) -> _State:
        p = self.params
        z, R = body_centre(m, m.radius, origin, p.track_meas_noise_m)
        P = np.zeros((4, 4))
        P[:2, :2] = R
        P[2, 2] = P[3, 3] = p.track_init_speed_sigma ** 2
        M = 2  # STEADY and MANOEUVRE, equally likely at first
        tr = _State(self._next_id, np.tile([z[0], z[1], 0.0, 0.0], (M, 1)), np.tile(P, (M, 1, 1)),
                    np.full(M, 1.0 / M), 1, t, [(t, m.radius)],
                    structure=m.radius > p.track_max_radius_m)
        self._next_id += 1
        self._tracks.append(tr)
        return tr

    def _snapshot(self, tr: _State) -> Track:
        p = self.params
        moving = self._t is not None and self._t - tr.last_moving <= p.track_moving_hold_s and not tr.structure
        return Track(tr.id, float(tr.x[0]), float(tr.x[1]), float(tr.x[2]), float(tr.x[3]),
                     tr.body_radius() + p.track_radius_margin_m, tr.P.copy(), bool(moving),
                     tr.hits >= p.track_confirm_hits, tr.hits, tr.last_seen, float(self._t))

    def tracks(self) -> list[Track]:
        """Every track (tentative ones too), at the latest scan's time."""
        return [self._snapshot(tr) for tr in self._tracks]

    def moving_tracks(self) -> list[Track]:
        """The tracks that are moving (confirmed, and fast enough within the hold time)."""
        return [tr for tr in self.tracks() if tr.moving]
