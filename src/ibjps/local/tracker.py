"""A small tracker of moving obstacles from laser hits, so the DWA can keep out of where they are going.

Each scan: the hits that are not on the known map are clustered (single linkage within ``link_m``; a hit
where free space was seen shortly before and one where it was not only within CROSS_LINK_M, so a moving
obstacle passing a static one is not merged with it); each cluster is matched to the nearest track from
the previous scan within a gate. A track is where the body's centre is estimated to be (:func:`body_centre`):
the centre of the smallest circle round the lit faces, moved away from the sensor behind them as far as the
body's size allows (the largest such circle of the last few seconds; its radius plus ``margin_m`` is the
track's radius). Not their centroid, which lies on the sensor's side of the body: a circle round it that
holds the faces reaches out far towards the robot. (Below, "centroid" means this centre.) A track's
velocity is the smoothed displacement of its centroid. A track counts as moving once its speed has stayed
above ``min_speed`` for ``confirm`` scans. Centroids of partly seen obstacles jitter, so the speed threshold
and the smoothing keep parked obstacles from being predicted to drive off; a false "moving" only makes the
robot more careful, since the obstacle's cells stay blocked in the local map as well.

Prediction (:func:`predict`). Obstacles that cross a robot's path often shuttle along a line and turn back
at its ends -- and constant velocity is most wrong exactly there: the robot crosses behind an obstacle that
is moving away, and the obstacle turns and comes back. So a track keeps its recent centroids and the points
where it was seen turning back along its line of motion, and its position ``t`` seconds ahead is predicted as
an interval of its line (a capsule): at constant speed to a known turning point, back from there; where no
turning point is known ahead, the obstacle may turn back at any moment, so the interval reaches back as far
as it reaches forward (bounded by a known turning point behind). The radius grows with the time ahead
(not between two settled turning points: SETTLED_GROWTH). The more often an obstacle has been seen turning
at a point, the less slack the prediction leaves there (see TURN_SETTLED). A shuttle that goes out of sight
may be anywhere on its lane for a while (:meth:`ObstacleTracker.lost_lanes`), and a new track on its line is
the same obstacle, moving.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np


@dataclass
class Track:
    x: float
    y: float
    vx: float
    vy: float
    radius: float
    t: float
    moving_count: int = 0
    #: last time the track was confirmed moving (a reversing obstacle slows through zero: keep it moving)
    moving_t: float = -1e9
    #: recent centres, speeds and sizes (t, x, y, speed, size: the radius of the smallest circle round the
    #: lit faces), oldest first
    history: list = field(default_factory=list, repr=False)
    #: unit vector of the line it moves along (sign kept from the first motion), or None before any motion
    axis: tuple | None = None
    #: the way it runs along ``axis`` (+1, -1; 0 before any motion), and the farthest point of that run
    direction: int = 0
    extreme: tuple = (0.0, 0.0)
    #: where the current run along the line began (the turning point it left, or where the run was first seen)
    run_from: tuple = (0.0, 0.0)
    #: ``axis`` is the long side of the recent centroids (else only a guess from the velocity)
    line_known: bool = False
    #: points (x, y, n) where it was seen turning back along its line (n times, within ``link_m``), most
    #: recent last. A point bounds the prediction once n >= TURN_CONFIRM (see :func:`predict`).
    turns: list = field(default_factory=list, repr=False)
    #: the typical (median) fitted speed of the last few seconds (the speed it turns back with), m/s
    typical_speed: float = 0.0
    #: velocity fitted to the centroids of the last ``fit_s`` seconds (less jumpy than vx, vy), m/s
    fit_vx: float = 0.0
    fit_vy: float = 0.0
    #: last time one of its points lay where the robot had seen free space shortly before (see
    #: :meth:`ObstacleTracker.update`); -inf: never. A static obstacle is never seen free.
    dynamic_t: float = -math.inf

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)

    @property
    def line_velocity(self) -> tuple[float, float]:
        """The fitted velocity, along its line once that is known (the sideways part is jitter) -- unless it
        runs more across the line than along it: then the line is wrong, and the fitted velocity stands. Seed
        7052 of the suite: a track took over the line of a lost one 55 degrees off its own (no turning points
        to check it against); its 0.59 m/s up a corridor's mouth, put on that line, became 0.34 m/s aside,
        and the robot drove on into it."""
        if not self.line_known or self.axis is None:
            return self.fit_vx, self.fit_vy
        ax, ay = self.axis
        a = self.fit_vx * ax + self.fit_vy * ay
        if abs(self.fit_vx * ay - self.fit_vy * ax) > abs(a):
            return self.fit_vx, self.fit_vy
        return a * ax, a * ay


def cluster_labels(xy: np.ndarray, link_m: float, dynamic=None, cross_link_m: float | None = None) -> np.ndarray:
    """(N,) group number of each point (single linkage: chained within ``link_m``), from 0. With ``dynamic``
    (N,) bool, a dynamic point and a static one link only within ``cross_link_m``."""
    if len(xy) == 0:
        return np.zeros(0, dtype=np.int64)
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    linked = d <= link_m
    if dynamic is not None and cross_link_m is not None:
        dyn = np.asarray(dynamic, dtype=bool)
        linked &= (dyn[:, None] == dyn[None, :]) | (d <= cross_link_m)
    return connected_components(csr_matrix(linked), directed=False)[1]


def enclosing_circle(xy) -> tuple[float, float, float]:
    """``(x, y, r)``: the smallest circle holding every point of ``xy`` (N >= 1, 2). Incremental, on the
    convex hull's corners (a cluster's hull has a handful, so the cubic worst case is cheap)."""
    pts = np.unique(np.asarray(xy, dtype=float).reshape(-1, 2), axis=0)  # sorted by x, then y
    if len(pts) <= 2:
        (x0, y0), (x1, y1) = pts[0].tolist(), pts[-1].tolist()
        return (x0 + x1) / 2, (y0 + y1) / 2, math.hypot(x1 - x0, y1 - y0) / 2

    def half_hull(rows):  # Andrew's monotone chain: one side, collinear points dropped
        out = []
        for q in rows:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= 0:
                out.pop()
            out.append((float(q[0]), float(q[1])))
        return out

    hull = half_hull(pts)[:-1] + half_hull(pts[::-1])[:-1]
    eps = 1e-9

    def inside(c, q):
        return math.hypot(q[0] - c[0], q[1] - c[1]) <= c[2] + eps

    def diameter(a, b):
        return (a[0] + b[0]) / 2, (a[1] + b[1]) / 2, math.hypot(b[0] - a[0], b[1] - a[1]) / 2

    def through(a, b, q):  # the circle through three points; collinear ones: the widest pair's diameter
        bx, by, cx, cy = b[0] - a[0], b[1] - a[1], q[0] - a[0], q[1] - a[1]
        d = 2 * (bx * cy - by * cx)
        if abs(d) < 1e-12:
            return max((diameter(a, b), diameter(a, q), diameter(b, q)), key=lambda c: c[2])
        ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d
        uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d
        return a[0] + ux, a[1] + uy, math.hypot(ux, uy)

    c = (*hull[0], 0.0)
    for i, p in enumerate(hull):
        if inside(c, p):
            continue
        c = (*p, 0.0)
        for j in range(i):
            if inside(c, hull[j]):
                continue
            c = diameter(p, hull[j])
            for k in range(j):
                if not inside(c, hull[k]):
                    c = through(p, hull[j], hull[k])
    return c


def body_centre(xy, centre, size: float, origin) -> tuple[float, float]:
    """Where the centre of a body of radius ``size`` whose lit faces are the points ``xy`` lies: the point
    farthest from ``origin`` (the sensor), on its line through ``centre`` (of the smallest circle round the
    points, which ``size`` is at least), that is within ``size`` of every point. A square seen on one face
    only has its smallest circle on that face, half a side nearer the sensor than its centre; once the
    track knows its size from a view of two faces, this puts it back where it is."""
    ox, oy = centre
    ux, uy = ox - origin[0], oy - origin[1]
    n = math.hypot(ux, uy)
    if n < 1e-9:
        return ox, oy
    ux, uy = ux / n, uy / n
    d = np.asarray(xy, dtype=float).reshape(-1, 2) - (ox, oy)
    # |centre + s u - p| <= size for every point p: s at most -b + sqrt(b^2 - c), b = u.(centre - p)
    b = -(d[:, 0] * ux + d[:, 1] * uy)
    c = d[:, 0] ** 2 + d[:, 1] ** 2 - size * size
    s = max(0.0, float(np.min(-b + np.sqrt(np.maximum(b * b - c, 0.0)))))
    return ox + s * ux, oy + s * uy


#: hits where free space was seen shortly before (an obstacle moved there) and hits where it was not link into one
#: cluster only within this distance, metres (within ``link_m`` otherwise)
CROSS_LINK_M = 0.25
#: a track counts as moving for this long after it was last confirmed moving, s (a shuttle slows through zero
#: where it turns back)
MOVING_HOLD_S = 1.5
#: a moving track lost from sight is taken to be anywhere on its lane for this many round trips of it
LOST_LANE_ROUNDS = 2.0


class ObstacleTracker:
    """Tracks of obstacles seen in successive scans (world metres, seconds)."""

    #: seconds of centroids a track keeps; the window of the typical speed; how far back from the end of its run
    #: an obstacle must come for a turn to count (m); at most this many turning points per track
    history_s, typical_s, turn_back_m, max_turns = 4.0, 3.0, 0.4, 4
    #: seconds a lost track's line and turning points are remembered
    memory_s = 15.0
    #: seconds of centroids the fitted velocity uses; the spread (standard deviation, m) of the centroids
    #: along their principal direction from which that direction is taken for the line of motion
    fit_s, line_spread_m = 0.5, 0.2

    def __init__(self, link_m: float = 0.5, max_speed: float = 3.0, min_speed: float = 0.15, confirm: int = 3,
                 smoothing: float = 0.5, max_age_s: float = 0.5, margin_m: float = 0.2):
        self.link_m, self.max_speed, self.min_speed, self.margin_m = link_m, max_speed, min_speed, margin_m
        self.confirm, self.smoothing, self.max_age_s = confirm, smoothing, max_age_s
        self.tracks: list[Track] = []
        #: tracks with a known line that were lost (occluded, out of range) within ``memory_s``: a new track
        #: on their line takes over what they learnt
        self.lost: list[Track] = []

    def update(self, points_xy, t: float, dynamic=None, origin=None) -> list[Track]:
        """Feed the obstacle points of one scan taken at time ``t``; returns the current tracks.

        ``dynamic`` (N,) bool: whether each point lies where the robot saw free space shortly before (the
        evidence that the obstacle moved there); a cluster with such a point sets its track's ``dynamic_t``.
        None: no such evidence is kept, and every point counts as dynamic. ``origin`` (x, y): where the scan
        was taken from; the body of a track lies behind its lit faces, away from it (see :func:`body_centre`).
        None: a track is at the centre of the smallest circle round its points."""
        pts = np.asarray(points_xy, dtype=float).reshape(-1, 2)
        dyn = (np.ones(len(pts), dtype=bool) if dynamic is None
               else np.asarray(dynamic, dtype=bool).reshape(-1))
        if len(dyn) != len(pts):
            raise ValueError(f"dynamic has {len(dyn)} flags for {len(pts)} points")
        finite = np.isfinite(pts).all(axis=1)
        pts, dyn = pts[finite], dyn[finite]
        # an obstacle passing an unknown static one within link_m would merge with it into one wide track whose
        # centroid moves with neither (seed 11016: the robot evaded that and drove into the real one); hits on
        # one surface lie a beam's spacing apart (2 degrees: 0.1 m at 3 m), closer than CROSS_LINK_M
        labels = cluster_labels(pts, self.link_m, dyn, CROSS_LINK_M)
        groups = range(labels.max() + 1) if len(labels) else range(0)
        clusters = [(pts[labels == k], bool(dyn[labels == k].any())) for k in groups]
        old = [tr for tr in self.tracks if t - tr.t <= self.max_age_s]
        # where each cluster is and how far it reaches (see below)
        circles = [enclosing_circle(c) for c, _ in clusters]
        # established tracks choose first (confirmed moving ones, then the longest watched), each the nearest
        # cluster within its gate: when the hits on one obstacle split for a scan (a corner hides its middle),
        # the fragment starts a young track, and the next scan must not hand the whole obstacle to that
        # young track, which is not yet known to move, and drop the one that is
        match = {}
        for k in sorted(range(len(old)), key=lambda k: (old[k].moving_count < self.confirm, -len(old[k].history))):
            tr = old[k]
            gate = self.max_speed * max(t - tr.t, 1e-3) + self.link_m
            best, best_d = None, math.inf
            for j, (cx, cy, _) in enumerate(circles):
                d = math.hypot(cx - tr.x, cy - tr.y)
                if j not in match and d <= gate and d < best_d:
                    best, best_d = j, d
            if best is not None:
                match[best] = k
        used = set(match.values())
        new = []
        for j, (c, seen_free) in enumerate(clusters):
            dynamic_t = t if seen_free else -math.inf
            # the points lie on the visible faces: the obstacle reaches a little behind them. The smallest
            # circle round them, not a circle round their centroid: the centroid lies on the robot's side of
            # the body, and a circle round it big enough to hold the far ends of the faces reaches far out
            # towards the robot (a square of half side 0.32 m seen on two faces: 0.51 m, against 0.45 m from
            # the circle's centre, which is the square's). Seen on one face, see body_centre below
            cx, cy, r = circles[j]
            best = match.get(j)
            if best is None:
                new.append(self._revive(Track(cx, cy, 0.0, 0.0, r + self.margin_m, t,
                                              history=[(t, cx, cy, 0.0, r)], dynamic_t=dynamic_t)))
                continue
            tr = old[best]
            # a body keeps its size while the faces seen of it change: the largest circle of the last
            # ``history_s``, its centre behind the faces seen now
            recent = [h for h in tr.history if t - h[0] <= self.history_s]
            size = max([r] + [h[4] for h in recent])
            if origin is not None:
                cx, cy = body_centre(c, (cx, cy), size, origin)
            radius = size + self.margin_m
            dynamic_t = max(dynamic_t, tr.dynamic_t)
            dt = t - tr.t
            if dt <= 0:
                new.append(replace(tr, x=cx, y=cy, radius=radius, t=t, dynamic_t=dynamic_t))
                continue
            a = self.smoothing
            vx = a * (cx - tr.x) / dt + (1 - a) * tr.vx
            vy = a * (cy - tr.y) / dt + (1 - a) * tr.vy
            count = tr.moving_count + 1 if math.hypot(vx, vy) > self.min_speed else 0
            moving_t = t if count >= self.confirm else tr.moving_t
            history = recent + [(t, cx, cy, 0.0, r)]
            fvx, fvy = _fit_velocity(history, t, self.fit_s)
            history[-1] = (t, cx, cy, math.hypot(fvx, fvy), r)
            nt = replace(tr, x=cx, y=cy, vx=vx, vy=vy, radius=radius, t=t, moving_count=count,
                         moving_t=moving_t, history=history, fit_vx=fvx, fit_vy=fvy, dynamic_t=dynamic_t)
            self._learn_line(nt, t)
            new.append(nt)
        gone = [tr for k, tr in enumerate(old) if k not in used and tr.line_known]
        gone += [tr for tr in self.tracks if t - tr.t > self.max_age_s and tr.line_known]
        self.lost = [tr for tr in self.lost + gone if t - tr.t <= self.memory_s]
        self.tracks = new
        return new

    def _revive(self, tr: Track) -> Track:
        """A new track on the line of a recently lost one (within TURN_LATERAL_M of it; within its two
        turning points give or take a metre; with fewer, where the lost one could have got to since, and
        with one not past that point) takes over its line and turning points."""
        for k, old in enumerate(self.lost):
            ax, ay = old.axis
            if abs((tr.x - old.x) * ay - (tr.y - old.y) * ax) > TURN_LATERAL_M:
                continue
            along = [(q[0] - tr.x) * ax + (q[1] - tr.y) * ay for q in old.turns]
            if len(along) >= 2:  # its lane is known: within it, give or take a metre
                if min(along) > 1.0 or max(along) < -1.0:
                    continue
            else:
                # one end or none is known: where the lost obstacle could have got to along its line since it
                # was lost (seed 15006: a shuttle behind an unknown obstacle was lost and seen again 1.2 m
                # farther on, every time as a new track, and its lane was never learnt). With no end known,
                # the unbounded line alone took in any new track within a metre of it, however far along (in
                # seed 7052 one 1.1 m along, 0.3 s after the loss of a track of 0.16 m/s; a line taken over
                # with no turning point to check it was 55 degrees off the new track's motion there)
                moved = (tr.x - old.x) * ax + (tr.y - old.y) * ay  # from where it was lost, along its line
                if abs(moved) > max(old.typical_speed, self.min_speed) * (tr.t - old.t) + 1.0:
                    continue
            if len(along) == 1:  # and not beyond the end it turns at
                turn = (old.turns[0][0] - old.x) * ax + (old.turns[0][1] - old.y) * ay
                if turn * moved > 0 and abs(moved) > abs(turn) + 1.0:
                    continue  # it would have gone past the end it turns at
            tr.axis, tr.line_known, tr.turns = old.axis, True, list(old.turns)
            tr.direction, tr.extreme = 0, (tr.x, tr.y)
            # the same obstacle seen again: moving as it was, at its speed. A new track needs `confirm` scans to
            # count as moving, and in those the robot predicts nothing on the lane: coming out of a side street
            # (tests/test_local_navigator.py, the blind side street), the obstacle was then 0.15 s nearer
            # when the robot began to get out of its way, and it ran into it
            if old.t - old.moving_t <= MOVING_HOLD_S:
                tr.moving_t, tr.typical_speed = tr.t, old.typical_speed
            del self.lost[k]
            break
        return tr

    def lost_lanes(self, t: float, rounds: float | None = None) -> np.ndarray:
        """(K, 6) ``[ax, ay, bx, by, radius, speed]`` of the lanes (see :meth:`lanes`) of moving tracks lost
        within ``rounds`` round trips of their lane at their typical speed (and within ``memory_s``): the
        obstacle went out of sight, round a corner or behind something, and may be anywhere on its lane.
        ``rounds`` defaults to LOST_LANE_ROUNDS."""
        rounds = LOST_LANE_ROUNDS if rounds is None else rounds
        rows = []
        for tr in self.lost:
            if tr.typical_speed <= self.min_speed or t - tr.t > self.memory_s or tr.t - tr.moving_t > MOVING_HOLD_S:
                continue
            lane = self._lane_of(tr)
            if lane is not None and t - tr.t <= rounds * self._round_trip(tr, lane):
                rows.append((*lane, tr.typical_speed))
        return np.array(rows, dtype=float).reshape(-1, 6)

    def lanes(self) -> list[tuple[float, float, float, float, float]]:
        """``(ax, ay, bx, by, radius)`` of every line an obstacle has been seen shuttling along (two turning
        points known), lost tracks included: the obstacle may be anywhere on the segment a-b. Only tracks
        that were ever seen where free space had been (``dynamic_t``) have lanes."""
        return [lane for lane in map(self._lane_of, self.tracks + self.lost) if lane is not None]

    def lane_round_trips(self) -> list[tuple[float, float, float, float, float, float]]:
        """The :meth:`lanes`, each with the time (s) its obstacle takes there and back at its typical speed
        as a sixth element; inf when that speed is no more than ``min_speed`` (as in :meth:`lost_lanes`: the
        obstacle is not moving now, and a lane's length over a jitter's speed is no time to wait for)."""
        out = []
        for tr in self.tracks + self.lost:
            lane = self._lane_of(tr)
            if lane is not None:
                out.append((*lane, self._round_trip(tr, lane)))
        return out

    def _round_trip(self, tr: Track, lane) -> float:
        """Seconds ``tr`` takes there and back along ``lane`` at its typical speed; inf at or below ``min_speed``."""
        if tr.typical_speed <= self.min_speed:
            return math.inf
        return 2.0 * math.dist(lane[:2], lane[2:4]) / tr.typical_speed

    def settled_lanes(self, seen: int | None = None) -> list[tuple[float, float, float, float, float, float]]:
        """The :meth:`lanes` whose both ends are turning points seen at least ``seen`` times (by default
        settled ones, seen TURN_SETTLED times: the obstacle has shown where it turns and how fast it runs),
        each with its obstacle's typical speed (m/s) as a sixth element."""
        seen = TURN_SETTLED if seen is None else seen
        out = []
        for tr in self.tracks + self.lost:
            lane = self._lane_of(tr)
            if lane is None:
                continue
            ax, ay = tr.axis
            along = [((q[0] - tr.x) * ax + (q[1] - tr.y) * ay, q[2]) for q in tr.turns]
            if min(along)[1] >= seen and max(along)[1] >= seen:
                out.append((*lane, tr.typical_speed))
        return out

    @staticmethod
    def _lane_of(tr: Track) -> tuple[float, float, float, float, float] | None:
        """The track's lane (see :meth:`lanes`), or None when it has none."""
        if not tr.line_known or len(tr.turns) < 2 or tr.dynamic_t == -math.inf:
            return None
        ax, ay = tr.axis
        along = [(q[0] - tr.x) * ax + (q[1] - tr.y) * ay for q in tr.turns]
        lo, hi = min(along), max(along)
        if hi - lo < 0.5:
            return None
        return (tr.x + (lo - TURN_MARGIN_M) * ax, tr.y + (lo - TURN_MARGIN_M) * ay,
                tr.x + (hi + TURN_MARGIN_M) * ax, tr.y + (hi + TURN_MARGIN_M) * ay, tr.radius)

    def _learn_line(self, tr: Track, t: float) -> None:
        """Update the track's typical speed and line of motion, and record a turning point once it has come
        back ``turn_back_m`` from the farthest point of its last run along the line. Judged on positions with
        that hysteresis, not on the sign of the velocity: a centroid jumps when the faces the laser sees
        change, and a jump backwards would look like a turn."""
        speed = tr.speed
        # the median, not the maximum: a centroid that jumps as the lit faces change fakes short bursts
        tr.typical_speed = float(np.median([h[3] for h in tr.history if t - h[0] <= self.typical_s]))
        confirmed = speed > self.min_speed and tr.moving_count >= self.confirm
        if tr.axis is None:
            if confirmed:
                tr.axis, tr.direction, tr.extreme = (tr.vx / speed, tr.vy / speed), 1, (tr.x, tr.y)
            return
        ax, ay = tr.axis
        # the line: the principal direction of the recent centroids once they spread along it (a centroid
        # jumps sideways when the faces the laser sees change; over metres of travel that averages out)
        xy = np.array([h[1:3] for h in tr.history])
        if len(xy) >= 5:
            evals, evecs = np.linalg.eigh(np.cov(xy.T))
            # trusted only when the cloud is clearly elongated: then its long side is the line (kept while the
            # obstacle lingers near one end)
            if evals[1] >= self.line_spread_m ** 2 and evals[1] >= 4.0 * evals[0]:
                tr.line_known = True
                nx, ny = float(evecs[0, 1]), float(evecs[1, 1])
                if nx * ax + ny * ay < 0:
                    nx, ny = -nx, -ny
                ax, ay = tr.axis = (nx, ny)
        if tr.direction == 0:  # a revived track: its way along the line is not known yet
            if not confirmed:
                return
            tr.direction, tr.extreme = (1 if tr.vx * ax + tr.vy * ay > 0 else -1), (tr.x, tr.y)
            tr.run_from = tr.extreme
        ahead = tr.direction * ((tr.x - tr.extreme[0]) * ax + (tr.y - tr.extreme[1]) * ay)
        if ahead > 0:
            tr.extreme = (tr.x, tr.y)
            # a turning point ahead of this run that the obstacle has now run well past was never one (its
            # centroid jumped back as it went partly out of view, say): predicting a turn there would be wrong
            d, (fx, fy) = tr.direction, tr.run_from
            tr.turns = [q for q in tr.turns
                        if not (d * ((q[0] - fx) * ax + (q[1] - fy) * ay) > self.turn_back_m
                                and d * ((tr.x - q[0]) * ax + (tr.y - q[1]) * ay) > TURN_PASSED_M)]
        elif ahead < -self.turn_back_m:
            if tr.line_known:  # on a guessed line a "turn" may be the guess's error
                near = [q for q in tr.turns if math.hypot(q[0] - tr.extreme[0], q[1] - tr.extreme[1]) <= self.link_m]
                turns = [q for q in tr.turns if q not in near]
                seen = 1 + max((q[2] for q in near), default=0)
                tr.turns = (turns + [(*tr.extreme, seen)])[-self.max_turns:]
            tr.direction, tr.run_from, tr.extreme = -tr.direction, tr.extreme, (tr.x, tr.y)

    def moving_tracks(self, hold_s: float = MOVING_HOLD_S, dynamic_s: float = math.inf) -> list[Track]:
        """The tracks confirmed moving within the last ``hold_s`` seconds and seen where free space had been
        within the last ``dynamic_s`` seconds (inf: that is not asked)."""
        return [tr for tr in self.tracks if (tr.moving_count >= self.confirm or tr.t - tr.moving_t <= hold_s)
                and tr.t - tr.dynamic_t <= dynamic_s]

    def moving(self, hold_s: float = MOVING_HOLD_S) -> np.ndarray:
        """(K, 5) ``[x, y, vx, vy, radius]`` of the tracks confirmed moving within the last ``hold_s``."""
        rows = [[tr.x, tr.y, tr.vx, tr.vy, tr.radius] for tr in self.moving_tracks(hold_s)]
        return np.array(rows, dtype=float).reshape(-1, 5)

    def reset(self) -> None:
        self.tracks = []
        self.lost = []


