"""RunMonitor: watches one closed-loop run and measures it (used by scripts/sim and rostests).

Ground truth comes from the simulator: ``ground_truth/odom`` (pose) and
``ground_truth/clearance`` (signed body-obstacle distance from the scene's CollisionWorld) and
``ground_truth/mover_clearance`` (the same against the scene's movers only; published only
when the scene has movers).
e_t (paper eq. 4) is the distance of the true position to the line between the previous and the
current waypoint of the plan being followed (the controller's ``controller/status`` names it).
"""
import math
import statistics
import threading
import time

import actionlib
import numpy as np
import rospy
from actionlib_msgs.msg import GoalStatus
from aquanav_msgs.msg import ControllerStatus, NavigateToAction, NavigateToGoal, PlanStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import Float64

# The controller reports the goal within WaypointController goal_tolerance_m (0.25 m) or
# d_reached_m (0.4 m); beyond this ground-truth distance a reported arrival is not believed [m].
REACHED_MAX_DISTANCE_M = 1.0
BAD_INPUT_PREFIXES = ("scene:", "start:", "goal:")
# The vehicle counts as moving (docs/cli.md, scripts/sim: replan_hz is "replans per simulated second
# while moving") while its true speed exceeds this [m/s] (cruise speed 0.4 m/s).
MOVING_SPEED_MPS = 0.05


def tracking_error(p, a, b):
    """Paper eq. 4: distance of p to the line through a and b [m]."""
    ab = b - a
    n = np.linalg.norm(ab)
    if n < 1e-9:
        return float(np.linalg.norm(p - a))
    return float(np.linalg.norm(np.cross(p - a, ab)) / n)


