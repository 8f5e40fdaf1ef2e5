// Moving obstacles in the online map (mover_tracker.h): the front's velocity (with a trail),
// what is not a mover (reveal, pillars, jitter, large or fast objects), the sweep.
#include "aquanav_core/planning/mover_tracker.h"

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/mapping/free_space_map.h"
#include "aquanav_core/scene/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace aquanav {
namespace {

/// The 8 corners of the box [lo, hi].
ConvexPolytope box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& name) {
  ConvexPolytope p;
  p.name = name;
  for (int i = 0; i < 8; ++i) {
    p.vertices_map.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                                (i & 4) ? hi.z() : lo.z());
  }
  return p;
}

double maxCoordinate(const ConvexPolytope& p, int axis) {
  double m = -1e300;
  for (const auto& v : p.vertices_map) m = std::max(m, v[axis]);
  return m;
}

/// @p p through the origin (its minimum coordinates are minus the mirror's maxima).
ConvexPolytope mirrored(ConvexPolytope p) {
  for (auto& v : p.vertices_map) v = -v;
  return p;
}

/// The diver of pool_diver, as the map shows it: a 0.6 x 1.8 x 0.6 m box, centre (2, y, -2).
ConvexPolytope diver(double y_m) {
  return box({1.7, y_m - 0.9, -2.3}, {2.3, y_m + 0.9, -1.7}, "diver");
}

TEST(MoverTracker, TranslatingBodyIsAMoverWithItsVelocity) {
  MoverTracker tracker;
  for (int k = 0; k <= 10; ++k) {  // 5 Hz for 2 s at 0.3 m/s along +y
    const double t = 0.2 * k;
    tracker.update(t, {diver(-3.0 + 0.3 * t)});
  }
  ASSERT_EQ(tracker.objects().size(), 1u);
  const TrackedObject& o = tracker.objects()[0];
  EXPECT_TRUE(o.mover);
  EXPECT_NEAR(o.velocity_map_mps.x(), 0.0, 1e-6);
  EXPECT_NEAR(o.velocity_map_mps.y(), 0.3, 1e-6);
  EXPECT_NEAR(o.velocity_map_mps.z(), 0.0, 1e-6);
  EXPECT_NEAR(o.history_s, 2.0, 1e-9);
  EXPECT_EQ(tracker.moverCount(), 1u);
}

TEST(MoverTracker, PredictionSweepsTheMoverAlongItsMotionOverTheHorizon) {
  MoverTrackerConfig config;
  config.horizon_s = 2.0;
  MoverTracker tracker(config);
  std::vector<ConvexPolytope> last;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.2 * k;
    last = {diver(-3.0 + 0.3 * t)};
    tracker.update(t, last);
  }
  const auto predicted = tracker.predict(last);
  ASSERT_EQ(predicted.size(), 1u);
  EXPECT_EQ(predicted[0].name, "diver");
  // The leading end moves 0.3 m/s x 2 s = 0.6 m ahead; the trailing end stays.
  EXPECT_NEAR(maxCoordinate(predicted[0], 1), maxCoordinate(last[0], 1) + 0.6, 1e-6);
  EXPECT_NEAR(maxCoordinate(predicted[0], 0), maxCoordinate(last[0], 0), 1e-9);
  // Half the horizon: half the sweep.
  EXPECT_NEAR(maxCoordinate(tracker.predict(last, 0.5)[0], 1), maxCoordinate(last[0], 1) + 0.3,
              1e-6);

  // In a collision world, a body parked 0.4 m ahead of the leading end is clear of the diver as
  // seen and inside the predicted volume.
  Scene scene;
  scene.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-10, -10, -5), Eigen::Vector3d(10, 10, 0));
  CollisionWorld seen(scene), ahead(scene);
  seen.addPolytopes(last);
  ahead.addPolytopes(predicted);
  Eigen::Isometry3d T_map_body = Eigen::Isometry3d::Identity();
  T_map_body.translation() = Eigen::Vector3d(2.0, maxCoordinate(last[0], 1) + 0.4 + 0.225, -2.0);
  EXPECT_GT(seen.bodyDistance(T_map_body).distance_m, 0.3);
  EXPECT_LE(ahead.bodyDistance(T_map_body).distance_m, 0.0);
}

TEST(MoverTracker, MaxSweepCapsThePrediction) {
  MoverTrackerConfig config;
  config.horizon_s = 10.0;
  config.max_sweep_m = 0.5;
  MoverTracker tracker(config);
  std::vector<ConvexPolytope> last;
  for (int k = 0; k <= 10; ++k) {
    last = {diver(0.3 * 0.2 * k)};
    tracker.update(0.2 * k, last);
  }
  // Seen moving at the last snapshot: nothing unseen to add to the capped sweep.
  EXPECT_NEAR(maxCoordinate(tracker.predict(last)[0], 1), maxCoordinate(last[0], 1) + 0.5, 1e-6);
}