def _fit_velocity(history, t: float, window: float) -> tuple[float, float]:
    """Least-squares velocity of the centroids (t, x, y, _) of the last ``window`` seconds."""
    h = np.array([row[:3] for row in history if t - row[0] <= window + 1e-9])
    if len(h) < 3:
        return 0.0, 0.0
    tt = h[:, 0] - h[:, 0].mean()
    den = float(np.dot(tt, tt))
    if den <= 0:
        return 0.0, 0.0
    return float(np.dot(tt, h[:, 1] - h[:, 1].mean()) / den), float(np.dot(tt, h[:, 2] - h[:, 2].mean()) / den)


#: the span of the last centroids that tell a turn before the fitted velocity does, s
RECENT_S = 0.15

#: the prediction allows for an obstacle this much slower than its recent top speed
SPEED_TOLERANCE = 0.75

#: how far a turning point may lie beside a track's line and still bound it (m), and how much farther than
#: the recorded point (a centroid) the obstacle may go before it turns (m)
TURN_LATERAL_M, TURN_MARGIN_M = 1.0, 0.3

#: a turning point ahead that an obstacle has run this far past was wrong and is forgotten (m)
TURN_PASSED_M = 0.5

#: times an obstacle must be seen turning at a point before the prediction counts on it turning there: one
#: sighting may be a centroid jump (a partial view as it goes out of sight), and a robot that crosses behind
#: an obstacle it expects to turn is hit when it does not
TURN_CONFIRM = 2