class RunMonitor:
    def __init__(self, namespace=""):
        ns = namespace.rstrip("/") + "/" if namespace else ""
        self._lock = threading.Lock()
        self.path = None  # Nx3 array of the plan being followed
        self.path_stamp = None
        self.plans = 0
        self.plan_ms = []
        self.map_ms = []
        self.map_cpu_ms = []  # map worker thread CPU time per update (map/update_cpu_ms) [ms]
        self.d_min = None
        self.min_clearance = math.inf
        self.min_clearance_time_s = None  # sim time of min_clearance [s]
        self.min_clearance_position_map = None  # ground-truth position at min_clearance [m]
        self.min_mover_clearance_m = math.inf  # against the scene's movers only [m]
        self.max_e = 0.0
        self.e_series = []  # (t, e_t)
        self.arrivals = []  # t of each waypoint arrival
        self.status = None
        self.position = None
        self.positions = []
        self.holds = []  # (t, hold) from the commands, for fault tests
        self.plan_reasons = []
        self.goal_sent_time = None
        self.moving = False  # true speed above MOVING_SPEED_MPS at the last odometry message
        self.moving_s = 0.0  # simulated time spent moving since the goal was sent [s]
        self.plans_moving = 0  # plans published while moving
        self._last_odom = None  # (t, position)
        self._subs = [
            rospy.Subscriber(ns + "ground_truth/odom", Odometry, self._on_odom, queue_size=50),
            rospy.Subscriber(ns + "ground_truth/clearance", Float64, self._on_clearance, queue_size=50),
            rospy.Subscriber(ns + "ground_truth/mover_clearance", Float64, self._on_mover_clearance,
                             queue_size=50),
            rospy.Subscriber(ns + "plan", Path, self._on_plan, queue_size=5),
            rospy.Subscriber(ns + "plan_status", PlanStatus, self._on_plan_status, queue_size=10),
            rospy.Subscriber(ns + "controller/status", ControllerStatus, self._on_status, queue_size=50),
            rospy.Subscriber(ns + "map/update_ms", Float64, self._on_map_ms, queue_size=10),
            rospy.Subscriber(ns + "map/update_cpu_ms", Float64, self._on_map_cpu_ms,
                             queue_size=10),
        ]
        self.client = actionlib.SimpleActionClient(ns + "navigate_to", NavigateToAction)

    # ------------------------------------------------------------------ callbacks
    def _on_odom(self, msg):
        p = msg.pose.pose.position
        pos = np.array([p.x, p.y, p.z])
        t = msg.header.stamp.to_sec()
        with self._lock:
            self.position = pos
            self.positions.append((t, pos))
            if self._last_odom is not None and t > self._last_odom[0]:
                dt = t - self._last_odom[0]
                self.moving = float(np.linalg.norm(pos - self._last_odom[1])) / dt > MOVING_SPEED_MPS
                if self.moving and self.goal_sent_time is not None and t > self.goal_sent_time:
                    self.moving_s += dt
            self._last_odom = (t, pos)
            st = self.status
            if (self.path is not None and st is not None and st.state == "following"
                    and st.path_stamp == self.path_stamp and 1 <= st.waypoint_index < len(self.path)):
                e = tracking_error(pos, self.path[st.waypoint_index - 1], self.path[st.waypoint_index])
                self.max_e = max(self.max_e, e)
                self.e_series.append((t, e))

    def _on_clearance(self, msg):
        with self._lock:
            if msg.data < self.min_clearance:
                self.min_clearance = msg.data
                self.min_clearance_time_s = rospy.get_time()
                self.min_clearance_position_map = self.position

    def _on_mover_clearance(self, msg):
        with self._lock:
            self.min_mover_clearance_m = min(self.min_mover_clearance_m, msg.data)

    def _on_plan(self, msg):
        with self._lock:
            if not msg.poses:
                self.path = None
                return
            self.path = np.array([[q.pose.position.x, q.pose.position.y, q.pose.position.z]
                                  for q in msg.poses])
            self.path_stamp = msg.header.stamp
            self.plans += 1
            if self.moving and self.goal_sent_time is not None:
                self.plans_moving += 1

    def _on_plan_status(self, msg):
        with self._lock:
            self.plan_ms.append(msg.time_ms)
            self.d_min = msg.d_min_m
            if not msg.success:
                self.plan_reasons.append(msg.reason)

    def _on_status(self, msg):
        with self._lock:
            self.status = msg
            if msg.waypoint_reached and msg.path_stamp == self.path_stamp:
                self.arrivals.append(msg.header.stamp.to_sec())

    def _on_map_ms(self, msg):
        with self._lock:
            self.map_ms.append(msg.data)

    def _on_map_cpu_ms(self, msg):
        with self._lock:
            self.map_cpu_ms.append(msg.data)

    # ------------------------------------------------------------------ driving a run
    def wait_for_pipeline(self, wall_timeout_s=60.0, need_vehicle=True, alive=None):
        """Waits for the simulated clock, the action server and (need_vehicle) ground truth.

        Every wait is in wall time (a sim-time timeout never expires while /clock is silent);
        alive() returning False (e.g. roslaunch exited) ends the wait at once. With
        need_vehicle=False a broken scene still gets its goal answered by the planner
        ("scene: ..." abort), which the runner reports as bad input.
        """
        deadline = time.time() + wall_timeout_s
        while time.time() < deadline and not rospy.is_shutdown():
            if alive is not None and not alive():
                return False
            if rospy.get_time() > 0 and self.client.wait_for_server(rospy.Duration(0.05)):
                with self._lock:
                    if self.position is not None or not need_vehicle:
                        return True
            time.sleep(0.05)
        return False

    def send_goal(self, xyz, quat=None, done_cb=None):
        goal = NavigateToGoal()
        goal.target = PoseStamped()
        goal.target.header.frame_id = "map"
        goal.target.header.stamp = rospy.Time.now()
        goal.target.pose.position.x, goal.target.pose.position.y, goal.target.pose.position.z = xyz
        if quat is None:
            goal.free_attitude = True
            goal.target.pose.orientation.w = 1.0
        else:
            o = goal.target.pose.orientation
            o.x, o.y, o.z, o.w = quat
        self.goal_xyz = np.array(xyz, dtype=float)
        self.goal_sent_time = rospy.get_time()
        self.client.send_goal(goal, done_cb=done_cb)

    def wait_for_result(self, timeout_sim_s, wall_timeout_s, alive=None):
        """Waits until the action finishes, the simulated timeout or the wall timeout.

        Returns the terminal GoalStatus, or "timeout", "wall_timeout", "pipeline died",
        "shutdown".
        """
        wall_deadline = time.time() + wall_timeout_s
        while not rospy.is_shutdown():
            if alive is not None and not alive():
                return "pipeline died"
            # DONE only once the result message arrived (get_state() alone can report the
            # terminal status from the status topic before the result is there).
            if self.client.simple_state == actionlib.SimpleGoalState.DONE:
                return self.client.get_state()
            if rospy.get_time() - self.goal_sent_time > timeout_sim_s:
                return "timeout"
            if time.time() > wall_deadline:
                return "wall_timeout"
            time.sleep(0.02)
        return "shutdown"

    def report(self, scene_name, mode, outcome):
        """Measurements as the JSON fields of scripts/sim (docs/cli.md, plus diagnostics)."""
        result = self.client.get_result() if outcome == GoalStatus.SUCCEEDED or isinstance(outcome, int) else None
        reason = ""
        if isinstance(outcome, str):
            reason = outcome
        elif result is not None and not result.success:
            reason = result.reason or self.client.get_goal_status_text()
        elif outcome != GoalStatus.SUCCEEDED:
            reason = self.client.get_goal_status_text()
        with self._lock:
            reached = outcome == GoalStatus.SUCCEEDED and result is not None and result.success
            now = rospy.get_time()
            sim_time = now - self.goal_sent_time
            if reached and self.status is not None:
                sim_time = self.status.header.stamp.to_sec() - self.goal_sent_time
            final_distance = (float(np.linalg.norm(self.position - self.goal_xyz))
                              if self.position is not None else None)
            # Ground truth has the last word: an action that succeeds with the body far from the
            # goal is a failure (an escape's end once ended the goal 14.5 m short of it).
            if reached and final_distance is not None and final_distance > REACHED_MAX_DISTANCE_M:
                reached = False
                reason = ("action succeeded but the vehicle is %.2f m from the goal (ground truth, "
                          "more than %.1f m)" % (final_distance, REACHED_MAX_DISTANCE_M))
            min_clear = self.min_clearance if math.isfinite(self.min_clearance) else None
            return {
                "scene": scene_name,
                "mode": mode,
                "reached": bool(reached),
                "collided": bool(min_clear is not None and min_clear < 0.0),
                "sim_time_s": round(sim_time, 3),
                "min_clearance_m": None if min_clear is None else round(min_clear, 4),
                # Extras: when the smallest clearance happened (sim time since the goal) and the
                # smallest clearance to the scene's movers (None without movers).
                "min_clearance_t_s": (None if self.min_clearance_time_s is None
                                      or self.goal_sent_time is None
                                      else round(self.min_clearance_time_s - self.goal_sent_time, 2)),
                # Where the body was (map frame, ground truth) at the smallest clearance.
                "min_clearance_position_m": (None if self.min_clearance_position_map is None else
                                             [round(float(c), 2)
                                              for c in self.min_clearance_position_map]),
                "min_mover_clearance_m": (round(self.min_mover_clearance_m, 4)
                                          if math.isfinite(self.min_mover_clearance_m) else None),
                "max_tracking_error_m": round(self.max_e, 4),
                "replans": self.plans,
                "replan_hz": (round(self.plans_moving / self.moving_s, 4)
                              if self.plans_moving and self.moving_s > 0.0 else 0.0),
                "plan_ms_median": round(statistics.median(self.plan_ms), 3) if self.plan_ms else None,
                "map_ms_median": round(statistics.median(self.map_ms), 3) if self.map_ms else None,
                # Online benchmark extras (scripts/bench_online): 90th percentiles, counts.
                "plan_ms_p90": round(float(np.percentile(self.plan_ms, 90)), 3) if self.plan_ms else None,
                "map_ms_p90": round(float(np.percentile(self.map_ms, 90)), 3) if self.map_ms else None,
                "map_updates": len(self.map_ms),
                "map_cpu_ms_median": (round(statistics.median(self.map_cpu_ms), 3)
                                      if self.map_cpu_ms else None),
                "map_cpu_ms_p90": (round(float(np.percentile(self.map_cpu_ms, 90)), 3)
                                   if self.map_cpu_ms else None),
                "moving_s": round(self.moving_s, 3),
                "d_min_m": self.d_min,
                "final_distance_m": None if final_distance is None else round(final_distance, 3),
                "waypoints_reached": len(self.arrivals),
                "reason": "" if reached else reason,
            }

    @staticmethod
    def is_bad_input(reason):
        return any(reason.startswith(p) for p in BAD_INPUT_PREFIXES)