TEST(MoverTracker, BodyWithATrailIsAMoverAtItsFrontsSpeed) {
  // What the map shows of the diver: the front advances at 0.3 m/s, the trail stays.
  MoverTracker tracker;
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    tracker.update(t, {box({1.7, -4.0, -2.3}, {2.3, -2.2 + 0.3 * t, -1.7}, "diver_and_trail")});
  }
  ASSERT_EQ(tracker.objects().size(), 1u);
  EXPECT_TRUE(tracker.objects()[0].mover);
  EXPECT_NEAR(tracker.objects()[0].velocity_map_mps.y(), 0.3, 1e-6);
  // The same swimming towards -y.
  MoverTracker back;
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    back.update(t, {box({1.7, 2.2 - 0.3 * t, -2.3}, {2.3, 4.0, -1.7}, "diver_and_trail")});
  }
  EXPECT_TRUE(back.objects()[0].mover);
  EXPECT_NEAR(back.objects()[0].velocity_map_mps.y(), -0.3, 1e-6);
}

TEST(MoverTracker, AMoverWhoseFrontStallsKeepsItsVelocityForHoldS) {
  // The diver's front advances for 2 s, then the map shows no change for a while (deferred
  // blocks, the front out of view): it stays a mover with its last velocity for hold_s (4 s).
  MoverTrackerConfig four;
  four.hold_s = 4.0;
  four.unseen_spread = 0.0;  // the growth out of view: AHeldMoverIsExtrapolated...
  MoverTracker tracker(four);
  double t = 0.0;
  for (int k = 0; k <= 10; ++k, t = 0.2 * k) tracker.update(t, {diver(-3.0 + 0.3 * t)});
  ASSERT_TRUE(tracker.objects()[0].mover);
  const auto stalled = diver(-3.0 + 0.3 * 2.0);
  for (double s = 2.2; s <= 3.8 + 1e-9; s += 0.2) {
    tracker.update(s, {stalled});
    EXPECT_TRUE(tracker.objects()[0].mover) << "t " << s;
    EXPECT_NEAR(tracker.objects()[0].velocity_map_mps.y(), 0.3, 1e-6) << "t " << s;
  }
  // Held for 1.8 s: the prediction starts where the diver would be by now.
  EXPECT_NEAR(tracker.objects()[0].stalled_s, 1.8, 1e-6);
  EXPECT_NEAR(maxCoordinate(tracker.predict({stalled}, 0.5)[0], 1),
              maxCoordinate(stalled, 1) + 0.3 * (1.8 + 1.5), 1e-6);
  // No snapshot for 1 more second (a map that does not change publishes none): predicted at
  // now_s, the sweep starts where the diver would be by then.
  EXPECT_NEAR(maxCoordinate(tracker.predict({stalled}, 0.5, 4.8)[0], 1),
              maxCoordinate(stalled, 1) + 0.3 * (2.8 + 1.5), 1e-6);
  // The hold counts from the last time the front was seen moving at all: the window's slope
  // (1.2 s) still shows the front moving at >= 0.1 m/s at 2.6 s, so it ends at 6.6 s - judged
  // at snapshots only: with none since 3.8 s the mover is still swept at 7 and 8 s (at most
  // hold_s of travel, then the horizon), and the re-prediction goes on.
  EXPECT_NEAR(tracker.objects()[0].unseen_s, 3.8 - 2.6, 1e-6);
  EXPECT_NEAR(maxCoordinate(tracker.predict({stalled}, 1.0, 6.0)[0], 1),
              maxCoordinate(stalled, 1) + 0.3 * (1.8 + 2.2 + 3.0), 1e-6);
  EXPECT_NEAR(maxCoordinate(tracker.predict({stalled}, 1.0, 8.0)[0], 1),
              maxCoordinate(stalled, 1) + 0.3 * (four.hold_s + 3.0 + (2.6 - 2.0)), 1e-6);
  EXPECT_EQ(tracker.sweptMoverCount(), 1u);
  EXPECT_EQ(tracker.moverCount(), 1u);
  // Snapshots still showing it stalled: expired by the first one after 6.6 s.
  for (double s = 4.0; s <= 6.4 + 1e-9; s += 0.2) tracker.update(s, {stalled});
  EXPECT_TRUE(tracker.objects()[0].mover);
  tracker.update(6.8, {stalled});
  EXPECT_FALSE(tracker.objects()[0].mover);  // more than hold_s since it last moved
  EXPECT_EQ(tracker.predict({stalled}, 1.0, 7.0)[0].vertices_map, stalled.vertices_map);
  EXPECT_EQ(tracker.sweptMoverCount(), 0u);
  // No hold at all with hold_s 0.
  MoverTrackerConfig config;
  config.hold_s = 0.0;
  MoverTracker strict(config);
  for (int k = 0; k <= 10; ++k) strict.update(0.2 * k, {diver(-3.0 + 0.06 * k)});
  ASSERT_TRUE(strict.objects()[0].mover);
  for (int k = 11; k <= 20; ++k) strict.update(0.2 * k, {stalled});
  EXPECT_FALSE(strict.objects()[0].mover);
}

