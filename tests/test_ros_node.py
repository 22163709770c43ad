"""The ROS 1 node against a real rosmaster: make_plan, the move_base action driven through the simulated base,
map updates and bad input.

One rosmaster on a free loopback port, the node (``python -m ibjps.ros1``) and the simulated base
(``python -m ibjps.ros.simbase``) as subprocesses, and this process as the client node (``rospy.init_node``
works once per process). Every process started here is stopped by its PID with SIGTERM (then SIGKILL).
Without a ROS install these tests skip, except under ``CI=true``, where they fail.
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import xmlrpc.client

import numpy as np
import pytest

import ibjps
from ibjps.ros._rospath import ros_available
from ibjps.ros.occupancy import quaternion_from_yaw, to_msg

pytestmark = [pytest.mark.ros, pytest.mark.filterwarnings("ignore:notifyAll:DeprecationWarning")]

#: first start of the node on a cold numba cache compiles every kernel (minutes on 2 cores)
NODE_START_TIMEOUT_S = 900
RES = 0.1
PARAMS = """\
controller_frequency: 20.0
xy_goal_tolerance: 0.25
yaw_goal_tolerance: 0.3
max_vel_x: 1.0
oscillation_timeout: 3.0
max_recoveries: 2
"""


def _require_ros():
    ok, reason = ros_available()
    if ok and shutil.which("rosmaster") is None:
        ok, reason = False, "rosmaster is not on PATH (install python3-rosmaster: sh tools/install-ros.sh)"
    if not ok:
        if os.environ.get("CI") == "true":  # CI installs ROS (README test command): a skip would hide a failure
            pytest.fail(f"ROS 1 is required under CI: {reason}")
        pytest.skip(reason)


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Procs:
    """Subprocesses started by this module; each is stopped by its own PID."""

    def __init__(self, logdir, env):
        self.logdir, self.env, self.procs = logdir, env, []

    def start(self, name, argv):
        log = open(self.logdir / f"{name}.out", "wb")
        proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=self.env, stdin=subprocess.DEVNULL)
        log.close()
        self.procs.append((name, proc))
        return proc

    def output(self, name) -> str:
        return (self.logdir / f"{name}.out").read_text(errors="replace")

    def stop_all(self):
        for _, proc in reversed(self.procs):
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGTERM)  # a backgrounded rosmaster ignores SIGINT
        for _, proc in reversed(self.procs):
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)


def _wait_master(uri, proc, timeout=30.0):
    server = xmlrpc.client.ServerProxy(uri)
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if proc.poll() is not None:
            raise RuntimeError(f"rosmaster exited with {proc.returncode}")
        try:
            server.getPid("/ibjps_test")
            return
        except OSError:
            time.sleep(0.1)
    raise RuntimeError(f"rosmaster at {uri} did not answer in {timeout} s")


class Ros:
    """The client side: rospy plus the message classes, and small helpers."""

    def __init__(self, procs):
        from ibjps.ros._rospath import import_rospy

        self.rospy = rospy = import_rospy()
        import actionlib
        from actionlib_msgs.msg import GoalStatus
        from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
        from move_base_msgs.msg import MoveBaseAction, MoveBaseActionResult, MoveBaseGoal
        from nav_msgs.msg import OccupancyGrid, Odometry, Path
        from nav_msgs.srv import GetPlan, GetPlanRequest
        from rosgraph_msgs.msg import Log
        from sensor_msgs.msg import LaserScan

        self.procs = procs
        self.actionlib, self.GoalStatus, self.MoveBaseAction, self.MoveBaseGoal = (actionlib, GoalStatus,
                                                                                     MoveBaseAction, MoveBaseGoal)
        self.PoseStamped, self.OccupancyGrid, self.GetPlanRequest = PoseStamped, OccupancyGrid, GetPlanRequest
        rospy.init_node("ibjps_test_client", anonymous=True, disable_signals=True)
        self.map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
        self.pose_pub = rospy.Publisher("/initialpose", PoseWithCovarianceStamped, queue_size=1, latch=True)
        self.simple_pub = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1)
        self.odom_pub = None
        self.PoseWithCovarianceStamped, self.Odometry, self.LaserScan = PoseWithCovarianceStamped, Odometry, LaserScan
        self.lock = threading.Lock()
        self.plans, self.logs, self.results, self.cmds = [], [], [], []
        self.odom = None
        rospy.Subscriber("/move_base/plan", Path, self._append(self.plans))
        rospy.Subscriber("/rosout", Log, self._append(self.logs))
        rospy.Subscriber("/move_base/result", MoveBaseActionResult, self._append(self.results))
        rospy.Subscriber("/cmd_vel", Twist, self._append(self.cmds))
        rospy.Subscriber("/odom", Odometry, self._on_odom)
        self.make_plan = rospy.ServiceProxy("/move_base/make_plan", GetPlan)

    def _append(self, into):
        def cb(msg):
            with self.lock:
                into.append(msg)
        return cb

    def _on_odom(self, msg):
        with self.lock:
            self.odom = msg

    def pose(self):
        from ibjps.ros.occupancy import yaw_from_quaternion

        with self.lock:
            m = self.odom
        if m is None:
            return None
        p, q = m.pose.pose.position, m.pose.pose.orientation
        return p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def pose_stamped(self, x, y, yaw=0.0, frame="map"):
        ps = self.PoseStamped()
        ps.header.frame_id = frame
        ps.header.stamp = self.rospy.Time.now()
        ps.pose.position.x, ps.pose.position.y = x, y
        q = ps.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_yaw(yaw)
        return ps

    def publish_map(self, grid):
        self.map_pub.publish(to_msg(grid, self.OccupancyGrid(), frame_id="map"))

    def place_robot(self, x, y, yaw=0.0, timeout=10.0):
        msg = self.PoseWithCovarianceStamped()
        msg.header.frame_id = "map"
        msg.pose.pose = self.pose_stamped(x, y, yaw).pose
        self.pose_pub.publish(msg)
        assert wait_for(lambda: (p := self.pose()) is not None and math.hypot(p[0] - x, p[1] - y) < 1e-6,
                        timeout), f"the simulated base did not move to ({x}, {y}): {self.pose()}"
        time.sleep(0.3)  # let the node see the new odometry

    def plan_request(self, start, goal, tolerance=0.0):
        req = self.GetPlanRequest()
        req.start, req.goal, req.tolerance = self.pose_stamped(*start), self.pose_stamped(*goal), tolerance
        return req

    def client(self):
        c = self.actionlib.SimpleActionClient("/move_base", self.MoveBaseAction)
        assert c.wait_for_server(self.rospy.Duration(30))
        return c

    def goal(self, x, y, yaw=0.0, frame="map"):
        g = self.MoveBaseGoal()
        g.target_pose = self.pose_stamped(x, y, yaw, frame)
        return g

    def logged(self, fragment, node="/move_base"):
        with self.lock:
            return [m.msg for m in self.logs if m.name == node and fragment in m.msg]


def wait_for(pred, timeout, step=0.05) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return True
        time.sleep(step)
    return bool(pred())


# --------------------------------------------------------------------------- maps (resolution 0.1 m)
def open_map(w=60, h=40):
    blocked = np.zeros((h, w), bool)
    blocked[0, :] = blocked[-1, :] = blocked[:, 0] = blocked[:, -1] = True
    return ibjps.GridMap(blocked, resolution=RES, origin=(-1.0, -0.5, 0.0))


def wall_map(gap_top=True):
    """A wall across x = 2.0..2.2 m with a 1.3 m gap at the top (y 2.5..3.4 m ... world, see origin)."""
    g = open_map()
    blocked = g.blocked.copy()
    rows = slice(14, 39) if gap_top else slice(1, 26)
    blocked[rows, 30:32] = True
    return g.replace(blocked=blocked)


def boxed_map():
    """A closed box around x 3..4 m, y 0.5..1.5 m world: a goal inside is unreachable."""
    g = open_map()
    blocked = g.blocked.copy()
    blocked[19:31, 39:52] = True
    blocked[21:29, 41:50] = False
    return g.replace(blocked=blocked)


def world_cells(grid, points):
    return [grid.world_to_cell(x, y) for x, y in points]


def assert_collision_free(grid, points, step=0.01):
    pts = np.asarray(points)
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(1, int(math.ceil(np.hypot(*(b - a)) / step)))
        for t in np.linspace(0, 1, n + 1):
            x, y = a + t * (b - a)
            assert grid.is_free(*grid.world_to_cell(x, y)), f"plan point ({x:.3f}, {y:.3f}) is in an obstacle"


# --------------------------------------------------------------------------- fixture
@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    _require_ros()
    tmp = tmp_path_factory.mktemp("ros")
    port = _free_port()
    uri = f"http://127.0.0.1:{port}"
    env_vars = {"ROS_MASTER_URI": uri, "ROS_IP": "127.0.0.1", "ROS_HOME": str(tmp / "home"),
                "ROS_LOG_DIR": str(tmp / "log")}
    saved = {k: os.environ.get(k) for k in env_vars}
    os.environ.update(env_vars)  # for this process's client node (rospy reads them at init_node)
    env = dict(os.environ)
    procs = Procs(tmp, env)
    (tmp / "params.yaml").write_text(PARAMS)
    try:
        master = procs.start("rosmaster", ["rosmaster", "--core", "-p", str(port)])
        _wait_master(uri, master)
        procs.start("simbase", [sys.executable, "-m", "ibjps.ros.simbase", "--params", str(tmp / "params.yaml"),
                                "_x:=0.0", "_y:=0.5"])
        node = procs.start("node", [sys.executable, "-m", "ibjps.ros1", "--params", str(tmp / "params.yaml")])
        client = Ros(procs)
        t0 = time.monotonic()
        while True:  # the node advertises make_plan once its kernels are loaded
            try:
                client.rospy.wait_for_service("/move_base/make_plan", timeout=5)
                break
            except client.rospy.ROSException:
                if node.poll() is not None:
                    pytest.fail(f"the node exited with {node.returncode}:\n{procs.output('node')[-3000:]}")
                if time.monotonic() - t0 > NODE_START_TIMEOUT_S:
                    pytest.fail(f"the node did not start in {NODE_START_TIMEOUT_S} s:\n{procs.output('node')[-3000:]}")
        yield client
        assert node.poll() is None, f"the node died:\n{procs.output('node')[-3000:]}"
    finally:
        procs.stop_all()
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _use_map(ros, grid):
    """Publish ``grid`` and wait until the node plans on it."""
    ros.publish_map(grid)
    free = np.argwhere(~grid.blocked)
    a, b = free[0], free[-1]
    pa, pb = grid.cell_to_world(a[1], a[0]), grid.cell_to_world(b[1], b[0])
    want = ibjps.plan(grid, (int(a[1]), int(a[0])), (int(b[1]), int(b[0])))
    want_pts = ibjps.smooth(want, grid).points if want.found else np.empty((0, 2))

    def current():
        got = ros.make_plan(ros.plan_request(pa, pb)).plan.poses
        pts = np.array([[p.pose.position.x, p.pose.position.y] for p in got]).reshape(-1, 2)
        return pts.shape == want_pts.shape and np.allclose(pts, want_pts, rtol=0, atol=1e-9)

    assert wait_for(current, 10.0, 0.1), "the node did not take the new map"


def _plan_points(resp):
    return np.array([[p.pose.position.x, p.pose.position.y] for p in resp.plan.poses]).reshape(-1, 2)


# --------------------------------------------------------------------------- tests
def test_make_plan_equals_the_library_plan(ros):
    grid = wall_map()
    _use_map(ros, grid)
    start, goal = (0.0, 0.5), (3.5, 0.5)
    resp = ros.make_plan(ros.plan_request(start, goal))
    assert resp.plan.header.frame_id == "map"
    pts = _plan_points(resp)
    s, g = grid.world_to_cell(*start), grid.world_to_cell(*goal)
    want = ibjps.smooth(ibjps.plan(grid, s, g, algorithm="ibjps"), grid)
    assert pts.shape == want.points.shape
    np.testing.assert_allclose(pts, want.points, rtol=0, atol=1e-9)
    assert_collision_free(grid, pts)
    assert max(p[1] for p in pts) > 2.0  # it went round the wall, through the gap at the top
    # orientations follow the path
    q = resp.plan.poses[0].pose.orientation
    assert math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z) == pytest.approx(want.heading[0], abs=1e-6)


def test_make_plan_tolerance_and_failures(ros):
    grid = boxed_map()
    _use_map(ros, grid)
    wall = (2.95, 1.0)  # inside the box's wall (cell column 39)
    assert not grid.is_free(*grid.world_to_cell(*wall))
    assert _plan_points(ros.make_plan(ros.plan_request((0.0, 0.5), wall))).size == 0
    pts = _plan_points(ros.make_plan(ros.plan_request((0.0, 0.5), wall, tolerance=0.3)))
    assert len(pts) > 0
    end = grid.world_to_cell(*pts[-1])
    assert grid.is_free(*end) and math.dist(pts[-1], wall) <= 0.3 + 1e-9
    assert grid.cell_to_world(*end)[0] < 2.95  # the reachable side of the wall, not the inside of the box
    inside = (3.5, 1.0)
    assert grid.is_free(*grid.world_to_cell(*inside))
    assert _plan_points(ros.make_plan(ros.plan_request((0.0, 0.5), inside))).size == 0  # unreachable
    assert wait_for(lambda: ros.logged("unreachable"), 5.0)
    assert _plan_points(ros.make_plan(ros.plan_request((0.0, 0.5), (50.0, 0.5)))).size == 0  # off the map
    assert wait_for(lambda: ros.logged("off the map"), 5.0)
    req = ros.plan_request((0.0, 0.5), (1.0, 0.5))
    req.goal.header.frame_id = "odom"  # a frame the node does not know
    assert _plan_points(ros.make_plan(req)).size == 0
    assert wait_for(lambda: ros.logged("frame 'odom' is unknown"), 5.0)
    req = ros.plan_request((0.0, 0.5), (float("nan"), 0.5))
    assert _plan_points(ros.make_plan(req)).size == 0


def test_move_base_goal_succeeds_through_the_simulated_base(ros):
    # round a wall, through the gap at its top: the robot (0.25 m) is wider than two cells of this map
    grid = wall_map()
    _use_map(ros, grid)
    ros.place_robot(0.0, 0.5, 0.0)
    n_plans = len(ros.plans)
    c = ros.client()
    feedback = []
    c.send_goal(ros.goal(3.5, 0.5, math.pi / 2), feedback_cb=feedback.append)
    assert c.wait_for_result(ros.rospy.Duration(90)), "no result in 90 s"
    assert c.get_state() == ros.GoalStatus.SUCCEEDED, c.get_goal_status_text()
    x, y, yaw = ros.pose()
    assert math.hypot(x - 3.5, y - 0.5) <= 0.25 + 0.1  # tolerance, plus what the base rolls while braking
    assert max(p.pose.position.y for p in ros.plans[-1].poses) > 2.0  # the plan went round the wall
    assert abs(math.remainder(yaw - math.pi / 2, 2 * math.pi)) <= 0.3 + 0.1  # the goal's heading
    assert feedback and feedback[-1].base_position.header.frame_id == "map"
    assert len(ros.plans) > n_plans  # ~plan was published for the goal
    plan = ros.plans[-1]
    assert plan.header.frame_id == "map"
    assert_collision_free(grid, [[p.pose.position.x, p.pose.position.y] for p in plan.poses])
    assert wait_for(lambda: ros.cmds and ros.cmds[-1].linear.x == 0.0 and ros.cmds[-1].angular.z == 0.0, 2.0)


def test_simple_goal_topic(ros):
    grid = open_map()
    _use_map(ros, grid)
    ros.place_robot(0.0, 0.5, 0.0)
    n = len(ros.results)
    ros.simple_pub.publish(ros.pose_stamped(1.5, 0.5, 0.0))
    assert wait_for(lambda: len(ros.results) > n, 60.0), "no result for the simple goal"
    assert ros.results[-1].status.status == ros.GoalStatus.SUCCEEDED, ros.results[-1].status.text


def test_unreachable_and_bad_goals_are_aborted(ros):
    grid = boxed_map()
    _use_map(ros, grid)
    ros.place_robot(0.0, 0.5, 0.0)
    c = ros.client()
    for goal, fragment in [(ros.goal(3.5, 1.0), "unreachable"),  # inside the closed box
                           (ros.goal(40.0, 0.5), "off the map"),
                           (ros.goal(1.0, 0.5, frame="base_link"), "frame 'base_link' is unknown"),
                           (ros.goal(float("nan"), 0.5), "not finite")]:
        c.send_goal(goal)
        assert c.wait_for_result(ros.rospy.Duration(20))
        assert c.get_state() == ros.GoalStatus.ABORTED, (goal.target_pose.pose.position, c.get_goal_status_text())
        assert fragment in c.get_goal_status_text()
    # and the node still drives to a good goal afterwards
    c.send_goal(ros.goal(1.0, 0.5))
    assert c.wait_for_result(ros.rospy.Duration(60))
    assert c.get_state() == ros.GoalStatus.SUCCEEDED, c.get_goal_status_text()


def test_cancel_and_a_new_goal_preempt(ros):
    grid = open_map()
    _use_map(ros, grid)
    ros.place_robot(0.0, 0.5, 0.0)
    c1 = ros.client()
    c1.send_goal(ros.goal(4.5, 0.5))
    assert wait_for(lambda: c1.get_state() == ros.GoalStatus.ACTIVE, 10.0)
    time.sleep(1.0)
    c1.cancel_goal()
    assert c1.wait_for_result(ros.rospy.Duration(10))
    assert c1.get_state() == ros.GoalStatus.PREEMPTED, c1.get_goal_status_text()
    assert wait_for(lambda: ros.cmds and ros.cmds[-1].linear.x == 0.0, 2.0)  # told to stop
    # a new goal preempts the running one
    c2 = ros.client()
    c1.send_goal(ros.goal(4.5, 0.5))
    assert wait_for(lambda: c1.get_state() == ros.GoalStatus.ACTIVE, 10.0)
    time.sleep(0.5)
    c2.send_goal(ros.goal(*ros.pose()[:2]))
    assert c1.wait_for_result(ros.rospy.Duration(10))
    assert c1.get_state() == ros.GoalStatus.PREEMPTED, c1.get_goal_status_text()
    assert c2.wait_for_result(ros.rospy.Duration(30))
    assert c2.get_state() == ros.GoalStatus.SUCCEEDED, c2.get_goal_status_text()


def test_map_update_during_a_run_replans(ros):
    grid = open_map()
    _use_map(ros, grid)
    ros.place_robot(0.0, 0.5, 0.0)
    c = ros.client()
    c.send_goal(ros.goal(3.5, 0.5))
    assert wait_for(lambda: c.get_state() == ros.GoalStatus.ACTIVE, 10.0)
    assert wait_for(lambda: ros.plans and ros.plans[-1].poses, 5.0)
    first = ros.plans[-1]
    assert max(p.pose.position.y for p in first.poses) < 1.0  # straight across the open map
    time.sleep(0.5)
    # counted after the pause: the node may re-plan on the open map meanwhile (a plan published then is
    # not the answer to the map update; one clean-clone run took such a plan for it)
    n_plans = len(ros.plans)
    walled = wall_map()
    ros.publish_map(walled)  # a wall appears between the robot and the goal
    assert wait_for(lambda: len(ros.plans) > n_plans, 5.0), "no new ~plan after the map update"
    new = ros.plans[n_plans]
    assert max(p.pose.position.y for p in new.poses) > 2.0  # round the new wall, through its gap
    assert_collision_free(walled, [[p.pose.position.x, p.pose.position.y] for p in new.poses])
    assert wait_for(lambda: ros.logged("re-planned on the new map"), 5.0)
    assert c.get_state() == ros.GoalStatus.ACTIVE  # still driving, now on the new plan
    c.cancel_goal()
    assert c.wait_for_result(ros.rospy.Duration(10))
    assert c.get_state() == ros.GoalStatus.PREEMPTED, c.get_goal_status_text()


def test_malformed_map_and_odometry_are_logged_and_the_node_keeps_serving(ros):
    grid = wall_map()
    _use_map(ros, grid)
    bad = to_msg(open_map(), ros.OccupancyGrid(), frame_id="map")
    bad.data = bad.data[:-7]
    ros.map_pub.publish(bad)
    assert wait_for(lambda: ros.logged("malformed OccupancyGrid"), 10.0), "the bad map was not logged"
    msg = ros.logged("malformed OccupancyGrid")[-1]
    assert "2393 values but width x height = 60 x 40 = 2400" in msg
    bad.info.resolution = float("nan")
    bad.data = list(bad.data) + [0] * 7
    ros.map_pub.publish(bad)
    assert wait_for(lambda: ros.logged("resolution"), 10.0)
    # a poisoned odometry message
    pub = ros.rospy.Publisher("/odom", ros.Odometry, queue_size=1)
    odom = ros.Odometry()
    odom.header.frame_id = "map"
    odom.pose.pose.position.x = float("nan")
    odom.pose.pose.orientation.w = 1.0
    assert wait_for(lambda: pub.get_num_connections() > 0, 5.0)
    for _ in range(3):
        pub.publish(odom)
        time.sleep(0.1)
    assert wait_for(lambda: ros.logged("non-finite pose"), 10.0)
    pub.unregister()
    # still serving, on the last good map
    resp = ros.make_plan(ros.plan_request((0.0, 0.5), (3.5, 0.5)))
    pts = _plan_points(resp)
    assert len(pts) > 0 and max(pts[:, 1]) > 2.0
    assert ros.procs.procs[-1][1].poll() is None


def _scan_of_wall(ros, pose, wall_x, y0, y1, n=41, fov=1.2, range_max=8.0):
    """A LaserScan (base frame, laser at the robot's centre) of the world segment x = wall_x, y0..y1."""
    x, y, yaw = pose
    angles = -fov / 2 + fov / (n - 1) * np.arange(n)
    ranges = []
    for a in angles:
        c, s = math.cos(yaw + a), math.sin(yaw + a)
        r = (wall_x - x) / c if c > 1e-9 else math.inf
        ranges.append(r if 0 < r < range_max and y0 <= y + r * s <= y1 else math.inf)
    scan = ros.LaserScan()
    scan.header.frame_id = "base_link"
    scan.header.stamp = ros.rospy.Time.now()
    scan.angle_min, scan.angle_increment = float(angles[0]), float(angles[1] - angles[0])
    scan.range_min, scan.range_max = 0.05, range_max
    scan.ranges = ranges
    return scan


def test_laser_obstacles_on_the_path_trigger_a_replan(ros):
    grid = open_map()
    _use_map(ros, grid)
    ros.place_robot(0.0, 0.5, 0.0)
    c = ros.client()
    n_plans = len(ros.plans)
    c.send_goal(ros.goal(4.0, 0.5))
    assert wait_for(lambda: c.get_state() == ros.GoalStatus.ACTIVE and len(ros.plans) > n_plans, 10.0)
    n_plans = len(ros.plans)
    pub = ros.rospy.Publisher("/scan", ros.LaserScan, queue_size=1)
    assert wait_for(lambda: pub.get_num_connections() > 0, 5.0)

    def scan_until_replanned():  # a laser at 10 Hz seeing a wall that is not on the map
        pub.publish(_scan_of_wall(ros, ros.pose(), 1.5, 0.0, 1.0))
        time.sleep(0.1)
        return len(ros.plans) > n_plans

    assert wait_for(scan_until_replanned, 10.0, 0.0), "no re-plan after an obstacle appeared on the path"
    new = np.array([[p.pose.position.x, p.pose.position.y] for p in ros.plans[-1].poses])
    wall = [(1.5, y) for y in np.linspace(0.05, 0.95, 10)]
    assert min(math.dist(p, q) for p in new for q in wall) > 0.1  # round the sensed wall
    pub.unregister()
    c.cancel_goal()
    assert c.wait_for_result(ros.rospy.Duration(10))
    assert c.get_state() == ros.GoalStatus.PREEMPTED


def test_a_stuck_robot_is_aborted_after_its_recoveries(ros):
    """Last in the module: it stops the simulated base and publishes a robot that never moves."""
    grid = open_map()
    _use_map(ros, grid)
    ros.place_robot(0.0, 0.5, 0.0)
    base = next(p for name, p in ros.procs.procs if name == "simbase")
    os.kill(base.pid, signal.SIGTERM)
    base.wait(timeout=10)
    pub = ros.rospy.Publisher("/odom", ros.Odometry, queue_size=1)
    stop = threading.Event()

    def stalled_base():  # the wheels spin, the robot does not move
        odom = ros.Odometry()
        odom.header.frame_id = "map"
        odom.pose.pose.position.x, odom.pose.pose.position.y = 0.0, 0.5
        odom.pose.pose.orientation.w = 1.0
        while not stop.is_set():
            odom.header.stamp = ros.rospy.Time.now()
            pub.publish(odom)
            time.sleep(0.05)

    thread = threading.Thread(target=stalled_base, daemon=True)
    thread.start()
    try:
        # the node must hear the stalled base before the goal: until the new publisher is connected its
        # last pose is the killed base's, older than odom_timeout on a loaded machine, and the goal would be
        # refused for that instead ("no recent robot pose")
        deadline = time.monotonic() + 20.0
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)
        c = ros.client()
        c.send_goal(ros.goal(3.5, 0.5))
        assert c.wait_for_result(ros.rospy.Duration(120)), "no result for a robot that cannot move"
        assert c.get_state() == ros.GoalStatus.ABORTED, c.get_goal_status_text()
        assert "stuck" in c.get_goal_status_text()
    finally:
        stop.set()
        thread.join(timeout=5)
        pub.unregister()
