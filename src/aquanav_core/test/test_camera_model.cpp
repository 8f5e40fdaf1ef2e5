/**
 * @file test_camera_model.cpp
 * @brief CameraModel: hits on the true surfaces, frustum and tilt, full image on a wall, noise and
 * dropout statistics, sparse feature mode, movers, BVH speed, config errors.
 */
#include "aquanav_core/sim/camera_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace aquanav {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d pose(const Eigen::Vector3d& p, double roll = 0, double pitch = 0, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

Obstacle box(const Eigen::Vector3d& size, const Eigen::Isometry3d& T) {
  Obstacle o;
  o.type = Obstacle::Type::Box;
  o.box_size_m = size;
  o.T_map_obstacle = T;
  o.name = "box";
  return o;
}
Obstacle sphere(double r, const Eigen::Vector3d& c) {
  Obstacle o;
  o.type = Obstacle::Type::Sphere;
  o.radius_m = r;
  o.T_map_obstacle = pose(c);
  o.name = "sphere";
  return o;
}
Obstacle cylinder(double r, double len, const Eigen::Isometry3d& T) {
  Obstacle o;
  o.type = Obstacle::Type::Cylinder;
  o.radius_m = r;
  o.length_m = len;
  o.T_map_obstacle = T;
  o.name = "cylinder";
  return o;
}
/// Geodesic sphere mesh (octahedron subdivided `levels` times): 8 * 4^levels triangles, convex.
Obstacle geodesicMesh(double r, int levels, const Eigen::Isometry3d& T) {
  Obstacle o;
  o.type = Obstacle::Type::Mesh;
  o.name = "mesh";
  o.T_map_obstacle = T;
  std::vector<Eigen::Vector3d> v = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<Eigen::Vector3i> f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& t : f) {
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      g.push_back({t[0], ab, ca});
      g.push_back({ab, t[1], bc});
      g.push_back({ca, bc, t[2]});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  for (auto& p : v) p *= r;
  o.mesh_vertices_obstacle = v;
  o.mesh_triangles = f;
  return o;
}

/// |signed distance| of a map point to the surface of an obstacle (analytic; convex meshes).
double surfaceDistance(const Obstacle& o, const Eigen::Vector3d& p_map) {
  const Eigen::Vector3d q = o.T_map_obstacle.inverse() * p_map;
  switch (o.type) {
    case Obstacle::Type::Box: {
      const Eigen::Vector3d h = 0.5 * o.box_size_m;
      const Eigen::Vector3d d = q.cwiseAbs() - h;
      const double sdf = std::min(d.maxCoeff(), 0.0) + d.cwiseMax(0.0).norm();
      return std::abs(sdf);
    }
    case Obstacle::Type::Sphere:
      return std::abs(q.norm() - o.radius_m);
    case Obstacle::Type::Cylinder: {
      const Eigen::Vector2d d(q.head<2>().norm() - o.radius_m, std::abs(q.z()) - 0.5 * o.length_m);
      return std::abs(std::min(d.maxCoeff(), 0.0) + d.cwiseMax(0.0).norm());
    }
    case Obstacle::Type::Mesh: {
      double sdf = -1e9;  // convex: max over face planes
      for (const auto& t : o.mesh_triangles) {
        const Eigen::Vector3d& a = o.mesh_vertices_obstacle[t[0]];
        Eigen::Vector3d n = (o.mesh_vertices_obstacle[t[1]] - a).cross(o.mesh_vertices_obstacle[t[2]] - a);
        n.normalize();
        if (n.dot(a) < 0) n = -n;
        sdf = std::max(sdf, n.dot(q - a));
      }
      return std::abs(sdf);
    }
    default:
      return 1e9;
  }
}

Scene clutteredScene() {
  Scene s;
  s.name = "test";
  s.floor_z = -4.0;
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-10, -10, -4), Eigen::Vector3d(10, 10, 0));
  s.obstacles.push_back(box({1.0, 0.6, 2.0}, pose({4.0, 0.0, -2.0}, 0, 0, 0.5)));
  s.obstacles.push_back(cylinder(0.3, 3.0, pose({3.0, 2.0, -2.5}, kPi / 2, 0, 0.3)));
  s.obstacles.push_back(sphere(0.7, {3.0, -2.2, -2.0}));
  s.obstacles.push_back(geodesicMesh(0.8, 3, pose({5.0, -0.5, -3.3}, 0.2, 0.1, 0.4)));
  return s;
}