TEST(MoverTracker, AHeldMoverIsExtrapolatedBeyondMaxSweepAndItsBandCanBeDropped) {
  // The diver seen for 2 s, then beside the vehicle out of view for 8 s with no snapshot (the
  // map does not change): by then it is 2.4 m on, beyond max_sweep_m (2.5 m) from where it
  // was seen once the 0.9 m horizon is added (measured in pool_diver: capped at 2.5 m from
  // where it was seen, the prediction no longer covered it and it swam into the vehicle).
  MoverTracker tracker;  // hold_s 15, horizon_s 3, max_sweep_m 2.5
  for (int k = 0; k <= 10; ++k) tracker.update(0.2 * k, {diver(-3.0 + 0.06 * k)});
  ASSERT_TRUE(tracker.objects()[0].mover);
  const auto seen = diver(-3.0 + 0.6);
  const double now_s = 2.0 + 8.0;
  // (peak_lag_s: 0, or one snapshot where rounding made the same speed look slower)
  const double peak_lag_s = tracker.objects()[0].stalled_s - tracker.objects()[0].unseen_s;
  ASSERT_LE(peak_lag_s, 0.2 + 1e-9);
  // Out of view it may drift off its line: grown on every side by unseen_spread (0.1) of the
  // 2.4 m travelled unseen.
  const double margin_m = 0.1 * 0.3 * 8.0;
  const auto band = tracker.predict({seen}, 1.0, now_s)[0];
  EXPECT_NEAR(maxCoordinate(band, 1),
              maxCoordinate(seen, 1) + 0.3 * (8.0 + 3.0 + peak_lag_s) + margin_m, 1e-6);
  EXPECT_NEAR(-maxCoordinate(mirrored(band), 1), -3.0 + 0.6 - 0.9 - margin_m, 1e-6);
  EXPECT_NEAR(maxCoordinate(band, 0), maxCoordinate(seen, 0) + margin_m, 1e-6);
  EXPECT_NEAR(maxCoordinate(band, 2), maxCoordinate(seen, 2) + margin_m, 1e-6);
  // kAhead: from where it would be by now (8 s at 0.3 m/s on) to the end of the horizon.
  const auto ahead_list = tracker.predict({seen}, 1.0, now_s, MoverVolume::kAhead);
  ASSERT_EQ(ahead_list.size(), 2u);  // the volume ahead, then the mover as seen
  const auto& ahead = ahead_list[0];
  EXPECT_NEAR(-maxCoordinate(mirrored(ahead), 1), -3.0 + 0.6 - 0.9 + 0.3 * 8.0 - margin_m, 1e-6);
  EXPECT_EQ(ahead_list[1].vertices_map, seen.vertices_map);
  EXPECT_EQ(ahead_list[1].name, "diver (as seen)");
  EXPECT_NEAR(maxCoordinate(ahead, 1), maxCoordinate(band, 1), 1e-6);
  // The travel is at most hold_s of it, however long no snapshot comes, and the growth at most
  // max_unseen_margin_m (0.5 m).
  EXPECT_NEAR(maxCoordinate(tracker.predict({seen}, 1.0, 2.0 + 60.0)[0], 1),
              maxCoordinate(seen, 1) + 0.3 * (tracker.config().hold_s + 3.0 + peak_lag_s) + 0.5,
              1e-6);
  // Seen again 2.7 m on after the gap (beyond max_sweep_m): the front continues the track and
  // is a mover at once.
  tracker.update(now_s - 1.0, {diver(-3.0 + 0.6 + 2.7)});
  EXPECT_TRUE(tracker.objects()[0].mover);
  EXPECT_EQ(tracker.objects()[0].track_id, 1u);
}

