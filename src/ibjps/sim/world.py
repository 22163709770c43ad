"""The simulated world: the true map (the known one plus obstacles the robot was not told about), moving
obstacles, a 2D laser, and the collision test that judges a run.

Moving obstacles come in two kinds:

* :class:`MovingObstacle` -- an axis-aligned square shuttling between two points A and B at a constant
  speed (the paper's yellow squares of Fig. 12b). Its position is a closed-form function of time.
* :class:`Agent` -- a disc (a person, radius 0.2-0.35 m) with state, moved by the world in fixed steps of
  :data:`AGENT_STEP_S` (:meth:`World.advance`; the runner calls it once per control step with the robot's
  pose and velocity; a query past the world's clock rolls the agents on as if there were no robot).
  Between steps a position is interpolated linearly. Two behaviours:

  - ``waypoints``: walks its route ``route[0] -> route[1] -> ... -> route[-1] -> route[-2] -> ...`` (there
    and back, so every leg is one the generator checked free of walls), each leg at its own speed, pausing
    at each waypoint reached. It ignores the robot. When another agent is in its way it waits; after
    :data:`DEADLOCK_S` of waiting it turns back to the waypoint it came from.
  - ``reactive``: heads for the next point of its route at its leg speed and avoids the other agents *and
    the robot* with a reciprocal velocity obstacle, RVO (van den Berg et al., 2008), chosen by sampling:
    among :data:`RVO_DIRECTIONS` x :data:`RVO_SPEED_FRACTIONS` candidate velocities v' (plus the preferred
    velocity and standing still) it takes the one minimising ``RVO_WEIGHT_M / tc + |v' - v_pref|``, where
    ``tc`` is the time to the first contact with a neighbour j moving at the reciprocal relative velocity
    ``2 v' - v_i - v_j`` (each side takes half of the avoiding; the robot is a neighbour like any other),
    or with a wall (probed along v' at :data:`RVO_WALL_PROBES_S`), counted within :data:`RVO_HORIZON_S`.
    A goal not reached within :data:`STUCK_S` of no progress is given up for the next one.

  Whatever the behaviour, a step is taken only if it leaves the disc clear of every wall (known or not) and
  of every other agent; otherwise half of it, else none. So agents never pass through walls or each other.
  (Squares and discs are not mixed in one scenario: agents do not check the squares' tracks.)

The laser (:class:`Laser`) returns the exact range to an obstacle's surface along a jittered beam, plus
Gaussian range noise, with some returns missing; its noise comes from a generator owned by the world and
seeded with :attr:`World.seed`, so a run repeats exactly.

Unknown static obstacles are blocked cells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ibjps.grid.gridmap import GridMap
from ibjps.local.costmap import LocalMap
from ibjps.path.los import dda_start, dda_step

#: the agents' fixed time step, s (the controller's period by default, so one step per control step).
AGENT_STEP_S = 0.05
#: an agent waiting this long for another to move out of its way turns back, s.
DEADLOCK_S = 2.0
#: a reactive agent that got no nearer its goal for this long goes on to the next one, s.
STUCK_S = 8.0
#: a waypoint agent lands on its points (its last step is shortened), a reactive one gets this near, m.
ARRIVE_M = 1e-6
REACTIVE_ARRIVE_M = 0.2
#: extra gap kept between agents in the hard step check, m (covers the chord of one interpolated step).
AGENT_GAP_M = 0.02
#: RVO sampling: directions over the circle, and speeds as fractions of the agent's leg speed.
RVO_DIRECTIONS = 16
RVO_SPEED_FRACTIONS = (0.25, 0.5, 0.75, 1.0)
#: RVO penalty weight on 1 / time to collision, m (m/s x s).
RVO_WEIGHT_M = 1.5
#: contacts later than this do not count, s.
RVO_HORIZON_S = 3.0
#: times along a candidate velocity at which walls are probed, s.
RVO_WALL_PROBES_S = (0.25, 0.5, 1.0, 1.5)
#: margin a reactive agent keeps from walls and neighbours when judging candidates, m.
RVO_MARGIN_M = 0.05

WAYPOINTS, REACTIVE = "waypoints", "reactive"


@dataclass(frozen=True)
class MovingObstacle:
    """A square of half side ``half_size_m`` moving A -> B -> A ... at ``speed_mps``, starting at A at time
    ``-phase_s`` (so at t = 0 it has already travelled ``phase_s * speed``). Behaviour ``shuttle``."""

    a: tuple[float, float]
    b: tuple[float, float]
    speed_mps: float
    half_size_m: float = 0.3
    phase_s: float = 0.0

    shape = "square"
    behaviour = "shuttle"

    @property
    def size_m(self) -> float:
        """Half side, m."""
        return self.half_size_m

    def position(self, t: float) -> tuple[float, float]:
        ax, ay = self.a
        bx, by = self.b
        L = math.hypot(bx - ax, by - ay)
        if L == 0 or self.speed_mps == 0:
            return ax, ay
        d = ((t + self.phase_s) * self.speed_mps) % (2 * L)
        f = d / L if d <= L else 2 - d / L
        return ax + f * (bx - ax), ay + f * (by - ay)

    def velocity(self, t: float) -> tuple[float, float]:
        ax, ay = self.a
        bx, by = self.b
        L = math.hypot(bx - ax, by - ay)
        if L == 0 or self.speed_mps == 0:
            return 0.0, 0.0
        d = ((t + self.phase_s) * self.speed_mps) % (2 * L)
        sign = 1.0 if d <= L else -1.0
        return sign * self.speed_mps * (bx - ax) / L, sign * self.speed_mps * (by - ay) / L


@dataclass(frozen=True)
class Agent:
    """A disc of radius ``radius_m`` (m) starting at ``route[0]`` (world metres) and moving along ``route``
    there and back (see the module doc). Leg k (from one route point to the next) is walked at
    ``speeds_mps[k % len]`` (m/s); on reaching a route point it pauses ``pauses_s[k % len]`` (s).
    ``behaviour`` is ``"waypoints"`` or ``"reactive"``."""

    route: tuple[tuple[float, float], ...]
    radius_m: float = 0.25
    speeds_mps: tuple[float, ...] = (1.0,)
    pauses_s: tuple[float, ...] = (0.0,)
    behaviour: str = WAYPOINTS

    shape = "disc"

    def __post_init__(self):
        if len(self.route) < 2:
            raise ValueError("an agent's route needs at least two points")
        if not (self.radius_m > 0 and self.speeds_mps and min(self.speeds_mps) >= 0 and self.pauses_s
                and min(self.pauses_s) >= 0):
            raise ValueError("an agent needs a positive radius, speeds >= 0 and pauses >= 0")
        if self.behaviour not in (WAYPOINTS, REACTIVE):
            raise ValueError(f"agent behaviour must be {WAYPOINTS!r} or {REACTIVE!r}, got {self.behaviour!r}")

    @property
    def size_m(self) -> float:
        """Radius, m."""
        return self.radius_m


@dataclass(frozen=True)
class Laser:
    """A planar laser at the robot's centre: ``beams`` rays evenly over 360 degrees up to ``range_m`` (m).

    Each beam's true direction is its nominal one plus Gaussian jitter of ``angle_sigma_rad`` (rad); its
    range is the exact distance along that direction to the first obstacle surface (a blocked cell's square,
    the map edge, a square or a disc) plus Gaussian noise of ``range_sigma_m`` (m), and it is reported along
    the *nominal* direction (the scanner believes its beams are where they should be). A fraction
    ``dropout`` of the beams return nothing, and a beam whose range reaches ``range_m`` saw nothing: both
    are reported as no hit, their end at ``range_m`` along the nominal direction. ``nudge_m`` (m, default 0)
    is the old noiseless model's trick of moving each hit that far towards the centre of what it hit, so it
    lies inside the obstacle; see :meth:`nudged`."""

    beams: int = 180
    range_m: float = 8.0
    range_sigma_m: float = 0.02
    angle_sigma_rad: float = 0.002
    dropout: float = 0.02
    nudge_m: float = 0.0

    def __post_init__(self):
        if int(self.beams) != self.beams or self.beams < 1:
            raise ValueError(f"laser beams must be a positive integer, got {self.beams!r}")
        if not (math.isfinite(self.range_m) and self.range_m > 0):
            raise ValueError(f"laser range must be a positive number of metres, got {self.range_m!r}")
        if not (self.range_sigma_m >= 0 and self.angle_sigma_rad >= 0 and 0 <= self.dropout < 1
                and self.nudge_m >= 0):
            raise ValueError("laser noise must be >= 0 and its dropout in [0, 1)")

    @classmethod
    def exact(cls, beams: int = 180, range_m: float = 8.0) -> Laser:
        """No noise, no jitter, no missing returns: ranges to the surfaces exactly."""
        return cls(beams, range_m, 0.0, 0.0, 0.0)

    @classmethod
    def nudged(cls, beams: int = 180, range_m: float = 8.0) -> Laser:
        """The simulator's old laser: exact, each hit moved 1 mm into what it hit."""
        return cls(beams, range_m, 0.0, 0.0, 0.0, nudge_m=1e-3)


