"""A small tracker of moving obstacles from laser hits, so the DWA can keep out of where they are going.

Each scan: the hits that are not on the known map are clustered (single linkage within ``link_m``); each
cluster is matched to the nearest track from the previous scan within a gate; a track's velocity is the
smoothed displacement of its centroid. A track counts as moving once its speed has stayed above
``min_speed`` for ``confirm`` scans. Centroids of partly seen obstacles jitter, so the speed threshold and
the smoothing keep parked obstacles from being predicted to drive off; a false "moving" only makes the
robot more careful, since the obstacle's cells stay blocked in the local map as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)


def cluster_points(xy: np.ndarray, link_m: float) -> list[np.ndarray]:
    """Groups of points (single linkage: chained within ``link_m``)."""
    n = len(xy)
    if n == 0:
        return []
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    _, labels = connected_components(csr_matrix(d <= link_m), directed=False)
    return [xy[labels == k] for k in range(labels.max() + 1)]


class ObstacleTracker:
    """Tracks of obstacles seen in successive scans (world metres, seconds)."""

    def __init__(self, link_m: float = 0.5, max_speed: float = 3.0, min_speed: float = 0.15, confirm: int = 3,
                 smoothing: float = 0.5, max_age_s: float = 0.5, margin_m: float = 0.2):
        self.link_m, self.max_speed, self.min_speed, self.margin_m = link_m, max_speed, min_speed, margin_m
        self.confirm, self.smoothing, self.max_age_s = confirm, smoothing, max_age_s
        self.tracks: list[Track] = []

    def update(self, points_xy, t: float) -> list[Track]:
        """Feed the obstacle points of one scan taken at time ``t``; returns the current tracks."""
        pts = np.asarray(points_xy, dtype=float).reshape(-1, 2)
        pts = pts[np.isfinite(pts).all(axis=1)]
        clusters = cluster_points(pts, self.link_m)
        old = [tr for tr in self.tracks if t - tr.t <= self.max_age_s]
        new, used = [], set()
        for c in clusters:
            cx, cy = (float(v) for v in c.mean(axis=0))
            # the points lie on the visible faces: the obstacle reaches a little behind them
            radius = float(np.max(np.hypot(c[:, 0] - cx, c[:, 1] - cy))) + self.margin_m
            best, best_d = None, math.inf
            for k, tr in enumerate(old):
                if k in used:
                    continue
                d = math.hypot(cx - tr.x, cy - tr.y)
                gate = self.max_speed * max(t - tr.t, 1e-3) + self.link_m
                if d <= gate and d < best_d:
                    best, best_d = k, d
            if best is None:
                new.append(Track(cx, cy, 0.0, 0.0, radius, t))
                continue
            used.add(best)
            tr = old[best]
            dt = t - tr.t
            if dt <= 0:
                new.append(Track(cx, cy, tr.vx, tr.vy, radius, t, tr.moving_count))
                continue
            a = self.smoothing
            vx = a * (cx - tr.x) / dt + (1 - a) * tr.vx
            vy = a * (cy - tr.y) / dt + (1 - a) * tr.vy
            count = tr.moving_count + 1 if math.hypot(vx, vy) > self.min_speed else 0
            moving_t = t if count >= self.confirm else tr.moving_t
            new.append(Track(cx, cy, vx, vy, max(radius, 0.8 * tr.radius), t, count, moving_t))
        self.tracks = new
        return new

    def moving(self, hold_s: float = 1.5) -> np.ndarray:
        """(K, 5) ``[x, y, vx, vy, radius]`` of the tracks confirmed moving within the last ``hold_s``."""
        rows = [[tr.x, tr.y, tr.vx, tr.vy, tr.radius] for tr in self.tracks
                if tr.moving_count >= self.confirm or tr.t - tr.moving_t <= hold_s]
        return np.array(rows, dtype=float).reshape(-1, 5)

    def reset(self) -> None:
        self.tracks = []