TEST(MoverTracker, AFasterRevealInAnotherDirectionIsNotHeldAgainstTheSwimmingFront) {
  // The camera reveals the diver's body backwards (-y) at 0.5 m/s for 1.2 s; then the reveal is
  // complete and the front swims on at 0.3 m/s along +y (the back stays: its trail). The -y
  // velocity is faster, but it points elsewhere: the +y front replaces it at once (measured in
  // pool_diver: a reveal velocity held for 14 s swept the diver the wrong way; contact).
  MoverTracker tracker;  // peak_hold_s 2.5
  double front_y = -2.0, back_y = -3.0;
  bool was_backwards = false;
  for (int k = 0; k <= 25; ++k) {
    const double t = 0.2 * k;
    if (k > 0 && t <= 1.2 + 1e-9) back_y -= 0.5 * 0.2;
    if (t > 1.2 + 1e-9) front_y += 0.3 * 0.2;
    tracker.update(t, {box({1.7, back_y, -2.3}, {2.3, front_y, -1.7}, "revealed_diver")});
    const TrackedObject& o = tracker.objects()[0];
    if (o.mover && o.velocity_map_mps.y() < -0.4) was_backwards = true;
  }
  EXPECT_TRUE(was_backwards);  // the reveal itself looks like a mover (known, short-lived)
  const TrackedObject& o = tracker.objects()[0];
  ASSERT_TRUE(o.mover);
  EXPECT_NEAR(o.velocity_map_mps.y(), 0.3, 0.02);  // old rule: -0.5 held for hold_s (10 s)
  // A faster front in the same direction is held for peak_hold_s only.
  MoverTracker same;
  front_y = -2.0;
  for (int k = 0; k <= 35; ++k) {
    const double t = 0.2 * k;
    if (k > 0) front_y += (t <= 1.2 + 1e-9 ? 0.6 : 0.3) * 0.2;
    same.update(t, {box({1.7, -4.0, -2.3}, {2.3, front_y, -1.7}, "diver_and_trail")});
    if (t > 2.4 && t < 1.2 + 2.5 - 0.2) {
      EXPECT_GT(same.objects()[0].velocity_map_mps.y(), 0.5) << "t " << t;
    }
  }
  EXPECT_NEAR(same.objects()[0].velocity_map_mps.y(), 0.3, 0.02);
}

TEST(MoverTracker, AFrontSeenAgainAfterAGapKeepsTheHeldVelocityAgainstItsReveal) {
  // The diver swims at 0.3 m/s along +y for 3 s, then is out of view for 9 s (no snapshot);
  // its front is seen again 2.7 m on, revealed at first in odd directions (measured: (-0.40,
  // -1.06, 0.32) m/s, and 0.14 m/s): for peak_hold_s the track keeps 0.3 m/s along +y.
  MoverTracker tracker;
  for (int k = 0; k <= 15; ++k) tracker.update(0.2 * k, {diver(-3.0 + 0.06 * k)});
  ASSERT_TRUE(tracker.objects()[0].mover);
  const double y0 = -3.0 + 0.9 + 2.7;  // centre where it is seen again
  // Revealed backwards (-y, and up) and too fast for a body (1.7 m/s), then slowly.
  const double t0 = 3.0 + 9.0;
  const std::vector<double> back = {0.0, 0.34, 0.68, 0.80, 0.85, 0.90};
  for (std::size_t k = 0; k < back.size(); ++k) {
    const double t = t0 + 0.2 * k;
    tracker.update(t, {box({1.7, y0 + 0.9 - 0.2 - back[k], -2.3 + 0.2 - 0.04 * k},
                           {2.3, y0 + 0.9, -1.7}, "front_again")});
    const TrackedObject& o = tracker.objects()[0];
    EXPECT_EQ(o.track_id, 1u) << "t " << t;
    EXPECT_TRUE(o.mover) << "t " << t;
    EXPECT_NEAR(o.velocity_map_mps.y(), 0.3, 1e-6) << "t " << t;
    EXPECT_NEAR(o.velocity_map_mps.x(), 0.0, 1e-6) << "t " << t;
  }
  // Seen again after 9 s, its front revealed along +y at 0.14 m/s only: 0.3 m/s is kept for
  // peak_hold_s (2.5 s), then the new slope counts.
  MoverTracker slow;
  for (int k = 0; k <= 15; ++k) slow.update(0.2 * k, {diver(-3.0 + 0.06 * k)});
  double front_y = -3.0 + 0.9 + 0.9 + 2.7;
  for (int k = 0; k <= 20; ++k) {
    const double t = t0 + 0.2 * k;
    if (k > 0) front_y += 0.14 * 0.2;
    slow.update(t, {box({1.7, -4.0, -2.3}, {2.3, front_y, -1.7}, "front_and_trail")});
    const TrackedObject& o = slow.objects()[0];
    EXPECT_TRUE(o.mover) << "t " << t;
    if (t < t0 + 0.4 + 2.5 - 1e-9) {
      EXPECT_NEAR(o.velocity_map_mps.y(), 0.3, 1e-6) << "t " << t;
    }
  }
  EXPECT_NEAR(slow.objects()[0].velocity_map_mps.y(), 0.14, 1e-6);
}

