#!/usr/bin/python3
"""rostest node for online navigation (launch/sim.launch mode:=online): one case per ~case param.

reach       the scene's goal is reached with no ground-truth contact (static obstacles, floor and
            movers) and a true clearance of at least d_min - 0.15 m; with ~safe_stop_ok true, a
            safe stop counts too: the planner ended the goal with a "stopped: ..." reason (no
            observed-free way on, no plan for too long) after at least ~min_progress_m towards
            the goal, never a timeout. For the scenes whose campaign reach is below 100 %
            (scripts/campaign says how often, and why): a single run cannot show a reach rate,
            and the safety it can show is asserted either way. The map was built (snapshots,
            update times) and the planner replanned on it
            (at least ~min_replans plans); with ~expect_movers "yes" / "no" the planner's
            diagnostics show that it tracked a mover / none (MoverTracker); with
            ~expect_known_floor "yes" / "no" the map's diagnostics show hits on the scene's known
            floor used as free rays only / none
planner_lost  while swimming, the planner nodelet is unloaded from the manager (a planner that
            stops): within ~max_path_age_s the controller reports "stale_path" and holds (zero
            forward speed), and the vehicle stops instead of following its last plan
bad_clouds  while swimming, clouds full of NaNs, empty clouds, a 1-million-point cloud and clouds
            in a frame without a transform are injected on camera/points: only the map's counters
            (diagnostics) change, the map keeps integrating the camera's clouds, the 1M cloud is
            handled in bounded time, and the goal is still reached without contact
"""
import subprocess
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Float64

from aquanav_tools.monitor import RunMonitor
from aquanav_tools.scene_goal import read_query


def make_cloud(points, frame_id, stamp):
    """x, y, z float32 PointCloud2 of an (N, 3) array (NaN allowed)."""
    msg = PointCloud2()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.height = 1
    msg.width = len(points)
    msg.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, n in enumerate("xyz")]
    msg.is_bigendian = False
    msg.point_step = 12
    msg.row_step = 12 * len(points)
    msg.is_dense = False
    msg.data = np.asarray(points, dtype=np.float32).tobytes()
    return msg


class OnlineTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("online_test")
        cls.scene = read_query(rospy.get_param("~scene"))
        cls.case = rospy.get_param("~case", "reach")
        cls.timeout_sim_s = rospy.get_param("~timeout_sim_s", 200.0)
        cls.wall_timeout_s = rospy.get_param("~wall_timeout_s", 200.0)
        cls.min_replans = rospy.get_param("~min_replans", 3)
        cls.safe_stop_ok = bool(rospy.get_param("~safe_stop_ok", False))
        cls.min_progress_m = float(rospy.get_param("~min_progress_m", 5.0))
        # "yes": the planner must have tracked a mover (MoverTracker); "no": it must not have;
        # "": not checked.
        cls.expect_movers = str(rospy.get_param("~expect_movers", ""))
        cls.planner_stats = {}
        # "yes": the map used hits on the scene's known floor as free rays only; "no": none.
        cls.expect_known_floor = str(rospy.get_param("~expect_known_floor", ""))
        cls.monitor = RunMonitor()
        cls.map_stats = {}
        cls.map_updates = []  # (wall time, update_ms)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._on_diagnostics, queue_size=10)
        rospy.Subscriber("map/update_ms", Float64,
                         lambda m: cls.map_updates.append((time.time(), m.data)), queue_size=50)
        assert cls.monitor.wait_for_pipeline(60.0), "pipeline did not come up"

    @classmethod
    def _on_diagnostics(cls, msg):
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if "clouds integrated" in values:
                cls.map_stats = values
            if "online snapshots with movers" in values:
                cls.planner_stats = values

    def counter(self, key):
        return int(float(self.map_stats.get(key, "0")))

    def wait_counter(self, key, above, wall_s=15.0):
        deadline = time.time() + wall_s
        while time.time() < deadline and self.counter(key) <= above:
            time.sleep(0.05)
        return self.counter(key)

    def test_case(self):
        getattr(self, "case_" + self.case)()

    def check_run(self, r):
        rospy.loginfo("result: %s", r)
        if self.safe_stop_ok and not r["reached"]:
            self.assertTrue(r["reason"].startswith("stopped:"),
                            "goal neither reached nor stopped safely: %s" % r["reason"])
            self.assertIsNotNone(r["final_distance_m"], "no ground-truth position")
            start = np.asarray(self.scene["start"][0], dtype=float)
            goal = np.asarray(self.scene["goal"][0], dtype=float)
            progress = float(np.linalg.norm(goal - start)) - r["final_distance_m"]
            self.assertGreaterEqual(progress, self.min_progress_m,
                                    "stopped after only %.2f m towards the goal: %s" %
                                    (progress, r["reason"]))
            rospy.logwarn("safe stop %.2f m from the goal: %s", r["final_distance_m"], r["reason"])
        else:
            self.assertTrue(r["reached"], "goal not reached: %s" % r["reason"])
        self.assertFalse(r["collided"], "touched an obstacle: min clearance %s" % r["min_clearance_m"])
        # Safety: the true clearance keeps d_min less the controller's tracking allowance.
        self.assertGreaterEqual(r["min_clearance_m"], r["d_min_m"] - 0.15,
                                "true clearance %.3f m < d_min %.2f - 0.15 m at %s (t %s s)" %
                                (r["min_clearance_m"], r["d_min_m"], r["min_clearance_position_m"],
                                 r["min_clearance_t_s"]))
        self.assertGreaterEqual(r["replans"], self.min_replans, "the planner did not replan")
        self.assertIsNotNone(r["map_ms_median"], "no map update was reported")
        self.assertGreater(self.counter("clouds integrated"), 0)
        on_floor = self.counter("points on the known floor (free rays only)")
        if self.expect_known_floor == "yes":
            self.assertGreater(on_floor, 0, "the map inserted the known floor")
        elif self.expect_known_floor == "no":
            self.assertEqual(on_floor, 0, "the map used a known floor it should not have")

    def case_reach(self):
        self.monitor.send_goal(*self.scene["goal"])
        outcome = self.monitor.wait_for_result(self.timeout_sim_s, self.wall_timeout_s)
        r = self.monitor.report(self.scene["name"], "online", outcome)
        self.check_run(r)
        self.assertGreater(self.counter("polytopes"), 0, "the camera saw nothing")
        movers = int(float(self.planner_stats.get("online snapshots with movers", "-1")))
        if self.expect_movers == "yes":
            self.assertGreater(movers, 0, "the planner never tracked the mover")
            # Ground truth against the mover alone (the diver avoided, not only the pool).
            self.assertIsNotNone(r["min_mover_clearance_m"], "no ground truth for the mover")
            self.assertGreater(r["min_mover_clearance_m"], 0.0, "the mover touched the vehicle")
        elif self.expect_movers == "no":
            self.assertEqual(movers, 0, "the planner took a static obstacle for a mover")
            self.assertIsNone(r["min_mover_clearance_m"], "a mover clearance without movers")

    def case_planner_lost(self):
        m = self.monitor
        max_age_s = rospy.get_param("/controller/max_path_age_s", 0.0)
        self.assertGreater(max_age_s, 0.0, "max_path_age_s is not set for online mode")
        m.send_goal(*self.scene["goal"])
        # Swimming on replanned paths for a few simulated seconds.
        deadline = time.time() + 60
        while time.time() < deadline and not (m.moving and m.plans > 10):
            time.sleep(0.05)
        self.assertTrue(m.moving and m.plans > 10, "the vehicle never swam on replanned paths")
        # nodelet's own command line (its Python service types are not packaged everywhere).
        manager = rospy.get_param("~manager", "aquanav_manager")
        unload = subprocess.run(["rosrun", "nodelet", "nodelet", "unload", "/planner", manager],
                                capture_output=True, text=True, timeout=30)
        t_lost = rospy.get_time()
        self.assertEqual(unload.returncode, 0, "could not unload the planner: %s" % unload.stderr)
        plans_at_loss = m.plans
        # The controller notices within max_path_age_s (+ a control period and sim jitter).
        while rospy.get_time() - t_lost < max_age_s + 2.0 and not rospy.is_shutdown():
            st = m.status
            if st is not None and st.state == "stale_path":
                break
            time.sleep(0.01)
        t_stale = rospy.get_time()
        self.assertEqual(m.status.state, "stale_path", "the controller kept following")
        self.assertLess(t_stale - t_lost, max_age_s + 0.5)
        self.assertEqual(m.plans, plans_at_loss, "plans after the planner was unloaded")
        # It stops: after the speed lag (time constant ~1 s) it is nearly still.
        p0 = m.position.copy()
        t0 = rospy.get_time()
        while rospy.get_time() - t0 < 4.0 and not rospy.is_shutdown():
            time.sleep(0.02)
        p1 = m.position.copy()
        t1 = rospy.get_time()
        while rospy.get_time() - t1 < 2.0 and not rospy.is_shutdown():
            time.sleep(0.02)
        drift_m = float(np.linalg.norm(m.position - p1))
        rospy.loginfo("planner lost: stale_path after %.2f s, moved %.2f m in the first 4 s, "
                      "%.3f m in the next 2 s", t_stale - t_lost, float(np.linalg.norm(p1 - p0)),
                      drift_m)
        self.assertEqual(m.status.state, "stale_path")
        self.assertLess(drift_m, 0.05, "the vehicle is still moving while holding")
        self.assertFalse(m.min_clearance < 0.0, "touched an obstacle")

    def case_bad_clouds(self):
        m = self.monitor
        pub = rospy.Publisher("camera/points", PointCloud2, queue_size=5)
        m.send_goal(*self.scene["goal"])
        deadline = time.time() + 60
        while time.time() < deadline and self.counter("clouds integrated") < 3:
            time.sleep(0.05)
        self.assertGreaterEqual(self.counter("clouds integrated"), 3, "map never integrated a cloud")
        time.sleep(0.5)

        def inject(make, key, tries=20):
            before = self.counter(key)
            for _ in range(tries):
                pub.publish(make())
                if self.wait_counter(key, before, 1.0) > before:
                    return True
            return False

        now = rospy.Time.now
        nan = np.full((5000, 3), np.nan)
        self.assertTrue(inject(lambda: make_cloud(nan, "camera", now()), "clouds without a finite point"))
        self.assertTrue(inject(lambda: make_cloud(np.zeros((0, 3)), "camera", now()), "clouds empty"))
        self.assertTrue(inject(lambda: make_cloud(np.ones((100, 3)), "nowhere", now()),
                               "clouds without transform"))
        # 1M points, all beyond the map's range (z = 100 m along the optical axis, a narrow cone):
        # free-space rays at most, no obstacle.
        rng = np.random.default_rng(0)
        big = np.column_stack([rng.uniform(-5, 5, 1000000), rng.uniform(-5, 5, 1000000),
                               np.full(1000000, 100.0)])
        big_msg = make_cloud(big, "camera", now())
        before_capped = self.counter("points subsampled away")
        t_inject = time.time()
        for _ in range(20):
            big_msg.header.stamp = now()
            pub.publish(big_msg)
            if self.wait_counter("points subsampled away", before_capped, 1.5) > before_capped:
                break
        self.assertGreater(self.counter("points subsampled away"), before_capped,
                           "the 1M-point cloud was never processed")
        # Pipeline keeps going: camera clouds still integrated after all injections.
        integrated = self.counter("clouds integrated")
        self.assertGreater(self.wait_counter("clouds integrated", integrated, 20.0), integrated,
                           "the map stopped integrating clouds")
        worst = max((ms for t, ms in self.map_updates if t >= t_inject), default=0.0)
        rospy.loginfo("map counters: %s; worst update after the 1M cloud %.1f ms", self.map_stats, worst)
        self.assertLess(worst, 1000.0, "a map update took %.0f ms" % worst)
        outcome = m.wait_for_result(self.timeout_sim_s, self.wall_timeout_s)
        r = m.report(self.scene["name"], "online", outcome)
        self.check_run(r)


if __name__ == "__main__":
    rostest.rosrun("aquanav_ros", "online_test", OnlineTest, sys.argv)