TEST(CameraModel, HitsLieOnTheObstacleSurfaces) {
  const Scene scene = clutteredScene();
  CameraModel cam(scene);
  const Eigen::Isometry3d T_map_body = pose({0.0, 0.0, -2.0});
  const CameraFrame frame = cam.capture(T_map_body);
  ASSERT_GT(frame.points_camera.size(), 1000u);
  const Eigen::Isometry3d T_map_camera = T_map_body * frame.T_body_camera;
  std::vector<int> per_obstacle(scene.obstacles.size() + 1, 0);
  double worst = 0.0;
  for (const auto& p_cam : frame.points_camera) {
    const Eigen::Vector3d p = T_map_camera * p_cam;
    double best = std::abs(p.z() - *scene.floor_z);
    int which = static_cast<int>(scene.obstacles.size());  // floor
    for (std::size_t k = 0; k < scene.obstacles.size(); ++k) {
      const double d = surfaceDistance(scene.obstacles[k], p);
      if (d < best) {
        best = d;
        which = static_cast<int>(k);
      }
    }
    worst = std::max(worst, best);
    ++per_obstacle[which];
  }
  EXPECT_LT(worst, 1e-6);
  for (std::size_t k = 0; k < per_obstacle.size(); ++k) {
    EXPECT_GT(per_obstacle[k], 20) << "surface " << k << " not seen";
  }
}

TEST(CameraModel, WallPerpendicularToTheOpticalAxisFillsTheImage) {
  Scene scene;
  scene.obstacles.push_back(box({0.1, 40.0, 40.0}, pose({2.05, 0.0, 0.0})));  // face at x = 2
  CameraModel cam(scene);
  // Nose up by the camera tilt: the optical axis is then the map x axis.
  const Eigen::Isometry3d T_map_body = pose({0.0, 0.0, 0.0}, 0, -40.0 * kPi / 180.0, 0);
  const CameraFrame frame = cam.capture(T_map_body);
  EXPECT_EQ(frame.rays, 100 * 75);
  EXPECT_EQ(frame.hits, 100 * 75);
  ASSERT_EQ(frame.points_camera.size(), 7500u);
  EXPECT_TRUE(frame.no_return_camera.empty());
  const Eigen::Isometry3d T_map_camera = T_map_body * frame.T_body_camera;
  const double depth = 2.0 - T_map_camera.translation().x();
  for (const auto& p : frame.points_camera) {
    ASSERT_NEAR(p.z(), depth, 1e-9);  // optical z = depth along map x
    const Eigen::Vector3d p_map = T_map_camera * p;
    if (p.x() > 1e-6) {
      ASSERT_LT(p_map.y(), T_map_camera.translation().y());  // camera x right = map -y
    }
    if (p.y() > 1e-6) {
      ASSERT_LT(p_map.z(), T_map_camera.translation().z());  // camera y down = map -z
    }
  }
}

TEST(CameraModel, NoHitOutsideTheFrustumOrRange) {
  Scene scene = clutteredScene();
  for (int i = 0; i < 40; ++i) {  // spheres all around the camera
    const double a = 2.0 * kPi * i / 40.0;
    scene.obstacles.push_back(sphere(0.4, {2.5 * std::cos(a), 2.5 * std::sin(a), -2.0 + std::sin(3 * a)}));
  }
  CameraModelConfig cfg;
  cfg.range_max_m = 4.0;
  cfg.range_min_m = 0.5;
  CameraModel cam(scene, cfg);
  const CameraFrame frame = cam.capture(pose({0.2, 0.1, -2.0}, 0.1, 0.05, 0.3));
  ASSERT_GT(frame.points_camera.size(), 500u);
  const double tx = std::tan(60.0 * kPi / 180.0), ty = std::tan(45.0 * kPi / 180.0);
  for (const auto& p : frame.points_camera) {
    ASSERT_GT(p.z(), 0.0);
    ASSERT_LE(std::abs(p.x() / p.z()), tx + 1e-9);
    ASSERT_LE(std::abs(p.y() / p.z()), ty + 1e-9);
    ASSERT_LE(p.norm(), 4.0 + 1e-9);
    ASSERT_GE(p.norm(), 0.5 - 1e-9);
  }
  for (const auto& p : frame.no_return_camera) ASSERT_NEAR(p.norm(), 4.0, 1e-9);
  EXPECT_EQ(frame.points_camera.size() + frame.no_return_camera.size() +
                (frame.rays - frame.hits - frame.no_return_camera.size()),
            7500u);
}