TEST(MoverTracker, AFrontSeenAgainOnBeyondAGapRestartsTheHold) {
  // Out of view for 18.6 s (hold_s 20), then its front is seen again 5.6 m on, revealed
  // backwards for 2 s (a slope the tracker holds rather than trusts): the mover is still there,
  // so the hold restarts; counted from before the gap it would end 1.4 s after the front is
  // seen again (measured in pool_diver).
  MoverTracker tracker;
  for (int k = 0; k <= 15; ++k) tracker.update(0.2 * k, {diver(-3.0 + 0.06 * k)});
  ASSERT_TRUE(tracker.objects()[0].mover);
  const double t0 = 3.0 + 18.6, y_front = -3.0 + 0.9 + 0.9 + 0.3 * 18.6;
  for (int k = 0; k <= 10; ++k) {
    const double t = t0 + 0.2 * k;
    tracker.update(t, {box({1.7, y_front - 0.2 - 0.1 * k, -2.3}, {2.3, y_front, -1.7}, "front")});
    EXPECT_TRUE(tracker.objects()[0].mover) << "t " << t;
    EXPECT_EQ(tracker.objects()[0].track_id, 1u) << "t " << t;
    EXPECT_NEAR(tracker.objects()[0].velocity_map_mps.y(), 0.3, 1e-6) << "t " << t;
  }
}

TEST(MoverTracker, TheHoldCountsFromTheLastMotionNotFromThePeak) {
  // 0.5 m/s for 1.2 s (the peak), then 0.3 m/s until t = 4 s, then stalled: held until
  // 4 + hold_s = 8 s with the peak velocity, not until 1.2 + 4 s.
  MoverTrackerConfig four;
  four.hold_s = 4.0;
  four.peak_hold_s = 4.0;
  MoverTracker tracker(four);
  double front_y = -2.0;
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.2 * k;
    if (k > 0) front_y += (t <= 1.2 + 1e-9 ? 0.5 : 0.3) * 0.2;
    tracker.update(t, {box({1.7, -4.0, -2.3}, {2.3, front_y, -1.7}, "diver_and_trail")});
  }
  ASSERT_TRUE(tracker.objects()[0].mover);
  for (double t = 4.2; t <= 7.8 + 1e-9; t += 0.2) {
    tracker.update(t, {box({1.7, -4.0, -2.3}, {2.3, front_y, -1.7}, "diver_and_trail")});
    ASSERT_TRUE(tracker.objects()[0].mover) << "t " << t;
  }
  EXPECT_GT(tracker.objects()[0].velocity_map_mps.y(), 0.3);
  EXPECT_EQ(tracker.sweptMoverCount(), 1u);
  for (double t = 8.2; t <= 9.0 + 1e-9; t += 0.2) {
    tracker.update(t, {box({1.7, -4.0, -2.3}, {2.3, front_y, -1.7}, "diver_and_trail")});
  }
  EXPECT_FALSE(tracker.objects()[0].mover);
}

/// The object holding the snapshot's polytope @p polytope (a test failure if none does).
const TrackedObject& objectWith(const std::vector<TrackedObject>& objects, std::size_t polytope) {
  for (const auto& o : objects) {
    if (std::find(o.polytope_indices.begin(), o.polytope_indices.end(), polytope) !=
        o.polytope_indices.end()) {
      return o;
    }
  }
  ADD_FAILURE() << "no object holds polytope " << polytope;
  return objects.front();
}

/// 3 s of snapshots at 5 Hz of the diver with a trail from y = -8 m, its front advancing at
/// 0.3 m/s along +y from -2.2 m (a mover by the end).
void feedDiverWithATrail(MoverTracker& tracker) {
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    tracker.update(t, {box({1.7, -8.0, -2.3}, {2.3, -2.2 + 0.3 * t, -1.7}, "diver_and_trail")});
  }
}