#: a turning point seen this many times is settled: the obstacle has shown where it turns and how fast it
#: runs, so the prediction narrows to TURN_SETTLED_MARGIN_M beyond it and SETTLED_SPEED_TOLERANCE of its
#: speed while it runs between two settled points (a robot waiting at a lane sees the gap it can cross)
TURN_SETTLED, TURN_SETTLED_MARGIN_M, SETTLED_SPEED_TOLERANCE = 4, 0.1, 0.9

#: the share of the ``growth`` (turning aside) a track gets between two settled turning points. It has run
#: along its line to the same two points four times each, so it is not expected to leave it; its radius
#: (lit faces plus ``margin_m``) still covers the jitter of its centroid. With the full growth the capsule
#: of a fast shuttle on a short lane grew by about 0.3 m over the horizon, which closed every gap a robot
#: waiting beside the lane could cross (seed 5045 of the suite: 70 s of circling at a 1.8 m lane).
SETTLED_GROWTH = 0.0


def _interval(L: float, ahead: float, behind: float) -> tuple[float, float]:
    """Where along its line (0 = now, + = its direction) an obstacle that has covered the distance ``L`` may
    be, given known turning points ``ahead`` and ``behind`` (distances, inf when unknown)."""
    if math.isinf(ahead):  # it may turn back at any moment, but not beyond a known turning point behind
        return max(-L, -behind), L
    if L <= ahead:
        return L, L
    if math.isinf(behind):  # turned at the known point, and may turn again anywhere on the way back
        return ahead - (L - ahead), ahead
    if ahead + behind <= 0.0:  # both turning points where it is: it stays there
        return 0.0, 0.0
    u = (L - ahead) % (2 * (ahead + behind))  # shuttling between the two known points
    pos = ahead - u if u <= ahead + behind else -behind + (u - ahead - behind)
    return pos, pos