/// Number of hits within `tol` of the surface of a sphere.
int hitsOn(const CameraFrame& f, const Eigen::Isometry3d& T_map_body, const Obstacle& s) {
  int n = 0;
  for (const auto& p : f.points_camera) {
    if (surfaceDistance(s, T_map_body * f.T_body_camera * p) < 1e-6) ++n;
  }
  return n;
}

TEST(CameraModel, TiltedFortyDegreesDown) {
  // Small spheres 3 m from the camera at elevations (body frame, azimuth 0). Vertical field:
  // 40 - 45 = -85 deg to 40 + 45 = +5 deg above the body x axis on the centre column.
  const Eigen::Vector3d cam_pos(0.3, 0.0, -2.0);
  auto at = [&](double elev_deg) {
    const double e = elev_deg * kPi / 180.0;
    return sphere(0.15, cam_pos + 3.0 * Eigen::Vector3d(std::cos(e), 0.0, std::sin(e)));
  };
  const std::vector<double> elevations = {-40.0, -80.0, 2.0, 12.0, -95.0};
  Scene scene;
  for (double e : elevations) scene.obstacles.push_back(at(e));
  const Eigen::Isometry3d T_map_body = pose({0.0, 0.0, -2.0});
  CameraModel cam(scene);
  const CameraFrame f = cam.capture(T_map_body);
  EXPECT_GT(hitsOn(f, T_map_body, scene.obstacles[0]), 0);   // on the optical axis
  EXPECT_GT(hitsOn(f, T_map_body, scene.obstacles[1]), 0);   // near the bottom edge
  EXPECT_GT(hitsOn(f, T_map_body, scene.obstacles[2]), 0);   // near the top edge
  EXPECT_EQ(hitsOn(f, T_map_body, scene.obstacles[3]), 0);   // above the field of view
  EXPECT_EQ(hitsOn(f, T_map_body, scene.obstacles[4]), 0);   // below it
  // Control: an untilted camera sees +12 deg but not -80 deg.
  CameraModelConfig level;
  level.tilt_down_deg = 0.0;
  CameraModel cam0(scene, level);
  const CameraFrame f0 = cam0.capture(T_map_body);
  EXPECT_GT(hitsOn(f0, T_map_body, scene.obstacles[3]), 0);
  EXPECT_EQ(hitsOn(f0, T_map_body, scene.obstacles[1]), 0);
}

Scene wallScene() {
  Scene scene;
  scene.obstacles.push_back(box({0.1, 40.0, 40.0}, pose({2.05, 0.0, 0.0})));
  return scene;
}
const Eigen::Isometry3d kFacingWall = pose({0.0, 0.0, 0.0}, 0, -40.0 * kPi / 180.0, 0);

TEST(CameraModel, RangeNoiseHasTheConfiguredSigmaAndIsSeeded) {
  CameraModelConfig cfg;
  cfg.range_noise_sigma_m = 0.05;
  cfg.seed = 7;
  CameraModel cam(wallScene(), cfg);
  const CameraFrame f = cam.capture(kFacingWall);
  const double depth = 2.0 - (kFacingWall * f.T_body_camera).translation().x();
  ASSERT_EQ(f.points_camera.size(), 7500u);
  double sum = 0, sum2 = 0;
  for (const auto& p : f.points_camera) {
    const Eigen::Vector3d d = p.normalized();
    const double err = p.norm() - depth / d.z();  // measured minus true range along the ray
    sum += err;
    sum2 += err * err;
  }
  const double n = static_cast<double>(f.points_camera.size());
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 4.0 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(sigma, 0.05, 0.004);

  CameraModel same(wallScene(), cfg);
  const CameraFrame g = same.capture(kFacingWall);
  ASSERT_EQ(g.points_camera.size(), f.points_camera.size());
  EXPECT_EQ((g.points_camera[123] - f.points_camera[123]).norm(), 0.0);
  cfg.seed = 8;
  CameraModel other(wallScene(), cfg);
  const CameraFrame h = other.capture(kFacingWall);
  EXPECT_GT((h.points_camera[123] - f.points_camera[123]).norm(), 0.0);
}

TEST(CameraModel, DropoutRemovesTheConfiguredFraction) {
  CameraModelConfig cfg;
  cfg.dropout_probability = 0.3;
  CameraModel cam(wallScene(), cfg);
  const CameraFrame f = cam.capture(kFacingWall);
  EXPECT_EQ(f.hits, 7500);
  EXPECT_EQ(f.dropped + static_cast<int>(f.points_camera.size()), f.hits);
  // Binomial(7500, 0.3): sigma = 40 -> +-4 sigma.
  EXPECT_NEAR(f.dropped, 2250, 160);
  EXPECT_TRUE(f.no_return_camera.empty());  // dropped rays are no free-space evidence
}