TEST(MoverTracker, WhenAMoversTrailSplitsOffTheFrontKeepsTheTrack) {
  // The diver with a 6 m trail for 3 s (a mover), then the camera clears the middle of the
  // trail: the front (1.8 m, still advancing) and the old trail (4.4 m, the larger piece, which
  // overlap alone would match) are separate objects.
  MoverTracker tracker;
  feedDiverWithATrail(tracker);
  ASSERT_TRUE(tracker.objects()[0].mover);
  const unsigned long id = tracker.objects()[0].track_id;
  for (int k = 16; k <= 20; ++k) {
    const double t = 0.2 * k;
    const double front_y = -2.2 + 0.3 * t;
    const auto& objects = tracker.update(
        t, {box({1.7, -8.0, -2.3}, {2.3, -3.6, -1.7}, "trail"),
            box({1.7, front_y - 1.8, -2.3}, {2.3, front_y, -1.7}, "front")});
    ASSERT_EQ(objects.size(), 2u);
    const TrackedObject& trail = objectWith(objects, 0);
    const TrackedObject& front = objectWith(objects, 1);
    EXPECT_EQ(front.track_id, id) << "t " << t;
    EXPECT_TRUE(front.mover) << "t " << t;
    EXPECT_NEAR(front.velocity_map_mps.y(), 0.3, 1e-6) << "t " << t;
    EXPECT_NE(trail.track_id, id);
    EXPECT_FALSE(trail.mover);
  }
  // A static object overlapping the mover's gate but not its box (the pillar it passes) does not
  // take the track: the pillar 0.5 m ahead of the front, the diver split as before.
  MoverTracker passing;
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    passing.update(t, {box({1.7, -5.0, -2.3}, {2.3, -2.2 + 0.3 * t, -1.7}, "diver_and_trail"),
                       box({1.8, -1.2 + 0.5, -4.0}, {2.2, -1.2 + 0.9, 0.0}, "pillar")});
  }
  const auto& objects = passing.objects();
  ASSERT_EQ(objects.size(), 2u);
  for (const auto& o : objects) EXPECT_EQ(o.mover, o.polytope_indices[0] == 0);
}

TEST(MoverTracker, TheFrontSeenAgainAfterAGapInTheSnapshotsKeepsTheTrack) {
  // The diver (with its trail) is a mover; then no snapshot for 3 s (at the edge of the camera's
  // view), and the next one shows the old trail and, 0.9 m beyond its end, the front where the
  // diver has got to: the front keeps the track (and stays a mover), the trail does not.
  MoverTracker tracker;
  feedDiverWithATrail(tracker);
  ASSERT_TRUE(tracker.objects()[0].mover);
  const unsigned long id = tracker.objects()[0].track_id;
  const double t = 6.0, front_y = -2.2 + 0.3 * t;  // 0.4 m; the trail ended at -1.3 m
  const auto& objects = tracker.update(
      t, {box({1.7, -8.0, -2.3}, {2.3, -1.3, -1.7}, "trail"),
          box({1.7, front_y - 0.6, -2.3}, {2.3, front_y, -1.7}, "front")});
  ASSERT_EQ(objects.size(), 2u);
  const TrackedObject& front = objectWith(objects, 1);
  const TrackedObject& trail = objectWith(objects, 0);
  EXPECT_EQ(front.track_id, id);
  EXPECT_TRUE(front.mover);
  EXPECT_NEAR(front.velocity_map_mps.y(), 0.3, 1e-6);
  EXPECT_NE(trail.track_id, id);
}

TEST(MoverTracker, PillarRevealedVerticallyAndSmallObjectRevealedAreNotMovers) {
  MoverTracker pillar, small;
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    // A pillar seen higher and higher (0.4 m/s up) as the vehicle approaches.
    pillar.update(t, {box({-3.2, 0.2, -4.0}, {-2.8, 0.6, -3.0 + 0.4 * t}, "pillar")});
    // A 0.4 m box revealed over 1 s, then fully seen.
    small.update(t, {box({0.0, 0.0, -2.0}, {0.4, std::min(0.4, 0.05 + 0.4 * t), -1.6}, "box")});
  }
  EXPECT_FALSE(pillar.objects()[0].mover);
  EXPECT_FALSE(small.objects()[0].mover);
}

TEST(MoverTracker, SurfaceBeingRevealedIsNotAMover) {
  // A wall seen a little more every frame (the vehicle swims along it): the far edge grows at
  // 0.4 m/s, the near edge stays; the wall is 1.5 m tall (more than max_cross_section_m).
  MoverTracker tracker;
  std::vector<ConvexPolytope> last;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.2 * k;
    last = {box({3.0, -1.0, -3.0}, {3.2, -0.5 + 0.4 * t, -1.5}, "wall")};
    tracker.update(t, last);
  }
  ASSERT_EQ(tracker.objects().size(), 1u);
  EXPECT_GT(tracker.objects()[0].velocity_map_mps.y(), 0.15);  // the centre does move
  EXPECT_FALSE(tracker.objects()[0].mover);
  EXPECT_EQ(tracker.predict(last)[0].vertices_map, last[0].vertices_map);
}