def _turn_range(L_lo: float, L_hi: float, ahead: float, behind: float, margin_ahead: float = TURN_MARGIN_M,
                margin_behind: float = TURN_MARGIN_M) -> tuple[float, float]:
    """The union of :func:`_interval` over covered distances from ``L_lo`` to ``L_hi`` (its speed is not
    exactly known) and over turning points anywhere within ``margin_ahead`` / ``margin_behind`` of the
    recorded ones (a recorded point is a centroid, which jumps when the faces the laser sees change; the
    distances given include the margin): the ends, and every turn reached in between, for the nearest,
    middle and farthest turning points."""
    def spread(d, m):
        return [d] if math.isinf(d) else [max(0.0, d - 2 * m), max(0.0, d - m), d]

    lo, hi = math.inf, -math.inf
    for A in spread(ahead, margin_ahead):
        for B in spread(behind, margin_behind):
            cands = [L_lo, L_hi]
            if not math.isinf(A):  # it turns at L = A, then (both points known) every A + B after
                step = math.inf if math.isinf(B) else max(A + B, 1e-3)
                L = A
                while L <= L_hi and len(cands) < 64:
                    if L >= L_lo:
                        cands.append(L)
                    L += step
            for L in cands:
                e = _interval(L, A, B)
                lo, hi = min(lo, e[0]), max(hi, e[1])
    return lo, hi