@njit(cache=True)
def _cast_static(blocked, gx0, gy0, dirx, diry, max_cells, out, hit_cell):
    """Distance (cells) along each unit direction from (gx0, gy0) to the first blocked cell square or the map
    edge, at most ``max_cells``; ``hit_cell[i]`` = (x, y) of the cell the beam stopped in (which may be off
    the map)."""
    H, W = blocked.shape
    for i in range(dirx.shape[0]):
        dx, dy = dirx[i], diry[i]
        ix, iy, sx, sy, tdx, tdy, tx, ty = dda_start(gx0, gy0, dx, dy)
        t = 0.0
        while True:
            if ix < 0 or iy < 0 or ix >= W or iy >= H or blocked[iy, ix]:
                break
            t = min(tx, ty)  # the border the step crosses
            ix, iy, tx, ty = dda_step(ix, iy, sx, sy, tdx, tdy, tx, ty)
            if t >= max_cells:
                t = max_cells
                break
        out[i] = min(t, max_cells)
        hit_cell[i, 0] = ix
        hit_cell[i, 1] = iy


def _ray_square(x, y, c, s, ox, oy, h):
    """Distance along the unit rays (c, s) from (x, y) to the square of centre (ox, oy), half side h
    (inf where a ray misses; 0 from inside)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1x, t2x = (ox - h - x) / c, (ox + h - x) / c
        t1y, t2y = (oy - h - y) / s, (oy + h - y) / s
    tmin = np.maximum(np.minimum(t1x, t2x), np.minimum(t1y, t2y))
    tmax = np.minimum(np.maximum(t1x, t2x), np.maximum(t1y, t2y))
    # (a ray parallel to a side divides by 0: +-inf give the right answer; 0/0 = NaN is no hit)
    hit = (tmax >= np.maximum(tmin, 0)) & np.isfinite(tmin)
    return np.where(hit, np.maximum(tmin, 0.0), np.inf)


def _ray_disc(x, y, c, s, ox, oy, r):
    """Distance along the unit rays (c, s) from (x, y) to the disc of centre (ox, oy), radius r."""
    px, py = ox - x, oy - y
    b = c * px + s * py  # along the ray to the centre's foot
    d2 = px * px + py * py - b * b  # squared distance of the centre from the ray's line
    inside = px * px + py * py <= r * r
    with np.errstate(invalid="ignore"):
        t = b - np.sqrt(r * r - d2)
    ok = (d2 <= r * r) & (b >= 0)
    return np.where(inside, 0.0, np.where(ok, np.maximum(t, 0.0), np.inf))


def _gap(points, shape, centre, size):
    """Distance (m) from ``points`` (P, 2) to a square (half side ``size``) or disc (radius ``size``) at
    ``centre``; < 0 inside (for a square: minus the depth to the nearest side)."""
    dx = np.abs(points[:, 0] - centre[0])
    dy = np.abs(points[:, 1] - centre[1])
    if shape == "disc":
        return np.hypot(dx, dy) - size
    ex, ey = dx - size, dy - size
    outside = np.hypot(np.maximum(ex, 0.0), np.maximum(ey, 0.0))
    return np.where((ex <= 0) & (ey <= 0), np.maximum(ex, ey), outside)


def _nearest_point(point, shape, centre, size):
    """The point of the obstacle's surface (or body) nearest ``point``."""
    p, m = np.asarray(point, float), np.asarray(centre, float)
    if shape == "disc":
        d = p - m
        n = math.hypot(*d) or 1.0
        return m + d * (size / n)
    return np.clip(p, m - size, m + size)