/// Observed-free water: the box [lo, hi] (the rest unknown).
std::shared_ptr<const FreeSpaceSnapshot> freeWater(const Eigen::Vector3d& lo,
                                                   const Eigen::Vector3d& hi) {
  FreeSpaceMap map;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = 0.5 * (lo + hi);
  map.addBox(T, hi - lo);
  return map.snapshot();
}

TEST(MoverTracker, APipeRevealedAlongItsAxisIntoUnseenWaterIsNotAMover) {
  // A horizontal pipe across the route (0.6 m thick, cluttered_online's pipe_mid), seen further
  // along its axis every frame (0.3 m/s) while the vehicle turns along it: narrow across the
  // motion and horizontal, like a diver. The water in front of it (x < 10.6) was seen free; the
  // pipe's own volume, never. Without the free water it is taken for a mover.
  auto pipe = [](double t) {
    return box({10.7, -4.0, -4.3}, {11.3, -2.0 + 0.3 * t, -3.7}, "pipe");
  };
  const auto water = freeWater({6.0, -4.0, -6.0}, {10.6, 4.0, -2.0});
  MoverTracker with_water, boxes_only;
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    with_water.update(t, {pipe(t)}, water);
    boxes_only.update(t, {pipe(t)});
  }
  ASSERT_EQ(with_water.objects().size(), 1u);
  EXPECT_TRUE(boxes_only.objects()[0].mover);
  EXPECT_FALSE(with_water.objects()[0].mover);
  EXPECT_EQ(with_water.sweptMoverCount(), 0u);
}

TEST(MoverTracker, ABodySwimmingIntoWaterSeenFreeIsAMover) {
  // The diver with its trail, swimming along +y through water the camera had seen free.
  const auto water = freeWater({1.0, -5.0, -3.0}, {3.0, 3.0, -1.0});
  MoverTracker tracker;
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    tracker.update(t, {box({1.7, -4.0, -2.3}, {2.3, -2.2 + 0.3 * t, -1.7}, "diver_and_trail")},
                   water);
  }
  ASSERT_EQ(tracker.objects().size(), 1u);
  EXPECT_TRUE(tracker.objects()[0].mover);
  EXPECT_NEAR(tracker.objects()[0].velocity_map_mps.y(), 0.3, 1e-6);
  // The same front swimming into water never seen is not (yet) one.
  MoverTracker unseen;
  const auto behind = freeWater({1.0, -5.0, -3.0}, {3.0, -2.3, -1.0});
  for (int k = 0; k <= 15; ++k) {
    const double t = 0.2 * k;
    unseen.update(t, {box({1.7, -4.0, -2.3}, {2.3, -2.2 + 0.3 * t, -1.7}, "diver_and_trail")},
                  behind);
  }
  EXPECT_FALSE(unseen.objects()[0].mover);
}

TEST(MoverTracker, SurfaceBeingClearedIsNotAMover) {
  MoverTracker tracker;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.2 * k;
    tracker.update(t, {box({3.0, -1.0 + 0.4 * t, -3.0}, {3.2, 1.0, -1.5}, "cleared")});
  }
  EXPECT_FALSE(tracker.objects()[0].mover);
}

TEST(MoverTracker, JitterAndSlowCreepAreStatic) {
  MoverTracker tracker;
  for (int k = 0; k <= 20; ++k) {
    const double jitter_m = (k % 2 ? 0.03 : -0.03);
    tracker.update(0.2 * k, {diver(1.0 + jitter_m + 0.05 * 0.2 * k)});  // 0.05 m/s creep
  }
  EXPECT_FALSE(tracker.objects()[0].mover);
}

TEST(MoverTracker, LargeObjectsAndFastJumpsAreNotMovers) {
  MoverTracker tracker;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.2 * k;
    const double y = 0.3 * t;
    // A hull 3 m wide across its motion (more than max_cross_section_m) and a box jumping at
    // 2 m/s.
    tracker.update(t, {box({-6.5, y - 0.5, -3.0}, {-3.5, y + 0.5, -2.5}, "hull"),
                       box({5.0, 2.0 * t, -3.0}, {5.5, 2.0 * t + 0.5, -2.5}, "jump")});
  }
  ASSERT_EQ(tracker.objects().size(), 2u);
  EXPECT_EQ(tracker.moverCount(), 0u);
}

