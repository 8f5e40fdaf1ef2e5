/**
 * @file test_collision_world.cpp
 * @brief CollisionWorld against analytic distances (box, sphere, cylinder, floor, mesh, polytope),
 * swept-hull distance against brute-force sampling of the moving body, witness / normal / t
 * consistency by finite differences, bodyClear vs bodyDistance, bodyDistances culling, and
 * checkQuery messages.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"

#include "test_builders.h"

namespace aquanav {
namespace {

// Builders and the body box of test_builders.h.
using namespace test;

Eigen::Matrix3d randomRotation(std::mt19937& rng, double max_angle = M_PI) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, max_angle);
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  return Eigen::AngleAxisd(u(rng), axis).toRotationMatrix();
}

Eigen::Vector3d randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

/// Points on the vertices and edges of a centred box, spacing <= step [m].
std::vector<Eigen::Vector3d> boxEdgeSamples(const Eigen::Vector3d& h, double step) {
  std::vector<Eigen::Vector3d> pts;
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    const int n = std::max(1, static_cast<int>(std::ceil(2.0 * h[axis] / step)));
    for (int sgn = 0; sgn < 4; ++sgn) {
      for (int i = 0; i <= n; ++i) {
        Eigen::Vector3d p;
        p[axis] = -h[axis] + 2.0 * h[axis] * i / n;
        p[a1] = (sgn & 1) ? h[a1] : -h[a1];
        p[a2] = (sgn & 2) ? h[a2] : -h[a2];
        pts.push_back(p);
      }
    }
  }
  return pts;
}

/// Penetration depth of two oriented boxes by the separating-axis theorem: the smallest overlap
/// over the 15 candidate axes (3 + 3 face normals, 9 edge cross products) is the exact depth;
/// returns <= 0 when some axis separates them.
double satPenetrationDepth(const Eigen::Isometry3d& Ta, const Eigen::Vector3d& ha,
                           const Eigen::Isometry3d& Tb, const Eigen::Vector3d& hb) {
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < 3; ++i) {
    axes.push_back(Ta.linear().col(i));
    axes.push_back(Tb.linear().col(i));
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d c = Ta.linear().col(i).cross(Tb.linear().col(j));
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  }
  const Eigen::Vector3d dc = Tb.translation() - Ta.translation();
  double depth = std::numeric_limits<double>::infinity();
  for (const auto& n : axes) {
    const double ra = (Ta.linear().transpose() * n).cwiseAbs().dot(ha);
    const double rb = (Tb.linear().transpose() * n).cwiseAbs().dot(hb);
    depth = std::min(depth, ra + rb - std::abs(n.dot(dc)));
  }
  return depth;
}

/// Minimum of a convex function on [lo, hi] by golden-section search.
template <class F>
double goldenMin(F f, double lo, double hi) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 80 && b - a > 1e-9; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  return std::min({fc, fd, f(lo), f(hi)});
}

// ================================================================== (a) analytic body distances

TEST(CollisionWorld, EmptyWorldIsInfinitelyFar) {
  CollisionWorld world(kBodySize_m);
  const DistanceResult r = world.bodyDistance(at({0, 0, -1}));
  EXPECT_EQ(r.obstacle_index, -1);
  EXPECT_TRUE(std::isinf(r.distance_m));
  EXPECT_TRUE(world.bodyClear(at({0, 0, -1}), 10.0));
  EXPECT_TRUE(world.bodyDistances(at({0, 0, -1}), 10.0).empty());
  EXPECT_TRUE(std::isinf(world.sweptDistance(at({0, 0, -1}), at({1, 0, -1})).distance_m));
}

TEST(CollisionWorld, NonFinitePosesAreReportedAsCollisionWithoutReachingFcl) {
  CollisionWorld world(kBodySize_m);
  world.addSphere(Eigen::Vector3d(1, 0, 0), 0.2, "s");
  Eigen::Isometry3d bad = at({0, 0, 0});
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(world.bodyDistance(bad).distance_m, -std::numeric_limits<double>::infinity());
  EXPECT_FALSE(world.bodyClear(bad, 0.0));
  EXPECT_FALSE(world.bodyClear(at({0, 0, 0}), std::numeric_limits<double>::quiet_NaN()));
  ASSERT_EQ(world.bodyDistances(bad, 1.0).size(), 1u);
  EXPECT_LT(world.sweptDistance(at({0, 0, 0}), bad).distance_m, 0.0);
  EXPECT_LT(world.sweptDistances(bad, at({0, 0, 0}), 1.0).front().distance_m, 0.0);
  EXPECT_THROW(world.addSphere(Eigen::Vector3d(0, 0, 0), -1.0, "neg"), std::invalid_argument);
  EXPECT_THROW(world.setMaxHullRotation(0.0), std::invalid_argument);
  Obstacle empty_mesh;
  empty_mesh.type = Obstacle::Type::Mesh;
  empty_mesh.name = "wreck";
  try {
    world.addObstacle(empty_mesh);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 'wreck'"), std::string::npos) << e.what();
  }
}

TEST(CollisionWorld, AxisAlignedBoxMatchesAnalyticGapsAndOverlap) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.2, 1.2), usize(0.2, 1.2);
  int separated = 0, penetrating = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d size(usize(rng), usize(rng), usize(rng));
    const Eigen::Vector3d c(u(rng), u(rng), u(rng));
    CollisionWorld world(kBodySize_m);
    world.addObstacle(box("b", size, c));
    // Per-axis gap (< 0: overlap).
    const Eigen::Vector3d gap = c.cwiseAbs() - 0.5 * size - kBodyHalf_m;
    double expected;
    if ((gap.array() > 0.0).any()) {
      expected = gap.cwiseMax(0.0).norm();
      ++separated;
    } else {
      expected = gap.maxCoeff();  // penetration depth = smallest overlap
      ++penetrating;
      if (expected < -0.3) continue;  // EPA on deep overlaps is not what we rely on
    }
    const DistanceResult r = world.bodyDistance(at(Eigen::Vector3d::Zero()));
    ASSERT_EQ(r.obstacle_index, 0);
    EXPECT_NEAR(r.distance_m, expected, 1e-4) << "centre " << c.transpose() << " size "
                                              << size.transpose();
    // Witnesses: on the body and on the obstacle surfaces, |p_body - p_obs| = |d|.
    EXPECT_NEAR(pointBoxSd(r.point_body_map, kBodyHalf_m), 0.0, 1e-4);
    EXPECT_NEAR(pointBoxSd(r.point_obstacle_map - c, 0.5 * size), 0.0, 1e-4);
    EXPECT_NEAR((r.point_body_map - r.point_obstacle_map).norm(), std::abs(r.distance_m), 1e-4);
    EXPECT_NEAR(r.normal_map.norm(), 1.0, 1e-9);
  }
  EXPECT_GT(separated, 100);
  EXPECT_GT(penetrating, 10);
}

TEST(CollisionWorld, RotatedBodyToSphereMatchesPointBoxDistance) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.05, 0.6);
  int n = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng));
    const double radius = ur(rng);
    const Eigen::Isometry3d T = at(Eigen::Vector3d(0.1, -0.2, -3.0), randomRotation(rng));
    const Eigen::Vector3d c_map = T.translation() + c;
    const double centre_distance = pointBoxSd(T.inverse() * c_map, kBodyHalf_m);
    if (centre_distance <= 0.0) continue;  // centre inside the body: not a shallow case
    CollisionWorld world(kBodySize_m);
    world.addSphere(c_map, radius, "s");
    const DistanceResult r = world.bodyDistance(T);
    EXPECT_NEAR(r.distance_m, centre_distance - radius, 2e-4);
    // The normal is the direction from the sphere centre to the body's closest point.
    if (std::abs(r.distance_m) > 1e-3) {
      const Eigen::Vector3d expected_n = (r.point_body_map - c_map).normalized();
      EXPECT_GT(r.normal_map.dot(expected_n), 0.999) << r.normal_map.transpose();
    }
    ++n;
  }
  EXPECT_GT(n, 150);
}

TEST(CollisionWorld, VerticalCylinderMatchesPlanarRectangleDistance) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.05, 0.5);
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d c(u(rng), u(rng));
    const double radius = ur(rng);
    // Long vertical cylinder: the body (level) is far from its caps, so the distance is the
    // planar distance from the axis to the body's rectangle minus the radius.
    const Eigen::Vector2d q = c.cwiseAbs() - kBodyHalf_m.head<2>();
    const double axis_distance = q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    if (axis_distance <= 0.0) continue;
    CollisionWorld world(kBodySize_m);
    world.addObstacle(cylinder("c", radius, 4.0, Eigen::Vector3d(c.x(), c.y(), -2.0)));
    const DistanceResult r = world.bodyDistance(at({0, 0, -2.0}));
    EXPECT_NEAR(r.distance_m, axis_distance - radius, 5e-4) << c.transpose() << " r " << radius;
    ++n;
  }
  EXPECT_GT(n, 100);
}

TEST(CollisionWorld, FloorIsExactLowestCornerHeight) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> uz(-4.2, -3.0);
  CollisionWorld world(kBodySize_m);
  world.setFloor(-4.0);
  ASSERT_EQ(world.numObstacles(), 1);
  EXPECT_EQ(world.obstacleName(0), "floor");
  for (int i = 0; i < 100; ++i) {
    const Eigen::Matrix3d R = randomRotation(rng);
    const Eigen::Isometry3d T = at(Eigen::Vector3d(1.0, 2.0, uz(rng)), R);
    const double lowest = T.translation().z() - (R.row(2).cwiseAbs().dot(kBodyHalf_m));
    const DistanceResult r = world.bodyDistance(T);
    EXPECT_NEAR(r.distance_m, lowest + 4.0, 1e-12);
    EXPECT_NEAR(r.normal_map.z(), 1.0, 1e-12);
    EXPECT_NEAR(r.point_obstacle_map.z(), -4.0, 1e-12);
  }
}

TEST(CollisionWorld, MeshAndPolytopeMatchEquivalentBox) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const double edge = 0.8;
  CollisionWorld box_world(kBodySize_m), mesh_world(kBodySize_m), poly_world(kBodySize_m);
  box_world.addObstacle(box("b", Eigen::Vector3d::Constant(edge), Eigen::Vector3d::Zero()));
  mesh_world.addObstacle(meshCube("m", edge, Eigen::Vector3d::Zero()));
  ConvexPolytope poly;
  poly.name = "hull";
  for (int i = 0; i < 8; ++i) {
    poly.vertices_map.emplace_back((i & 1) ? 0.4 : -0.4, (i & 2) ? 0.4 : -0.4,
                                   (i & 4) ? 0.4 : -0.4);
  }
  poly.vertices_map.emplace_back(0.1, 0.0, 0.2);  // interior point: must not matter
  poly_world.addPolytopes({poly});
  EXPECT_EQ(poly_world.obstacleName(0), "hull");
  int separated = 0, touching = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Isometry3d T = at(Eigen::Vector3d(u(rng), u(rng), u(rng)), randomRotation(rng));
    const double d_box = box_world.bodyDistance(T).distance_m;
    const double d_mesh = mesh_world.bodyDistance(T).distance_m;
    const double d_poly = poly_world.bodyDistance(T).distance_m;
    if (d_box > 1e-3) {
      EXPECT_NEAR(d_mesh, d_box, 1e-4);
      EXPECT_NEAR(d_poly, d_box, 1e-4);
      const Eigen::Vector3d n_box = box_world.bodyDistance(T).normal_map;
      EXPECT_GT(mesh_world.bodyDistance(T).normal_map.dot(n_box), 0.99);
      EXPECT_GT(poly_world.bodyDistance(T).normal_map.dot(n_box), 0.99);
      // Swept hulls (fcl::Convex) against the mesh: same values and normals as against the box.
      const Eigen::Isometry3d T1 =
          at(T.translation() + Eigen::Vector3d(0.2, -0.1, 0.1), T.linear() * yawRotation(0.1));
      const DistanceResult s_box = box_world.sweptDistance(T, T1);
      const DistanceResult s_mesh = mesh_world.sweptDistance(T, T1);
      if (s_box.distance_m > 1e-3) {
        EXPECT_NEAR(s_mesh.distance_m, s_box.distance_m, 1e-4);
        EXPECT_GT(s_mesh.normal_map.dot(s_box.normal_map), 0.99);
      } else {
        EXPECT_LT(s_mesh.distance_m, 1e-3);
      }
      ++separated;
    } else if (d_box < -1e-3 && d_box > -0.3) {
      EXPECT_NEAR(d_poly, d_box, 1e-3);
      // Mesh: unsigned in FCL; must still be reported as penetration, never as clearance.
      // (A body entirely inside the closed mesh touches no triangle: not detectable.)
      bool body_inside_mesh = true;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner =
            T * Eigen::Vector3d((c & 1) ? kBodyHalf_m.x() : -kBodyHalf_m.x(),
                                (c & 2) ? kBodyHalf_m.y() : -kBodyHalf_m.y(),
                                (c & 4) ? kBodyHalf_m.z() : -kBodyHalf_m.z());
        body_inside_mesh = body_inside_mesh && (corner.cwiseAbs().array() < 0.4).all();
      }
      if (!body_inside_mesh) {
        EXPECT_LT(d_mesh, 0.0);
      }
      ++touching;
    }
  }
  EXPECT_GT(separated, 50);
  EXPECT_GT(touching, 10);
}

// Bad mesh input with a documented fallback (scene_io.h): flipped normals change nothing (FCL's
// mesh distance is unsigned), and an open mesh is the surface of its triangles.
TEST(CollisionWorld, FlippedMeshGivesTheSameDistancesAndAnOpenMeshIsASurface) {
  Obstacle flipped = meshCube("f", 0.8, Eigen::Vector3d::Zero());
  for (Eigen::Vector3i& t : flipped.mesh_triangles) std::swap(t[1], t[2]);
  Obstacle open = meshCube("o", 0.8, Eigen::Vector3d::Zero());
  open.mesh_triangles.resize(10);  // the +x face (last quad) removed
  CollisionWorld cube_world(kBodySize_m), flipped_world(kBodySize_m), open_world(kBodySize_m);
  cube_world.addObstacle(meshCube("m", 0.8, Eigen::Vector3d::Zero()));
  flipped_world.addObstacle(flipped);
  open_world.addObstacle(open);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Isometry3d T = at(Eigen::Vector3d(u(rng), u(rng), u(rng)), randomRotation(rng));
    const Eigen::Isometry3d T1 = at(Eigen::Vector3d(u(rng), u(rng), u(rng)), randomRotation(rng));
    // Separated: the same distance. In contact: both report penetration (the depth estimate
    // depends on which triangles FCL meets first, so its value may differ).
    const double pairs[2][2] = {
        {flipped_world.bodyDistance(T).distance_m, cube_world.bodyDistance(T).distance_m},
        {flipped_world.sweptDistance(T, T1).distance_m, cube_world.sweptDistance(T, T1).distance_m}};
    for (const auto& d : pairs) {
      if (d[1] > 1e-6) {
        EXPECT_NEAR(d[0], d[1], 1e-9);
      } else {
        EXPECT_LE(d[0], 1e-6);
      }
    }
  }
  // Open cube: the missing +x face lets a body swim in without touching (a surface, not a
  // solid), while the closed faces still block.
  const Eigen::Isometry3d outside = at(Eigen::Vector3d(3.0, 0, 0), Eigen::Matrix3d::Identity());
  const Eigen::Isometry3d inside = at(Eigen::Vector3d(0.05, 0, 0), Eigen::Matrix3d::Identity());
  EXPECT_GT(open_world.sweptDistance(outside, inside).distance_m, 0.0);
  EXPECT_LT(cube_world.sweptDistance(outside, inside).distance_m, 1e-3);
  const Eigen::Isometry3d below = at(Eigen::Vector3d(0, 0, -3.0), Eigen::Matrix3d::Identity());
  EXPECT_LT(open_world.sweptDistance(below, inside).distance_m, 1e-3);
}

// Radius queries (the optimiser's sweptDistances, bodyDistances) start a mesh's BVH traversal
// with the radius as the best distance so far: what lies within the radius must come out exactly
// as without it (value and normal, as against the equivalent box), what lies beyond not at all.
TEST(CollisionWorld, MeshRadiusQueriesMatchTheBoxWithinTheRadiusAndOmitTheRest) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const double edge = 0.8, radius_m = 0.6;
  CollisionWorld box_world(kBodySize_m), mesh_world(kBodySize_m);
  box_world.addObstacle(box("b", Eigen::Vector3d::Constant(edge), Eigen::Vector3d::Zero()));
  mesh_world.addObstacle(meshCube("m", edge, Eigen::Vector3d::Zero()));
  int within = 0, beyond = 0, contact = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Isometry3d T = at(Eigen::Vector3d(u(rng), u(rng), u(rng)), randomRotation(rng));
    const Eigen::Isometry3d T1 =
        at(T.translation() + Eigen::Vector3d(0.3, -0.2, 0.1), T.linear() * yawRotation(0.15));
    const DistanceResult s_box = box_world.sweptDistance(T, T1);
    const std::vector<DistanceResult> s_mesh = mesh_world.sweptDistances(T, T1, radius_m);
    const std::vector<DistanceResult> b_mesh = mesh_world.bodyDistances(T, radius_m);
    const double d_box = box_world.bodyDistance(T).distance_m;
    if (s_box.distance_m > radius_m + 1e-3) {
      EXPECT_TRUE(s_mesh.empty()) << "swept hull " << s_box.distance_m << " m away";
      ++beyond;
    } else if (s_box.distance_m > 1e-3 && s_box.distance_m < radius_m - 1e-3) {
      ASSERT_EQ(s_mesh.size(), 1u);
      EXPECT_NEAR(s_mesh[0].distance_m, s_box.distance_m, 1e-4);
      EXPECT_GT(s_mesh[0].normal_map.dot(s_box.normal_map), 0.99);
      ++within;
    } else if (s_box.distance_m < -1e-3) {
      ASSERT_EQ(s_mesh.size(), 1u) << "a swept hull through the mesh's surface";
      EXPECT_LT(s_mesh[0].distance_m, 0.0);
      ++contact;
    }
    if (d_box > radius_m + 1e-3) {
      EXPECT_TRUE(b_mesh.empty());
    } else if (d_box > 1e-3 && d_box < radius_m - 1e-3) {
      ASSERT_EQ(b_mesh.size(), 1u);
      EXPECT_NEAR(b_mesh[0].distance_m, d_box, 1e-4);
    }
  }
  EXPECT_GT(within, 20);
  EXPECT_GT(beyond, 20);
  EXPECT_GT(contact, 5);
  // Radius 0: contacts only (the traversal still finds a touching triangle).
  const Eigen::Isometry3d T_touch = at(Eigen::Vector3d(0.55, 0.0, 0.0), Eigen::Matrix3d::Identity());
  ASSERT_LT(box_world.bodyDistance(T_touch).distance_m, 0.0);
  const std::vector<DistanceResult> touch = mesh_world.bodyDistances(T_touch, 0.0);
  ASSERT_EQ(touch.size(), 1u);
  EXPECT_LT(touch[0].distance_m, 0.0);
}

// The per-snapshot world and validator of online planning share the geometry of unchanged
// polytopes (collision_world.h ConvexCacheStats): built once per distinct vertex list while in use.
TEST(ConvexCache, SharesGeometryOfEqualPolytopesWhileAlive) {
  std::vector<ConvexPolytope> polytopes;
  for (int i = 0; i < 5; ++i) {
    ConvexPolytope p;
    // A box with an odd, test-specific offset so that no other test built the same vertices.
    const Eigen::Vector3d c(3.0 + 1.5 * i, 0.123456789, -2.0);
    for (int k = 0; k < 8; ++k) {
      p.vertices_map.push_back(c + Eigen::Vector3d((k & 1) ? 0.3 : -0.3, (k & 2) ? 0.2 : -0.2,
                                                   (k & 4) ? 0.4 : -0.4));
    }
    p.name = "box" + std::to_string(i);
    polytopes.push_back(p);
  }
  const ConvexCacheStats before = convexCacheStats();
  auto world = std::make_unique<CollisionWorld>();
  world->addPolytopes(polytopes);
  const ConvexCacheStats built = convexCacheStats();
  EXPECT_EQ(built.misses - before.misses, 5u);
  // The same polytopes again (a second world and the validator of the same snapshot): reused.
  CollisionWorld again;
  again.addPolytopes(polytopes);
  Scene scene;
  scene.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-20, -20, -20), Eigen::Vector3d(20, 20, 0));
  PathValidator validator(scene, PathValidatorConfig(), polytopes);
  const ConvexCacheStats reused = convexCacheStats();
  EXPECT_EQ(reused.misses, built.misses);
  EXPECT_EQ(reused.hits - built.hits, 10u);
  const Eigen::Isometry3d T = test::at(0, 0, -2);
  EXPECT_DOUBLE_EQ(again.bodyDistance(T).distance_m, world->bodyDistance(T).distance_m);
  EXPECT_NEAR(world->bodyDistance(T).distance_m, 3.0 - 0.3 - 0.325, 1e-6);
  // One vertex moved (a rebuilt block): only that one is built again, and it is right.
  std::vector<ConvexPolytope> changed = polytopes;
  changed[0].vertices_map[0].x() -= 0.5;  // corner (-0.3,-0.2,-0.4) pulled 0.5 m towards the body
  auto third = std::make_unique<CollisionWorld>();
  third->addPolytopes(changed);
  const ConvexCacheStats after = convexCacheStats();
  EXPECT_EQ(after.misses - reused.misses, 1u);
  EXPECT_LT(third->bodyDistance(T).distance_m, world->bodyDistance(T).distance_m - 0.1);
  // Held weakly: still there while `again` and the validator hold it, built afresh once the
  // only world holding it is gone.
  world.reset();
  CollisionWorld held;
  held.addPolytopes({polytopes[4]});
  EXPECT_EQ(convexCacheStats().hits - after.hits, 1u);
  auto only = std::make_unique<CollisionWorld>();
  only->addPolytopes({changed[0]});  // held by `third` too: a hit
  EXPECT_EQ(convexCacheStats().misses, after.misses);
  only.reset();
  third.reset();
  const ConvexCacheStats dropped = convexCacheStats();
  CollisionWorld rebuilt;
  rebuilt.addPolytopes({changed[0]});
  EXPECT_EQ(convexCacheStats().misses - dropped.misses, 1u);
}

TEST(CollisionWorld, MeshPenetrationIsNegativeWithOutwardNormal) {
  CollisionWorld world(kBodySize_m);
  world.addObstacle(meshCube("crate", 1.0, Eigen::Vector3d::Zero()));
  // Body front face 3 cm inside the crate's -x face (x = -0.5).
  const DistanceResult r = world.bodyDistance(at({-0.5 - kBodyHalf_m.x() + 0.03, 0.1, 0.05}));
  EXPECT_LE(r.distance_m, -0.01);
  EXPECT_GE(r.distance_m, -0.05);
  EXPECT_GT(r.normal_map.dot(-Eigen::Vector3d::UnitX()), 0.9) << r.normal_map.transpose();
  EXPECT_FALSE(world.bodyClear(at({-0.5 - kBodyHalf_m.x() + 0.03, 0.1, 0.05}), 0.0));
  // Separated by 5 cm: exact positive distance, normal -x.
  const DistanceResult s = world.bodyDistance(at({-0.5 - kBodyHalf_m.x() - 0.05, 0.1, 0.05}));
  EXPECT_NEAR(s.distance_m, 0.05, 1e-6);
  EXPECT_GT(s.normal_map.dot(-Eigen::Vector3d::UnitX()), 0.999);
}

TEST(CollisionWorld, ConstQueriesAreThreadSafe) {
  Scene scene;
  scene.floor_z = -2.0;
  scene.obstacles = {box("wall", {2.0, 0.2, 1.5}, {0, 1.0, 0}),
                     sphere("ball", 0.4, {1.2, -0.8, 0.3}),
                     cylinder("pillar", 0.15, 3.0, {-1.0, -0.5, 0}),
                     meshCube("crate", 0.6, {-1.2, 1.0, -0.8})};
  const CollisionWorld world(scene);
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 60; ++i) {
    poses.push_back(at(Eigen::Vector3d(u(rng), u(rng), u(rng)), randomRotation(rng, 0.5)));
  }
  auto run = [&](std::vector<double>* out) {
    for (size_t i = 0; i + 1 < poses.size(); ++i) {
      out->push_back(world.bodyDistance(poses[i]).distance_m);
      out->push_back(world.bodyClear(poses[i], 0.3) ? 1.0 : 0.0);
      out->push_back(world.sweptDistance(poses[i], poses[i + 1]).distance_m);
      out->push_back(static_cast<double>(world.sweptDistances(poses[i], poses[i + 1], 0.5).size()));
    }
  };
  std::vector<double> serial;
  run(&serial);
  std::vector<std::vector<double>> parallel(3);
  std::vector<std::thread> threads;
  for (auto& p : parallel) threads.emplace_back(run, &p);
  for (auto& t : threads) t.join();
  for (const auto& p : parallel) EXPECT_EQ(p, serial);
}

// ================================================================== (c) normals and witnesses

TEST(CollisionWorld, NormalIsDistanceGradientWrtBodyTranslation) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  CollisionWorld world(kBodySize_m);
  world.addObstacle(box("b", Eigen::Vector3d(0.6, 0.5, 0.7), Eigen::Vector3d::Zero(),
                        randomRotation(rng)));
  world.addObstacle(cylinder("c", 0.2, 1.0, Eigen::Vector3d(2.0, 0, 0), randomRotation(rng)));
  world.addSphere(Eigen::Vector3d(-2.0, 0, 0), 0.4, "s");
  const double h = 1e-5;
  int checked = 0, penetrating = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Isometry3d T =
        at(Eigen::Vector3d(3.0 * u(rng), u(rng), u(rng)), randomRotation(rng));
    const DistanceResult r = world.bodyDistance(T);
    if (r.distance_m < -0.1 || r.distance_m > 0.8) continue;
    Eigen::Vector3d grad;
    for (int k = 0; k < 3; ++k) {
      Eigen::Isometry3d Tp = T, Tm = T;
      Tp.translation()[k] += h;
      Tm.translation()[k] -= h;
      grad[k] = (world.bodyDistance(Tp).distance_m - world.bodyDistance(Tm).distance_m) / (2 * h);
    }
    if (std::abs(grad.norm() - 1.0) > 0.02) continue;  // non-smooth point (two features tie)
    EXPECT_GT(grad.normalized().dot(r.normal_map), 0.99)
        << "d " << r.distance_m << " grad " << grad.transpose() << " n "
        << r.normal_map.transpose();
    // Witness on the body in the body frame.
    EXPECT_LT((T * r.point_body_local - r.point_body_map).norm(), 1e-9);
    EXPECT_LT(pointBoxSd(r.point_body_local, kBodyHalf_m), 1e-4);
    ++checked;
    if (r.distance_m < 0.0) ++penetrating;
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(penetrating, 5);
}

// ================================================================== (d) bodyClear / bodyDistances

/// Floor at z = -1.5 plus a tilted wall, a ball, a pillar and a mesh crate within 2 m of the
/// origin (the wall's tilt drawn from rng).
Scene clearanceScene(std::mt19937& rng) {
  Scene scene;
  scene.floor_z = -1.5;
  scene.obstacles = {box("wall", {2.0, 0.2, 1.5}, {0, 1.0, 0}, randomRotation(rng, 0.3)),
                     sphere("ball", 0.4, {1.2, -0.8, 0.3}),
                     cylinder("pillar", 0.15, 3.0, {-1.0, -0.5, 0}),
                     meshCube("crate", 0.6, {-1.2, 1.0, -0.8})};
  return scene;
}

TEST(CollisionWorld, BodyClearAgreesWithBodyDistanceAndBodyDistancesCulls) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0), uc(0.0, 0.6);
  const Scene scene = clearanceScene(rng);
  CollisionWorld world(scene);
  ASSERT_EQ(world.numObstacles(), 5);
  std::vector<std::unique_ptr<CollisionWorld>> singles;
  for (const Obstacle& o : scene.obstacles) {
    singles.push_back(std::make_unique<CollisionWorld>(kBodySize_m));
    singles.back()->addObstacle(o);
  }
  singles.push_back(std::make_unique<CollisionWorld>(kBodySize_m));
  singles.back()->setFloor(-1.5);
  int clear = 0, blocked = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Isometry3d T =
        at(Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng)), randomRotation(rng));
    const double c = uc(rng);
    const double d = world.bodyDistance(T).distance_m;
    // The broadphase nearest query finds the true minimum over all obstacles.
    double d_min_single = std::numeric_limits<double>::infinity();
    for (const auto& single : singles) {
      d_min_single = std::min(d_min_single, single->bodyDistance(T).distance_m);
    }
    EXPECT_NEAR(d, d_min_single, 1e-9);
    const bool is_clear = world.bodyClear(T, c);
    if (std::abs(d - c) > 1e-9) {
      EXPECT_EQ(is_clear, d >= c) << "d " << d << " c " << c;
    }
    is_clear ? ++clear : ++blocked;
    // bodyDistances(T, c) = exactly the obstacles closer than c, with the same distances.
    const std::vector<DistanceResult> near = world.bodyDistances(T, c);
    std::vector<int> expected;
    for (size_t k = 0; k < singles.size(); ++k) {
      const double dk = singles[k]->bodyDistance(T).distance_m;
      if (dk < c) expected.push_back(static_cast<int>(k));
    }
    std::vector<int> got;
    for (const auto& r : near) {
      got.push_back(r.obstacle_index);
      EXPECT_NEAR(r.distance_m, singles[r.obstacle_index]->bodyDistance(T).distance_m, 1e-9);
    }
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected);
    for (size_t k = 1; k < near.size(); ++k) EXPECT_LE(near[k - 1].distance_m, near[k].distance_m);
  }
  EXPECT_GT(clear, 100);
  EXPECT_GT(blocked, 100);
}

TEST(CollisionWorld, GrownBodyClearLiesBetweenClearanceAndSqrt3TimesIt) {
  // grownBodyClear(T, c): the body box grown by c on every side touches nothing. Every point of
  // that box is within sqrt(3) c of the body, and it holds every point within c of it, so
  // d >= sqrt(3) c => grown clear => d >= c, with d the exact body distance.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0), uc(0.05, 0.6);
  const Scene scene = clearanceScene(rng);
  CollisionWorld world(scene);
  int grown_clear = 0, grown_blocked_but_clear = 0, blocked = 0;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Isometry3d T =
        at(Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng)), randomRotation(rng));
    const double c = uc(rng);
    const double d = world.bodyDistance(T).distance_m;
    const bool grown = world.grownBodyClear(T, c);
    if (grown) {
      EXPECT_GE(d, c - 1e-6) << "grown box clear although the body is " << d << " m < " << c;
      ++grown_clear;
    } else if (d > std::sqrt(3.0) * c + 1e-6) {
      ADD_FAILURE() << "grown box blocked although the body is " << d << " m > sqrt(3) x " << c;
    } else if (d >= c) {
      ++grown_blocked_but_clear;  // the box metric asks for more towards edges and corners
    } else {
      ++blocked;
    }
  }
  EXPECT_GT(grown_clear, 100);
  EXPECT_GT(grown_blocked_but_clear, 5);
  EXPECT_GT(blocked, 100);
  EXPECT_TRUE(world.grownBodyClear(at({0, 0, -100}), 0.0) == false);  // below the floor
  EXPECT_FALSE(world.grownBodyClear(at({0, 0, 0}), std::numeric_limits<double>::quiet_NaN()));
  Eigen::Isometry3d bad = at({0, 0, 0});
  bad.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(world.grownBodyClear(bad, 0.1));
}

// ============================================================ (b) swept distance vs brute force

enum class ObsKind { Sphere, Box, Cylinder };

/// Brute-force signed distance of the body swept from T0 to T1 (lerp/slerp) to one obstacle:
/// dense poses (coarse grid refined around the best three) x analytic distances:
/// - sphere: distance from the centre to the body box minus the radius (exact);
/// - long vertical cylinder, body away from the caps: distance from the axis to the body box
///   (golden section along the axis, convex) minus the radius (exact);
/// - box, separated: vertices and edges of both boxes (4 mm spacing) against the other's
///   analytic distance (a vertex or an edge pair realises the distance of two boxes);
///   overlapping: minus the separating-axis penetration depth (exact).
/// The swept signed distance is the minimum over the motion of the per-pose signed distance.
struct BruteForce {
  ObsKind kind;
  Eigen::Isometry3d T_map_obs;
  Eigen::Vector3d obs_half;  // box half extents
  double radius = 0.0;       // sphere / cylinder
  std::vector<Eigen::Vector3d> body_samples, obs_samples;
  bool deep = false;  // the sphere centre / cylinder axis entered the body: skip the case

  double atPose(const Eigen::Isometry3d& T) {
    const Eigen::Isometry3d T_body_map = T.inverse();
    switch (kind) {
      case ObsKind::Sphere: {
        const double dc = pointBoxSd(T_body_map * T_map_obs.translation(), kBodyHalf_m);
        if (dc <= 0.0) deep = true;
        return dc - radius;
      }
      case ObsKind::Cylinder: {
        const Eigen::Vector3d a = T_map_obs.translation();
        const Eigen::Vector3d e = T_map_obs.linear().col(2);
        const double da = goldenMin(
            [&](double s) { return pointBoxSd(T_body_map * (a + s * e), kBodyHalf_m); }, -1.5, 1.5);
        if (da <= 1e-6) deep = true;
        return da - radius;
      }
      case ObsKind::Box: {
        const double depth = satPenetrationDepth(T, kBodyHalf_m, T_map_obs, obs_half);
        if (depth > 0.0) return -depth;
        const Eigen::Isometry3d T_obs_body = T_map_obs.inverse() * T;
        const Eigen::Isometry3d T_body_obs = T_obs_body.inverse();
        double d = std::numeric_limits<double>::infinity();
        for (const auto& p : body_samples) d = std::min(d, pointBoxSd(T_obs_body * p, obs_half));
        for (const auto& p : obs_samples) d = std::min(d, pointBoxSd(T_body_obs * p, kBodyHalf_m));
        return d;
      }
    }
    return 0.0;
  }

  double swept(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1) {
    const int n = 100;
    std::vector<std::pair<double, double>> coarse;
    for (int i = 0; i <= n; ++i) {
      const double s = static_cast<double>(i) / n;
      coarse.emplace_back(atPose(interpolatePose(T0, T1, s)), s);
    }
    std::sort(coarse.begin(), coarse.end());
    double best = coarse.front().first;
    for (int k = 0; k < 3; ++k) {
      const double sc = coarse[k].second;
      for (int j = -40; j <= 40; ++j) {
        const double s = std::clamp(sc + j / (40.0 * n), 0.0, 1.0);
        best = std::min(best, atPose(interpolatePose(T0, T1, s)));
      }
    }
    return best;
  }
};

TEST(CollisionWorld, SweptHullMatchesBruteForceSweptDistance) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> uoff(-0.06, 0.35), utrans(0.0, 1.0),
      urot(0.0, M_PI / 2), usize(0.3, 1.0), ur(0.1, 0.5), unit(0.0, 1.0);
  const std::vector<Eigen::Vector3d> body_samples = boxEdgeSamples(kBodyHalf_m, 0.004);
  int accepted[3] = {0, 0, 0}, penetrating = 0, rotated_large = 0;
  double max_err = 0.0;
  for (int trial = 0; trial < 3000 && std::min({accepted[0], accepted[1], accepted[2]}) < 70;
       ++trial) {
    const ObsKind kind = static_cast<ObsKind>(trial % 3);
    if (accepted[trial % 3] >= 70) continue;
    BruteForce bf;
    bf.kind = kind;
    CollisionWorld world(kBodySize_m);
    double obstacle_extent = 0.0;
    if (kind == ObsKind::Sphere) {
      bf.radius = ur(rng);
      bf.T_map_obs = at(Eigen::Vector3d::Zero());
      world.addSphere(Eigen::Vector3d::Zero(), bf.radius, "s");
      obstacle_extent = bf.radius;
    } else if (kind == ObsKind::Box) {
      bf.obs_half = 0.5 * Eigen::Vector3d(usize(rng), usize(rng), usize(rng));
      bf.T_map_obs = at(Eigen::Vector3d::Zero(), randomRotation(rng));
      world.addObstacle(
          box("b", 2.0 * bf.obs_half, Eigen::Vector3d::Zero(), bf.T_map_obs.linear()));
      bf.obs_samples = boxEdgeSamples(bf.obs_half, 0.004);
      bf.body_samples = body_samples;
      obstacle_extent = bf.obs_half.minCoeff();
    } else {
      bf.radius = ur(rng);
      bf.T_map_obs = at(Eigen::Vector3d::Zero());
      world.addObstacle(cylinder("c", bf.radius, 6.0, Eigen::Vector3d::Zero()));
      obstacle_extent = bf.radius;
    }
    // Start near the obstacle surface, move up to 1 m, rotate up to 90 deg.
    Eigen::Vector3d dir = randomUnit(rng);
    if (kind == ObsKind::Cylinder) dir.z() *= 0.2;  // stay away from the caps (|z| < 3)
    dir.normalize();
    const double offset = obstacle_extent + kBodyHalf_m.x() * unit(rng) + uoff(rng);
    const Eigen::Isometry3d T0 = at(offset * dir, randomRotation(rng));
    Eigen::Vector3d move = utrans(rng) * randomUnit(rng);
    if (kind == ObsKind::Cylinder) move.z() *= 0.2;
    const double angle = urot(rng);
    const Eigen::Isometry3d T1 =
        at(T0.translation() + move, Eigen::AngleAxisd(angle, randomUnit(rng)) * T0.linear());

    const double brute = bf.swept(T0, T1);
    if (bf.deep || brute < -0.04 || brute > 0.6) continue;
    const DistanceResult r = world.sweptDistance(T0, T1);
    ASSERT_EQ(r.obstacle_index, 0);
    const double err = r.distance_m - brute;
    max_err = std::max(max_err, std::abs(err));
    EXPECT_NEAR(r.distance_m, brute, 0.01)
        << "kind " << static_cast<int>(kind) << " rot " << angle << " move " << move.norm();
    EXPECT_GE(r.t, 0.0);
    EXPECT_LE(r.t, 1.0);
    EXPECT_LT((interpolatePose(T0, T1, r.t) * r.point_body_local - r.point_body_map).norm(), 1e-9);
    ++accepted[static_cast<int>(kind)];
    if (brute < 0.0) ++penetrating;
    if (angle > 1.0) ++rotated_large;
  }
  RecordProperty("max_abs_error_m", std::to_string(max_err));
  std::printf("swept vs brute force: %d sphere, %d box, %d cylinder cases, %d penetrating, "
              "%d rotated > 1 rad, max |error| %.4f m\n",
              accepted[0], accepted[1], accepted[2], penetrating, rotated_large, max_err);
  EXPECT_GE(accepted[0] + accepted[1] + accepted[2], 200);
  for (int k = 0; k < 3; ++k) EXPECT_GE(accepted[k], 50);
  EXPECT_GE(penetrating, 20);
  EXPECT_GE(rotated_large, 50);
}

TEST(CollisionWorld, SweptWithoutMotionEqualsBodyDistanceAndSubdivisionHelps) {
  CollisionWorld world(kBodySize_m);
  world.addObstacle(box("b", {0.4, 0.4, 0.4}, {1.0, 0.0, 0.0}));
  const Eigen::Isometry3d T = at({0, 0, 0}, yawRotation(0.3));
  EXPECT_NEAR(world.sweptDistance(T, T).distance_m, world.bodyDistance(T).distance_m, 1e-9);
  // Pure translation: the hull is the exact swept volume. Moving 0.5 m toward the box along x:
  // the body front (x = 0.325) reaches 0.825; the box face is at 0.8 -> -0.025.
  const DistanceResult r = world.sweptDistance(at({0, 0, 0}), at({0.5, 0, 0}));
  EXPECT_NEAR(r.distance_m, -0.025, 1e-4);
  EXPECT_NEAR(r.t, 1.0, 1e-9);
  // A 180 deg yaw in place: one hull of the two end poses would be the end box itself (same
  // corners), missing the corners sweeping through x up to the half-diagonal (0.395 m).
  CollisionWorld near(kBodySize_m);
  near.addObstacle(box("b", {0.4, 0.4, 0.4}, {0.55, 0.0, 0.0}));  // face at x = 0.35
  const Eigen::Isometry3d Tb = at({0, 0, 0}, yawRotation(M_PI - 1e-3));
  const double half_diag = kBodyHalf_m.head<2>().norm();
  EXPECT_NEAR(near.sweptDistance(at({0, 0, 0}), Tb).distance_m, 0.35 - half_diag, 0.01);
  near.setMaxHullRotation(10.0);  // no subdivision: misses the sweep
  near.setMaxHullError(10.0);
  EXPECT_GT(near.sweptDistance(at({0, 0, 0}), Tb).distance_m, 0.0);
}

TEST(CollisionWorld, SweptDistancesReportsEachObstacleOnce) {
  Scene scene;
  scene.floor_z = -3.0;
  scene.obstacles = {sphere("a", 0.3, {1.0, 0.8, -2.0}), sphere("b", 0.3, {2.0, -0.8, -2.0}),
                     sphere("far", 0.3, {10.0, 0.0, -2.0})};
  CollisionWorld world(scene);
  const Eigen::Isometry3d T0 = at({0, 0, -2.0});
  const Eigen::Isometry3d T1 =
      at({3, 0, -2.0}, Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  const std::vector<DistanceResult> all = world.sweptDistances(T0, T1, 1.5);
  std::vector<std::string> names;
  for (const auto& r : all) names.push_back(world.obstacleName(r.obstacle_index));
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b", "floor"}));
  for (const auto& r : all) {
    EXPECT_LT(r.distance_m, 1.5);
    if (world.obstacleName(r.obstacle_index) == "floor") {
      EXPECT_NEAR(r.distance_m, 1.0 - kBodyHalf_m.z(), 1e-9);  // level motion
    }
  }
  EXPECT_NEAR(world.sweptDistance(T0, T1).distance_m, all.front().distance_m, 1e-12);
}

// ================================================================== (c) swept gradient weights

TEST(CollisionWorld, SweptNormalAndSupportWeightsMatchFiniteDifferences) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0), urot(0.0, 0.3);
  CollisionWorld world(kBodySize_m);
  world.addObstacle(box("b", {0.5, 0.6, 0.4}, {0, 0, 0}, randomRotation(rng)));
  world.addSphere(Eigen::Vector3d(0, 2.0, 0), 0.3, "s");
  const double h = 1e-5;
  int checked_rigid = 0, checked_ends = 0;
  for (int i = 0; i < 150 && checked_rigid < 80; ++i) {
    const Eigen::Isometry3d T0 =
        at(Eigen::Vector3d(u(rng), 1.0 + 1.5 * u(rng), u(rng)), randomRotation(rng));
    const Eigen::Isometry3d T1 =
        at(T0.translation() + 0.6 * randomUnit(rng),
             Eigen::AngleAxisd(urot(rng), randomUnit(rng)) * T0.linear());
    const DistanceResult r = world.sweptDistance(T0, T1);
    if (r.distance_m < -0.05 || r.distance_m > 0.6) continue;
    auto shifted = [&](const Eigen::Vector3d& d0, const Eigen::Vector3d& d1) {
      Eigen::Isometry3d A = T0, B = T1;
      A.translation() += d0;
      B.translation() += d1;
      return world.sweptDistance(A, B).distance_m;
    };
    Eigen::Vector3d g_rigid, g0, g1;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
      g_rigid[k] = (shifted(e, e) - shifted(-e, -e)) / (2 * h);
      const Eigen::Vector3d z = Eigen::Vector3d::Zero();
      g0[k] = (shifted(e, z) - shifted(-e, z)) / (2 * h);
      g1[k] = (shifted(z, e) - shifted(z, -e)) / (2 * h);
    }
    if (std::abs(g_rigid.norm() - 1.0) > 0.02) continue;  // tie between features
    // Rigid translation of the whole motion: the gradient is the normal.
    EXPECT_GT(g_rigid.normalized().dot(r.normal_map), 0.99);
    ++checked_rigid;
    // Trajopt's weights: d/dp0 ~ (1-t) n, d/dp1 ~ t n (exact when the witness is on one end).
    const bool on_one_end = (g0.norm() < 0.02 || g1.norm() < 0.02);
    if (on_one_end) {
      EXPECT_LT((g0 - (1.0 - r.t) * r.normal_map).norm(), 0.1) << "t " << r.t;
      EXPECT_LT((g1 - r.t * r.normal_map).norm(), 0.1) << "t " << r.t;
      ++checked_ends;
    }
  }
  EXPECT_GT(checked_rigid, 50);
  EXPECT_GT(checked_ends, 20);
}

TEST(CollisionWorld, SweptWitnessGivesRotationGradientAtTheSupportingEnd) {
  // What the optimiser linearises: rotating the end pose the witness belongs to by a small body
  // rotation dw changes the distance by dw . (point_body_local x R^T normal_map).
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CollisionWorld world(kBodySize_m);
  world.addObstacle(box("b", {0.5, 0.6, 0.4}, {0, 0, 0}, randomRotation(rng)));
  const double h = 1e-5;
  int checked = 0;
  for (int i = 0; i < 200 && checked < 40; ++i) {
    const Eigen::Isometry3d T0 = at(0.9 * randomUnit(rng), randomRotation(rng));
    const Eigen::Isometry3d T1 =
        at(T0.translation() + 0.4 * randomUnit(rng),
             Eigen::AngleAxisd(0.04 * u(rng), randomUnit(rng)) * T0.linear());  // one hull
    const DistanceResult r = world.sweptDistance(T0, T1);
    if (r.distance_m < 0.01 || r.distance_m > 0.6 || (r.t > 1e-9 && r.t < 1.0 - 1e-9)) continue;
    const bool at_start = r.t < 0.5;
    const Eigen::Isometry3d& Tw = at_start ? T0 : T1;
    const Eigen::Vector3d predicted =
        r.point_body_local.cross(Tw.linear().transpose() * r.normal_map);
    Eigen::Vector3d fd;
    for (int k = 0; k < 3; ++k) {
      auto rotated = [&](double sign) {
        Eigen::Isometry3d A = T0, B = T1;
        Eigen::Isometry3d& X = at_start ? A : B;
        X.linear() = X.linear() * Eigen::AngleAxisd(sign * h, Eigen::Vector3d::Unit(k));
        return world.sweptDistance(A, B).distance_m;
      };
      fd[k] = (rotated(1.0) - rotated(-1.0)) / (2 * h);
    }
    EXPECT_LT((fd - predicted).norm(), 0.02 + 0.05 * predicted.norm())
        << "t " << r.t << " fd " << fd.transpose() << " predicted " << predicted.transpose();
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

// ================================================================== (f) checkQuery

Scene queryScene() {
  Scene scene = sceneWithQuery("q", {-5, -5, -4}, {15, 5, 0}, {0, 0, -2}, {10, 0, -2});
  scene.floor_z = -4.0;
  scene.goal.orientation_map = Eigen::Quaterniond::Identity();
  scene.obstacles = {box("wall", {2.0, 0.2, 4.0}, {5, 0, -2}),
                     cylinder("pillar", 0.15, 4.0, {0, 0.6, -2})};
  return scene;
}

TEST(CheckQuery, ReportsCollisionsBoundsAndSurface) {
  Scene scene = queryScene();
  {
    CollisionWorld world(scene);
    EXPECT_EQ(checkQuery(scene, world), "");
    // Pillar surface at y = 0.45, body side at 0.225: clearance 0.225 m.
    EXPECT_EQ(checkQueryClearance(scene, world, 1.0),
              "start: clearance 0.23 m to 'pillar' is below d_min 1.00 m");
    EXPECT_EQ(checkQueryClearance(scene, world, 0.2), "");
  }
  scene.goal.position_map = {5.0, 0.05, -2};
  {
    CollisionWorld world(scene);
    const std::string msg = checkQuery(scene, world);
    EXPECT_EQ(msg.rfind("goal: body in collision with obstacle 'wall' (distance -", 0), 0u) << msg;
  }
  scene = queryScene();
  scene.start.position_map = {0, 0.335, -2};  // body side at 0.56 > pillar surface at 0.45
  {
    CollisionWorld world(scene);
    EXPECT_EQ(checkQuery(scene, world),
              "start: body in collision with obstacle 'pillar' (distance -0.11 m)");
  }
  scene = queryScene();
  scene.start.position_map = {0, 0, -0.03};  // top corner at +0.035
  {
    CollisionWorld world(scene);
    EXPECT_EQ(checkQuery(scene, world),
              "start: body above the water surface (top corner z 0.04 m > surface_z 0.00 m)");
  }
  scene = queryScene();
  scene.goal.position_map = {20, 0, -2};
  {
    CollisionWorld world(scene);
    EXPECT_EQ(checkQuery(scene, world), "goal: position (20.00, 0.00, -2.00) is outside bounds");
  }
  scene = queryScene();
  scene.start.position_map = {0, 0, -3.95};
  {
    CollisionWorld world(scene);
    const std::string msg = checkQuery(scene, world);
    EXPECT_EQ(msg.rfind("start: body in collision with obstacle 'floor'", 0), 0u) << msg;
  }
}

TEST(CheckQuery, FreeAttitudeGoalMayRotateToFit) {
  Scene scene = queryScene();
  // A slot along y, 0.55 m wide in x: the body fits only turned by 90 deg (width 0.45 m).
  scene.obstacles = {box("left", {1.0, 2.0, 2.0}, {10 - 0.775, 0, -2}),
                     box("right", {1.0, 2.0, 2.0}, {10 + 0.775, 0, -2})};
  CollisionWorld world(scene);
  const std::string msg = checkQuery(scene, world);
  EXPECT_EQ(msg.rfind("goal: body in collision with obstacle '", 0), 0u) << msg;
  scene.goal.orientation_map.reset();
  EXPECT_EQ(checkQuery(scene, world), "");
}

}  // namespace
}  // namespace aquanav