@dataclass
class World:
    """The truth a simulated robot drives in. ``known`` is the map the robot is given; ``unknown_cells``
    (K, 2) cells (x, y) are blocked in reality only; ``moving`` are the moving obstacles
    (:class:`MovingObstacle` squares and :class:`Agent` discs); ``seed`` seeds the laser's noise.

    The world is stateful: its agents move on with :meth:`advance` and its laser draws noise on every
    :meth:`scan`. :meth:`fresh` gives a copy back at time 0."""

    known: GridMap
    unknown_cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), dtype=np.int64))
    moving: tuple = ()
    laser: Laser = field(default_factory=Laser)
    seed: int = 0

    def __post_init__(self):
        cells = np.asarray(self.unknown_cells, dtype=np.int64).reshape(-1, 2)
        self.unknown_cells = cells
        true = self.known.blocked.copy()
        if len(cells):
            if not np.all(self.known.in_bounds(cells[:, 0], cells[:, 1])):
                raise ValueError("an unknown obstacle cell is off the map")
            true[cells[:, 1], cells[:, 0]] = True
        self.truth = LocalMap(self.known.replace(blocked=true))
        self.moving = tuple(self.moving)
        self.rng = np.random.default_rng(self.seed)
        self._agents = [k for k, ob in enumerate(self.moving) if isinstance(ob, Agent)]
        agents = [self.moving[k] for k in self._agents]
        n = len(agents)
        self._pos = np.array([a.route[0] for a in agents], dtype=float).reshape(n, 2)
        self._vel = np.zeros((n, 2))
        self._target = np.ones(n, dtype=np.int64)  # index into the route of the point headed for
        self._dir = np.ones(n, dtype=np.int64)  # +1 along the route, -1 back
        self._leg = np.zeros(n, dtype=np.int64)  # legs begun so far (picks speed and pause)
        self._pause = np.zeros(n)  # pause left, s
        self._waited = np.zeros(n)  # time blocked by another agent, s
        self._best = np.full(n, np.inf)  # reactive: nearest the current goal so far, m
        self._since = np.zeros(n)  # reactive: time since it last got nearer, s
        self._radius = np.array([a.radius_m for a in agents], dtype=float)
        self._clock = 0
        self._history = [self._pos.copy()]  # agent positions at step k * AGENT_STEP_S
        if n and np.min(self.truth.clearance(self._pos, cap_m=1.0) - self._radius) < 0:
            raise ValueError("an agent starts inside a wall")

    def fresh(self) -> World:
        """The same world back at time 0 (agents at their starts, the laser's noise from its seed)."""
        return World(self.known, self.unknown_cells, self.moving, self.laser, self.seed)

    # ------------------------------------------------------------------ motion
    def advance(self, t: float, dt: float, robot_pose=None, robot_velocity=None, robot_radius_m: float = 0.25):
        """Move the agents on from time ``t`` to ``t + dt`` (s) while the robot is at ``robot_pose`` (x, y, yaw)
        driving at ``robot_velocity`` (vx, vy) m/s in the world frame (None: no robot). Steps already taken
        are kept: calling it again for the same interval does nothing."""
        robot = None
        if robot_pose is not None:
            vx, vy = (0.0, 0.0) if robot_velocity is None else robot_velocity
            robot = (float(robot_pose[0]), float(robot_pose[1]), float(vx), float(vy), float(robot_radius_m))
        while self._clock * AGENT_STEP_S < t + dt - 1e-9:
            self._step(robot)

    def positions(self, t: float) -> np.ndarray:
        """(M, 2) centres of every moving obstacle at time ``t`` (s). Agents past the world's clock are rolled
        on without a robot."""
        out = np.empty((len(self.moving), 2))
        if self._agents:
            if t > self._clock * AGENT_STEP_S:
                self.advance(self._clock * AGENT_STEP_S, t - self._clock * AGENT_STEP_S)
            f = max(t, 0.0) / AGENT_STEP_S
            k = min(int(math.floor(f)), self._clock - 1) if self._clock else 0
            a = self._history[k]
            b = self._history[min(k + 1, self._clock)]
            w = min(max(f - k, 0.0), 1.0)
            out[self._agents] = a + w * (b - a)
        for k, ob in enumerate(self.moving):
            if isinstance(ob, MovingObstacle):
                out[k] = ob.position(t)
        return out

    def _step(self, robot):
        """One agent step of AGENT_STEP_S (see the module doc)."""
        h = AGENT_STEP_S
        agents = [self.moving[k] for k in self._agents]
        want = np.zeros_like(self._pos)
        for i, a in enumerate(agents):
            if self._pause[i] > 0:
                self._pause[i] = max(0.0, self._pause[i] - h)
                continue
            goal = np.asarray(a.route[self._target[i]], float)
            d = goal - self._pos[i]
            dist = math.hypot(*d)
            speed = a.speeds_mps[self._leg[i] % len(a.speeds_mps)]
            pref = d / dist * min(speed, dist / h) if dist > 0 else np.zeros(2)
            want[i] = pref if a.behaviour == WAYPOINTS else self._rvo(i, pref, speed, robot)
        new = self._pos.copy()
        for i in range(len(agents)):
            moved = False
            for f in (1.0, 0.5):
                q = self._pos[i] + f * h * want[i]
                if self._free(i, q, new):
                    new[i], moved = q, f == 1.0
                    break
            if not moved and np.any(want[i]):
                self._waited[i] += h
            else:
                self._waited[i] = 0.0
        self._vel = (new - self._pos) / h
        self._pos = new
        for i, a in enumerate(agents):
            d = math.dist(self._pos[i], a.route[self._target[i]])
            arrived = d <= (REACTIVE_ARRIVE_M if a.behaviour == REACTIVE else ARRIVE_M)
            if a.behaviour == REACTIVE:
                if d < self._best[i] - 1e-3:
                    self._best[i], self._since[i] = d, 0.0
                else:
                    self._since[i] += h
            if arrived or (a.behaviour == REACTIVE and self._since[i] > STUCK_S):
                self._pause[i] = a.pauses_s[self._leg[i] % len(a.pauses_s)] if arrived else 0.0
                self._next(i, len(a.route))
            elif a.behaviour == WAYPOINTS and self._waited[i] > DEADLOCK_S:
                self._dir[i] = -self._dir[i]  # back to where it came from: that leg was free
                self._target[i] += self._dir[i]
                self._leg[i] += 1
                self._waited[i] = 0.0
        self._clock += 1
        self._history.append(self._pos.copy())

    def _next(self, i, n):
        nxt = self._target[i] + self._dir[i]
        if not 0 <= nxt < n:
            self._dir[i] = -self._dir[i]
            nxt = self._target[i] + self._dir[i]
        self._target[i] = nxt
        self._leg[i] += 1
        self._best[i], self._since[i] = np.inf, 0.0

    def _free(self, i, q, new) -> bool:
        """Agent i may stand at ``q``: clear of walls and of the other agents (those already moved this step
        where they went, the others where they are), and of the midway point's walls."""
        r = self._radius[i]
        mid = 0.5 * (q + self._pos[i])
        if np.min(self.truth.clearance(np.array([q, mid]), cap_m=r + 0.1)) < r:
            return False
        others = np.arange(len(self._radius)) != i
        if not others.any():
            return True
        gaps = np.hypot(*(new[others] - q).T) - self._radius[others] - r
        return bool(np.min(gaps) >= AGENT_GAP_M)

    def _rvo(self, i, pref, speed, robot):
        """The sampled RVO velocity of reactive agent i (see the module doc)."""
        r = self._radius[i]
        ang = np.arange(RVO_DIRECTIONS) * (2 * math.pi / RVO_DIRECTIONS)
        fr = np.asarray(RVO_SPEED_FRACTIONS) * speed
        cand = np.concatenate([np.stack([np.outer(fr, np.cos(ang)).ravel(), np.outer(fr, np.sin(ang)).ravel()], 1),
                               [pref, [0.0, 0.0]]])
        p, v = self._pos[i], self._vel[i]
        # neighbours: the other agents, then the robot
        others = np.arange(len(self._radius)) != i
        npos, nvel, nrad = self._pos[others], self._vel[others], self._radius[others]
        if robot is not None:
            npos = np.vstack([npos, [robot[:2]]])
            nvel = np.vstack([nvel, [robot[2:4]]])
            nrad = np.append(nrad, robot[4])
        tc = np.full(len(cand), np.inf)
        if len(npos):
            rel_p = npos - p  # (J, 2)
            rel_v = 2 * cand[:, None, :] - v - nvel[None, :, :]  # (C, J, 2): reciprocal
            R = nrad + r + RVO_MARGIN_M
            # |rel_p - rel_v t| = R: a t^2 - 2 b t + c = 0
            a = np.sum(rel_v ** 2, axis=2)
            b = np.sum(rel_v * rel_p, axis=2)
            c = np.sum(rel_p ** 2, axis=1) - R ** 2
            disc = b * b - a * c
            with np.errstate(divide="ignore", invalid="ignore"):
                t_hit = np.where((disc >= 0) & (b > 0) & (a > 0), (b - np.sqrt(np.maximum(disc, 0))) / a, np.inf)
            t_hit = np.where(c <= 0, np.where(b > 0, 0.0, np.inf), t_hit)  # touching: only closing in counts
            tc = np.min(t_hit, axis=1)
        probes = np.asarray(RVO_WALL_PROBES_S)
        pts = p + cand[:, None, :] * probes[None, :, None]  # (C, S, 2)
        clear = self.truth.clearance(pts.reshape(-1, 2), cap_m=r + 1.0).reshape(len(cand), len(probes))
        blocked = clear < r + RVO_MARGIN_M
        t_wall = np.where(blocked.any(axis=1), probes[np.argmax(blocked, axis=1)], np.inf)
        tc = np.minimum(tc, t_wall)
        with np.errstate(divide="ignore"):
            cost = np.where(tc <= RVO_HORIZON_S, RVO_WEIGHT_M / np.maximum(tc, 1e-3), 0.0)
        cost = cost + np.hypot(*(cand - pref).T)
        return cand[int(np.argmin(cost))]

    # ------------------------------------------------------------------ sensing
    def scan(self, pose, t: float):
        """One laser scan from ``pose`` at time ``t``: ``(origin_xy (1, 2), end_xy (N, 2), hit (N,))``, world
        metres (see :class:`Laser`). Draws the scan's noise from the world's generator."""
        x, y, yaw = pose
        las = self.laser
        n, rmax = las.beams, las.range_m
        nominal = yaw + np.arange(n) * (2 * math.pi / n)
        # every draw is made whatever the model, so the stream does not depend on which noise is on
        jitter = self.rng.standard_normal(n) * las.angle_sigma_rad
        noise = self.rng.standard_normal(n) * las.range_sigma_m
        missing = self.rng.random(n) < las.dropout
        ang = nominal + jitter
        c, s = np.cos(ang), np.sin(ang)
        # static cells: march in grid units (row axis points down, hence -sin after the map's rotation)
        tf = self.truth.tf
        gdx = c * tf[2] + s * tf[3]
        gdy = -(-c * tf[3] + s * tf[2])
        g0 = self.truth.to_grid([[x, y]])[0]
        res = self.known.resolution
        dist = np.empty(n)
        cell = np.empty((n, 2), dtype=np.int64)
        _cast_static(self.truth.blocked, float(g0[0]), float(g0[1]), gdx, gdy, rmax / res, dist, cell)
        dist *= res
        centre = np.stack(self.known.cell_to_world(cell[:, 0], cell[:, 1]), axis=1)  # of what each beam hit
        for ob, (ox, oy) in zip(self.moving, self.positions(t), strict=True):
            cast = _ray_disc if ob.shape == "disc" else _ray_square
            dm = cast(x, y, c, s, ox, oy, ob.size_m)
            nearer = dm < dist
            dist = np.where(nearer, dm, dist)
            centre[nearer] = (ox, oy)
        hit = dist < rmax - 1e-9
        measured = np.clip(dist + np.where(hit, noise, 0.0), 0.0, rmax)
        hit &= ~missing & (measured < rmax - 1e-9)
        measured = np.where(hit, measured, rmax)
        cn, sn = np.cos(nominal), np.sin(nominal)
        end = np.stack([x + cn * measured, y + sn * measured], axis=1)
        if las.nudge_m > 0:
            # the old model: the point moved into the obstacle, so it lies inside the hit cell even grazing
            toward = centre - end
            norm = np.hypot(toward[:, 0], toward[:, 1])
            norm[norm == 0] = 1.0
            end = np.where(hit[:, None], end + las.nudge_m * toward / norm[:, None], end)
        return np.array([[x, y]]), end, hit

    # ------------------------------------------------------------------ judging
    def _circle_centres(self, pose, circles):
        x, y, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        circles = np.asarray(circles, dtype=float).reshape(-1, 3)
        pts = np.stack([x + c * circles[:, 0] - s * circles[:, 1], y + s * circles[:, 0] + c * circles[:, 1]], 1)
        return pts, circles[:, 2]

    def clearance(self, pose, circles, t: float) -> tuple[float, str]:
        """The smallest gap (metres, < 0 = overlap) between the robot's circles and any obstacle, and what
        it is ("static" for the map and the unknown cells, "moving" for a moving obstacle of any shape)."""
        pts, rads = self._circle_centres(pose, circles)
        best, kind = float(np.min(self.truth.clearance(pts, cap_m=50.0) - rads)), "static"
        for ob, centre in zip(self.moving, self.positions(t), strict=True):
            g = float(np.min(_gap(pts, ob.shape, centre, ob.size_m) - rads))
            if g < best:
                best, kind = g, "moving"
        return best, kind

    def contact(self, pose, circles, t: float):
        """The moving obstacle nearest the robot's body at ``t``: ``(index, gap_m, circle_xy, surface_xy)``, the
        robot circle and the point of the obstacle nearest each other; None without moving obstacles."""
        if not self.moving:
            return None
        pts, rads = self._circle_centres(pose, circles)
        best = None
        for k, (ob, centre) in enumerate(zip(self.moving, self.positions(t), strict=True)):
            g = _gap(pts, ob.shape, centre, ob.size_m) - rads
            j = int(np.argmin(g))
            if best is None or g[j] < best[1]:
                best = (k, float(g[j]), pts[j], _nearest_point(pts[j], ob.shape, centre, ob.size_m))
        return best

    def nearest_moving(self, pose, t: float):
        """The moving obstacle nearest to the robot's centre and its distance (None without any)."""
        if not self.moving:
            return None, math.inf
        p = self.positions(t)
        d = np.hypot(p[:, 0] - pose[0], p[:, 1] - pose[1])
        k = int(np.argmin(d))
        return self.moving[k], float(d[k])