TEST(MoverTracker, NeedsHistoryBeforeCallingAMover) {
  MoverTrackerConfig config;
  config.min_history_s = 1.0;
  config.min_travel_m = 0.2;
  MoverTracker tracker(config);
  for (int k = 0; k <= 3; ++k) tracker.update(0.2 * k, {diver(0.3 * 0.2 * k)});  // 0.6 s
  EXPECT_FALSE(tracker.objects()[0].mover);
  for (int k = 4; k <= 6; ++k) tracker.update(0.2 * k, {diver(0.3 * 0.2 * k)});  // 1.2 s
  EXPECT_TRUE(tracker.objects()[0].mover);
}

TEST(MoverTracker, PolytopesOfOneBodyAcrossBlocksMoveTogetherAndStaticOnesStay) {
  // The diver split by a block boundary at y = 0 into two hulls, and a static pillar 5 m away.
  MoverTracker tracker;
  std::vector<ConvexPolytope> last;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.2 * k;
    const double y = -0.9 + 0.3 * t;
    last = {box({1.7, y - 0.9, -2.3}, {2.3, y, -1.7}, "diver_a"),
            box({-3.2, 0.2, -4.0}, {-2.8, 0.6, 0.0}, "pillar"),
            box({1.7, y, -2.3}, {2.3, y + 0.9, -1.7}, "diver_b")};
    tracker.update(t, last);
  }
  ASSERT_EQ(tracker.objects().size(), 2u);
  EXPECT_EQ(tracker.moverCount(), 1u);
  const auto predicted = tracker.predict(last);
  ASSERT_EQ(predicted.size(), 3u);
  EXPECT_EQ(predicted[1].vertices_map, last[1].vertices_map);  // the pillar is unchanged
  EXPECT_EQ(predicted[0].vertices_map.size(), 16u);           // both diver hulls swept
  EXPECT_EQ(predicted[2].vertices_map.size(), 16u);
  EXPECT_EQ(predicted[0].name, "diver_a");
}

TEST(MoverTracker, TimeGoingBackwardsRestartsTheTracks) {
  MoverTracker tracker;
  for (int k = 0; k <= 10; ++k) tracker.update(10.0 + 0.2 * k, {diver(0.3 * 0.2 * k)});
  ASSERT_TRUE(tracker.objects()[0].mover);
  tracker.update(0.0, {diver(0.0)});
  EXPECT_FALSE(tracker.objects()[0].mover);
  EXPECT_DOUBLE_EQ(tracker.objects()[0].history_s, 0.0);
}

TEST(MoverTracker, NonFiniteVerticesAndEmptySnapshotsAreHarmless) {
  MoverTracker tracker;
  ConvexPolytope bad;
  bad.name = "nan";
  bad.vertices_map = {Eigen::Vector3d(std::nan(""), 0, 0)};
  EXPECT_TRUE(tracker.update(0.0, {bad}).empty());
  EXPECT_TRUE(tracker.update(0.2, {}).empty());
  EXPECT_EQ(tracker.predict({bad}).size(), 1u);
}

TEST(MoverTracker, BadConfigIsRejectedNamingTheField) {
  const auto rejects = [](auto mutate, const std::string& field) {
    MoverTrackerConfig config;
    mutate(config);
    try {
      MoverTracker tracker(config);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  rejects([](MoverTrackerConfig& c) { c.window_s = 0.0; }, "window_s");
  rejects([](MoverTrackerConfig& c) { c.gate_m = -1.0; }, "gate_m");
  rejects([](MoverTrackerConfig& c) { c.max_speed_mps = 0.05; }, "max_speed_mps");
  rejects([](MoverTrackerConfig& c) { c.horizon_s = std::nan(""); }, "horizon_s");
  rejects([](MoverTrackerConfig& c) { c.max_cross_section_m = 0.0; }, "max_cross_section_m");
  rejects([](MoverTrackerConfig& c) { c.max_vertical_fraction = 2.0; }, "max_vertical_fraction");
  rejects([](MoverTrackerConfig& c) { c.min_travel_m = -0.1; }, "min_travel_m");
  rejects([](MoverTrackerConfig& c) { c.hold_s = -1.0; }, "hold_s");
  rejects([](MoverTrackerConfig& c) { c.min_free_front_fraction = 1.5; },
          "min_free_front_fraction");
  rejects([](MoverTrackerConfig& c) { c.min_free_front_fraction = std::nan(""); },
          "min_free_front_fraction");
}

}  // namespace
}  // namespace aquanav
