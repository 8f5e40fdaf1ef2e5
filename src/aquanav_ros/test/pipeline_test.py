#!/usr/bin/python3
"""rostest node for the closed-loop pipeline (launch/sim.launch): one test case per ~case param.

known_map        the scene's goal is reached, no ground-truth contact, max e_t < d_min (eq. 4)
odom_dropout     odometry stops for 2 s mid-run: the controller holds, the vehicle stops, then
                 it finishes the run
goal_in_obstacle a goal inside an obstacle: the action aborts with a reason naming the collision
preempt          a second goal sent while the first plan runs preempts it and is reached
estimator        the loop closed on the primitive estimator's odometry reaches the goal; the
                 estimate stays near ground truth and its covariance grows with distance
"""
import sys
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from aquanav_msgs.msg import Command, NavigateToAction, NavigateToGoal
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64

from aquanav_tools.monitor import RunMonitor
from aquanav_tools.scene_goal import read_query


class PipelineTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("pipeline_test")
        cls.scene = read_query(rospy.get_param("~scene"))
        cls.case = rospy.get_param("~case")
        cls.timeout_sim_s = rospy.get_param("~timeout_sim_s", 300.0)
        cls.monitor = RunMonitor()
        cls.commands = []
        rospy.Subscriber("command", Command, lambda m: cls.commands.append(
            (m.header.stamp.to_sec(), m.hold, m.forward_speed_mps)), queue_size=100)
        assert cls.monitor.wait_for_pipeline(60.0), "pipeline did not come up"

    def run_to_goal(self):
        self.monitor.send_goal(*self.scene["goal"])
        outcome = self.monitor.wait_for_result(self.timeout_sim_s, 170.0)
        return self.monitor.report(self.scene["name"], "known", outcome)

    def test_case(self):
        getattr(self, "case_" + self.case)()

    def case_known_map(self):
        r = self.run_to_goal()
        rospy.loginfo("result: %s", r)
        self.assertTrue(r["reached"], "goal not reached: %s" % r["reason"])
        self.assertFalse(r["collided"], "touched an obstacle: min clearance %s" % r["min_clearance_m"])
        self.assertIsNotNone(r["d_min_m"])
        self.assertLess(r["max_tracking_error_m"], r["d_min_m"])
        self.assertGreaterEqual(r["waypoints_reached"], 1)

    def case_odom_dropout(self):
        dropout = rospy.Publisher("sim/odom_dropout", Float64, queue_size=1, latch=True)
        m = self.monitor
        m.send_goal(*self.scene["goal"])
        start = np.array(self.scene["start"][0])
        # Wait until the vehicle swam 2 m, then stop odometry for 2 s.
        deadline = time.time() + 60
        while time.time() < deadline and (m.position is None or np.linalg.norm(m.position - start) < 2.0):
            time.sleep(0.02)
        self.assertLess(time.time(), deadline, "vehicle never moved 2 m")
        t0 = rospy.get_time()
        dropout.publish(Float64(2.0))
        outcome = m.wait_for_result(self.timeout_sim_s, 100.0)
        r = m.report(self.scene["name"], "known", outcome)
        rospy.loginfo("result: %s", r)
        self.assertTrue(r["reached"], "goal not reached after the dropout: %s" % r["reason"])
        self.assertFalse(r["collided"])
        # During the dropout (after stale_odom_s = 0.5 s): hold commands only.
        during = [c for c in self.commands if t0 + 0.8 <= c[0] <= t0 + 1.9]
        self.assertGreater(len(during), 5, "no commands during the dropout")
        self.assertTrue(all(c[1] for c in during), "controller did not hold on stale odometry")
        # The vehicle stopped: ground-truth speed near zero late in the dropout.
        late = [(t, p) for t, p in m.positions if t0 + 1.5 <= t <= t0 + 1.95]
        self.assertGreater(len(late), 2)
        drift = np.linalg.norm(late[-1][1] - late[0][1]) / max(late[-1][0] - late[0][0], 1e-3)
        self.assertLess(drift, 0.1, "vehicle kept moving (%.2f m/s) without odometry" % drift)
        # And moved again afterwards.
        after = [c for c in self.commands if c[0] > t0 + 2.5]
        self.assertTrue(any(not c[1] and c[2] > 0 for c in after), "controller never resumed")

    def case_goal_in_obstacle(self):
        m = self.monitor
        m.send_goal((4.0, 0.0, -2.0), None)  # centre of the pillar
        outcome = m.wait_for_result(60.0, 40.0)
        self.assertEqual(outcome, GoalStatus.ABORTED)
        result = m.client.get_result()
        rospy.loginfo("abort reason: %s", result.reason)
        self.assertFalse(result.success)
        self.assertIn("goal", result.reason)
        self.assertIn("collision", result.reason)
        self.assertIn("pillar", result.reason)

    def case_preempt(self):
        m = self.monitor
        states = []
        # The first goal through its own client: a SimpleActionClient forgets its previous goal
        # when it sends a new one, so the preemption would not be observable on one client.
        first = actionlib.SimpleActionClient("navigate_to", NavigateToAction)
        self.assertTrue(first.wait_for_server(rospy.Duration(10)))
        goal = NavigateToGoal()
        goal.target.header.frame_id = "map"
        goal.target.pose.position.x, goal.target.pose.position.y, goal.target.pose.position.z = \
            self.scene["goal"][0]
        goal.target.pose.orientation.w = 1.0
        goal.free_attitude = True
        first.send_goal(goal, done_cb=lambda s, r: states.append((s, r)))
        deadline = time.time() + 60
        while time.time() < deadline and m.plans < 1:
            time.sleep(0.02)
        self.assertGreaterEqual(m.plans, 1, "first goal never planned")
        time.sleep(1.0)
        second = (2.0, -2.0, -1.5)
        m.send_goal(second, None)
        outcome = m.wait_for_result(self.timeout_sim_s, 100.0)
        self.assertTrue(first.wait_for_result(rospy.Duration(5)))
        self.assertEqual(len(states), 1, "first goal did not finish")
        self.assertEqual(states[0][0], GoalStatus.PREEMPTED)
        self.assertIn("preempted", states[0][1].reason)
        r = m.report(self.scene["name"], "known", outcome)
        self.assertTrue(r["reached"], "second goal not reached: %s" % r["reason"])
        self.assertLess(np.linalg.norm(m.position - np.array(second)), 0.5)
        self.assertGreaterEqual(m.plans, 2)


    def case_estimator(self):
        estimates = []
        rospy.Subscriber("estimator/odom", Odometry, lambda m: estimates.append(m), queue_size=100)
        r = self.run_to_goal()
        rospy.loginfo("result: %s", r)
        self.assertTrue(r["reached"], "goal not reached on estimator odometry: %s" % r["reason"])
        self.assertFalse(r["collided"])
        self.assertGreater(len(estimates), 20, "no estimator/odom")
        self.assertEqual(estimates[-1].header.frame_id, "odom")
        first_var = estimates[0].pose.covariance[0] + estimates[0].pose.covariance[7]
        last_var = estimates[-1].pose.covariance[0] + estimates[-1].pose.covariance[7]
        self.assertGreater(last_var, first_var, "x/y covariance did not grow while dead reckoning")
        p = estimates[-1].pose.pose.position
        est = np.array([p.x, p.y, p.z])
        err = np.linalg.norm(est - self.monitor.position)
        rospy.loginfo("estimator error at the end: %.3f m, x/y variance %.4f -> %.4f m^2", err,
                      first_var, last_var)
        self.assertLess(err, 0.5, "dead reckoning drifted %.2f m from ground truth" % err)


if __name__ == "__main__":
    rostest.rosrun("aquanav_ros", "pipeline_test", PipelineTest, sys.argv)