TEST(CameraModel, FeatureModeIsASparseSubsetWithEdges) {
  const Scene scene = clutteredScene();
  const Eigen::Isometry3d T_map_body = pose({0.0, 0.0, -2.0});
  CameraModel dense(scene);
  CameraModelConfig cfg;
  cfg.features_only = true;
  CameraModel sparse(scene, cfg);
  const CameraFrame fd = dense.capture(T_map_body);
  const CameraFrame fs = sparse.capture(T_map_body);
  ASSERT_GT(fd.points_camera.size(), 3000u);
  EXPECT_LT(fs.points_camera.size(), fd.points_camera.size() * 35 / 100);
  EXPECT_GT(fs.points_camera.size(), fd.points_camera.size() * 3 / 100);
  EXPECT_TRUE(fs.no_return_camera.empty());
  // Subset: every feature is a dense hit (noise-free, same ray grid).
  std::size_t matched = 0;
  for (const auto& p : fs.points_camera) {
    for (const auto& q : fd.points_camera) {
      if ((p - q).squaredNorm() < 1e-18) {
        ++matched;
        break;
      }
    }
  }
  EXPECT_EQ(matched, fs.points_camera.size());
  // Features on the sphere's silhouette: hits with a no-return / far neighbour are all kept, so
  // the sparse cloud has noticeably more points per area on small obstacles than on the floor.
  const Obstacle& ball = scene.obstacles[2];
  const double dense_ball = hitsOn(fd, T_map_body, ball);
  const double sparse_ball = hitsOn(fs, T_map_body, ball);
  ASSERT_GT(dense_ball, 0.0);
  EXPECT_GT(sparse_ball / dense_ball, static_cast<double>(fs.points_camera.size()) /
                                          static_cast<double>(fd.points_camera.size()));
}

TEST(CameraModel, MoversAreDrawnAtTheGivenPoses) {
  Scene scene;
  Mover m;
  m.name = "diver";
  m.shape = sphere(0.5, {0.0, 0.0, 0.0});
  scene.movers.push_back(m);
  CameraModel cam(scene);
  const Eigen::Isometry3d T_map_body = pose({0.0, 0.0, -2.0});
  const Eigen::Vector3d in_view = Eigen::Vector3d(0.3, 0.0, -2.0) +
                                  2.0 * Eigen::Vector3d(std::cos(0.7), 0.0, -std::sin(0.7));
  const CameraFrame seen = cam.capture(T_map_body, {pose(in_view)});
  const CameraFrame unseen = cam.capture(T_map_body, {pose({-5.0, 0.0, -2.0})});
  EXPECT_GT(seen.points_camera.size(), 100u);
  EXPECT_EQ(unseen.points_camera.size(), 0u);
  EXPECT_THROW(cam.capture(T_map_body, {pose(in_view), pose(in_view)}), std::invalid_argument);
}

TEST(CameraModel, DenseCastOnALargeMeshAndManyPrimitivesSeesThem) {
  Scene scene = clutteredScene();
  scene.obstacles.push_back(geodesicMesh(1.5, 6, pose({4.0, 1.5, -3.0})));  // 32768 triangles
  for (int i = 0; i < 30; ++i) {
    scene.obstacles.push_back(box({0.3, 0.3, 2.0}, pose({2.0 + 0.3 * i, -3.0 + 0.2 * i, -3.0}, 0, 0, i)));
  }
  CameraModel cam(scene);
  const Eigen::Isometry3d T_map_body = pose({0.0, 0.0, -2.0});
  // A 7500-ray frame through a BVH of 32k triangles; its speed is for a benchmark, not a test.
  const CameraFrame f = cam.capture(T_map_body);
  ASSERT_GT(f.points_camera.size(), 3000u);
  // The same pose casts the same frame (noise off by default).
  EXPECT_EQ(cam.capture(T_map_body).points_camera.size(), f.points_camera.size());
}

TEST(CameraModel, BadConfigNamesTheField) {
  CameraModelConfig cfg;
  cfg.hfov_deg = 190.0;
  try {
    CameraModel cam(Scene{}, cfg);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hfov_deg"), std::string::npos);
  }
  cfg = CameraModelConfig();
  cfg.dropout_probability = -0.1;
  EXPECT_THROW(CameraModel(Scene{}, cfg), std::invalid_argument);
  // A non-finite pose gives an empty frame, no crash.
  CameraModel cam(wallScene());
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_TRUE(cam.capture(bad).points_camera.empty());
}

}  // namespace
}  // namespace aquanav
