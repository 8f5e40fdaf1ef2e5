#!/usr/bin/python3
"""rostest: RViz with rviz/aquanav.rviz under Xvfb shows the recorded run (screenshot not blank).

The screenshot is kept at ~screenshot for a human look. "Not blank" is measured two ways: the
pixel variance of the render area, and the share of pixels that are neither the configured
background colour (20, 40, 60) nor the UI grey - obstacles, path, swept volumes and trail.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402

SCRIPT = r"""
rviz -d "$1" >"$3/rviz.log" 2>&1 &
pid=$!
# Wait for RViz to draw (software OpenGL on Xvfb is slow on a loaded machine).
sleep "$4"
xwd -root -silent > "$3/shot.xwd"
kill -INT $pid 2>/dev/null; sleep 1; kill -KILL $pid 2>/dev/null
convert "$3/shot.xwd" "$2"
"""


class RvizScreenshotTest(unittest.TestCase):
    def test_screenshot_not_blank(self):
        rospy.init_node("rviz_screenshot_test")
        config = rospy.get_param("~config")
        out = rospy.get_param("~screenshot", "/tmp/aquanav_rviz_screenshot.png")
        wait_s = str(rospy.get_param("~wait_s", 15))
        self.assertTrue(os.path.isfile(config), "no RViz config at %s" % config)
        for tool in ("xvfb-run", "rviz", "xwd", "convert"):
            self.assertIsNotNone(shutil.which(tool), "%s not installed" % tool)
        work = tempfile.mkdtemp(prefix="aquanav_rviz_")
        cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "bash", "-c", SCRIPT, "shot",
               config, out, work, wait_s]
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=100)
        log = open(os.path.join(work, "rviz.log")).read()[-2000:] if os.path.exists(
            os.path.join(work, "rviz.log")) else ""
        self.assertEqual(proc.returncode, 0, "xvfb/rviz failed: %s\n%s" % (proc.stdout[-2000:], log))
        self.assertTrue(os.path.isfile(out), "no screenshot written")
        img = mpimg.imread(out)[..., :3]
        if img.dtype != np.uint8:
            img = (img * 255).astype(np.uint8)
        h, w, _ = img.shape
        self.assertGreater(h * w, 0)
        # Render area: right of the Displays panel, below the tool bar.
        view = img[int(0.1 * h):int(0.95 * h), int(0.3 * w):int(0.98 * w)].astype(float)
        variance = float(view.var())
        background = np.array([20, 40, 60], dtype=float)
        far_from_bg = np.linalg.norm(view - background, axis=2) > 40
        share = float(far_from_bg.mean())
        rospy.loginfo("screenshot %s: %dx%d, variance %.1f, non-background share %.3f",
                      out, w, h, variance, share)
        self.assertGreater(variance, 50.0, "screenshot is (nearly) uniform")
        self.assertGreater(share, 0.01, "render area shows only the background")
        self.assertLess(share, 0.98, "render area shows no background: nothing rendered?")
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    rostest.rosrun("aquanav_ros", "rviz_screenshot", RvizScreenshotTest, sys.argv)