def predict_on_lanes(lanes, times, growth: float) -> np.ndarray:
    """(K, len(times), 6) capsules for obstacles that may be anywhere on their lanes ``[ax, ay, bx, by,
    radius, speed]`` (as :meth:`ObstacleTracker.lost_lanes` gives them): the whole segment at every time,
    the radius growing as in :func:`predict`."""
    lanes = np.asarray(lanes, dtype=float).reshape(-1, 6)
    times = np.asarray(times, dtype=float).reshape(-1)
    out = np.repeat(lanes[:, None, :], len(times), axis=1)
    out[:, :, 4] += growth * lanes[:, 5:6] * times[None, :]
    return out


def predict(tracks, times, growth: float) -> np.ndarray:
    """(K, len(times), 6) capsules ``[ax, ay, bx, by, radius, speed]``: where each track may be at each of
    ``times`` (s from now) -- within ``radius`` of the segment a-b -- and the speed bound of its points
    (see the module doc). ``growth`` x speed per second is added to the radius (it may also turn aside),
    except between two settled turning points (SETTLED_GROWTH)."""
    times = np.asarray(times, dtype=float).reshape(-1)
    out = np.zeros((len(tracks), len(times), 6))
    for k, tr in enumerate(tracks):
        axis = tr.axis if tr.line_known else None
        fit_vx, fit_vy = tr.line_velocity
        speed = math.hypot(fit_vx, fit_vy)
        s = max(speed, tr.typical_speed)
        # slow against its recent speed, or its last few centroids moving against the fitted velocity (which
        # lags at a turn): turning back or stopping, so it may go either way along its line
        either_way = speed <= 1e-9 or speed < 0.5 * s
        if not either_way:
            old = next((h for h in tr.history if tr.t - h[0] <= RECENT_S + 1e-9), None)
            either_way = old is not None and (tr.x - old[1]) * fit_vx + (tr.y - old[2]) * fit_vy < 0
        if either_way and axis is not None:
            d = tr.direction or 1  # u along its line, the way of its last run
            ux, uy = d * axis[0], d * axis[1]
        elif speed > 1e-9:
            ux, uy = fit_vx / speed, fit_vy / speed
        else:
            ux, uy = 1.0, 0.0
        # the turning points on its line bound it: each on the side of the recent centroids' mean it lies on
        # (judged from the mean, not from where it is now: at a turning point the two sides are ambiguous);
        # it goes at most TURN_MARGIN_M beyond one. Distances along u from where it is now.
        mx = sum(h[1] for h in tr.history) / len(tr.history)
        my = sum(h[2] for h in tr.history) / len(tr.history)
        ahead = behind = math.inf
        m_ahead = m_behind = TURN_MARGIN_M
        for qx, qy, seen in tr.turns:
            if seen < TURN_CONFIRM or abs((qx - tr.x) * uy - (qy - tr.y) * ux) > TURN_LATERAL_M:
                continue
            along = (qx - tr.x) * ux + (qy - tr.y) * uy
            m = TURN_SETTLED_MARGIN_M if seen >= TURN_SETTLED else TURN_MARGIN_M
            if (qx - mx) * ux + (qy - my) * uy > 0:
                if max(0.0, along + m) < ahead:
                    ahead, m_ahead = max(0.0, along + m), m
            elif max(0.0, m - along) < behind:
                behind, m_behind = max(0.0, m - along), m
        # a margin is the settled one only where a settled point was found, so this is "both ends settled"
        settled = m_ahead == m_behind == TURN_SETTLED_MARGIN_M
        tolerance = SETTLED_SPEED_TOLERANCE if settled else SPEED_TOLERANCE
        aside = SETTLED_GROWTH * growth if settled else growth
        for i, t in enumerate(times):
            L = s * t
            if either_way:
                lo, hi = -min(L, behind), min(L, ahead)
            else:
                lo, hi = _turn_range(tolerance * L, L, ahead, behind, m_ahead, m_behind)
            out[k, i] = (tr.x + lo * ux, tr.y + lo * uy, tr.x + hi * ux, tr.y + hi * uy,
                         tr.radius + aside * s * t, s)
    return out
