/**
 * @file camera_model.cpp
 * @brief Simulated front camera: ray grid, analytic ray-primitive intersection behind BVHs,
 * range noise, dropout and the sparse feature mode. See camera_model.h.
 */
#include "aquanav_core/sim/camera_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "ray_bvh.h"

namespace aquanav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

double deg2rad(double deg) { return deg * kPi / 180.0; }

/// Ray / local-frame box [-h, h] (slabs); first positive crossing or +inf.
double intersectBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h) {
  double t0 = -kInf;
  double t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (o[i] < -h[i] || o[i] > h[i]) return kInf;
      continue;
    }
    double ta = (-h[i] - o[i]) / d[i];
    double tb = (h[i] - o[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  if (t0 > 0.0) return t0;
  return t1 > 0.0 ? t1 : kInf;  // origin inside: the exit
}

/// Smallest positive root of a t^2 + 2 b t + c = 0, or +inf.
double smallestPositiveRoot(double a, double b, double c) {
  if (a <= 0.0) return kInf;
  const double disc = b * b - a * c;
  if (disc < 0.0) return kInf;
  const double s = std::sqrt(disc);
  const double t0 = (-b - s) / a;
  if (t0 > 0.0) return t0;
  const double t1 = (-b + s) / a;
  return t1 > 0.0 ? t1 : kInf;
}

/// Ray / sphere of radius r at c.
double intersectSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                       double r) {
  const Eigen::Vector3d oc = o - c;
  return smallestPositiveRoot(d.squaredNorm(), oc.dot(d), oc.squaredNorm() - r * r);
}

/// Ray / local-frame finite cylinder (axis z, radius r, z in [-hl, hl]) with caps.
double intersectCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double hl) {
  double best = kInf;
  // Side: x^2 + y^2 = r^2, both roots (the nearer may be outside the z range).
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 0.0) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double s = std::sqrt(disc);
      for (double t : {(-b - s) / a, (-b + s) / a}) {
        if (t > 0.0 && t < best && std::abs(o.z() + t * d.z()) <= hl) best = t;
      }
    }
  }
  // Caps z = +-hl.
  if (d.z() != 0.0) {
    for (double zc : {-hl, hl}) {
      const double t = (zc - o.z()) / d.z();
      if (t > 0.0 && t < best) {
        const double x = o.x() + t * d.x();
        const double y = o.y() + t * d.y();
        if (x * x + y * y <= r * r) best = t;
      }
    }
  }
  return best;
}

/// Moller-Trumbore ray / triangle (both faces), Moller & Trumbore 1997.
double intersectTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                         const Eigen::Vector3d& v2) {
  const Eigen::Vector3d e1 = v1 - v0;
  const Eigen::Vector3d e2 = v2 - v0;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return kInf;
  const double inv_det = 1.0 / det;
  const Eigen::Vector3d s = o - v0;
  const double u = s.dot(p) * inv_det;
  if (u < 0.0 || u > 1.0) return kInf;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv_det;
  if (v < 0.0 || u + v > 1.0) return kInf;
  const double t = e2.dot(q) * inv_det;
  return t > 0.0 ? t : kInf;
}

/// Axis-aligned box of a local box transformed by T.
Eigen::AlignedBox3d transformBox(const Eigen::AlignedBox3d& local, const Eigen::Isometry3d& T) {
  Eigen::AlignedBox3d out;
  for (int k = 0; k < 8; ++k) {
    out.extend(T * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  }
  return out;
}

/// 64-bit mix (SplitMix64 finaliser, Steele et al. 2014) for the map-fixed texture pattern.
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// One obstacle's geometry in its own frame, ready for ray casting.
struct Shape {
  Obstacle::Type type = Obstacle::Type::Box;
  Eigen::Isometry3d T_map_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Zero();  ///< box
  double radius_m = 0.0;                                  ///< sphere, cylinder, cloud points
  double half_length_m = 0.0;                             ///< cylinder
  std::vector<Eigen::Vector3d> vertices;                  ///< mesh (shape frame) / cloud points
  std::vector<Eigen::Vector3i> triangles;                 ///< mesh
  std::vector<Eigen::AlignedBox3d> prim_boxes;            ///< mesh triangles / cloud points
  detail::Bvh bvh;                                        ///< over prim_boxes
  Eigen::AlignedBox3d local_box;                          ///< bounds in the shape frame

  /// Closest hit along a shape-frame ray, +inf if none before t_max.
  double intersectLocal(const detail::Ray& ray, double t_max) const {
    switch (type) {
      case Obstacle::Type::Box:
        return intersectBox(ray.origin, ray.direction, half_size_m);
      case Obstacle::Type::Sphere:
        return intersectSphere(ray.origin, ray.direction, Eigen::Vector3d::Zero(), radius_m);
      case Obstacle::Type::Cylinder:
        return intersectCylinder(ray.origin, ray.direction, radius_m, half_length_m);
      case Obstacle::Type::Mesh:
        return bvh.closestHit(ray, t_max, [&](int i, double) {
          const Eigen::Vector3i& f = triangles[i];
          return intersectTriangle(ray.origin, ray.direction, vertices[f[0]], vertices[f[1]],
                                   vertices[f[2]]);
        });
      case Obstacle::Type::Cloud:
        return bvh.closestHit(ray, t_max, [&](int i, double) {
          return intersectSphere(ray.origin, ray.direction, vertices[i], radius_m);
        });
    }
    return kInf;
  }

  /// Closest hit along a map-frame ray with the shape at T_map (shape frame -> map frame).
  double intersect(const detail::Ray& ray_map, const Eigen::Isometry3d& T_map, double t_max) const {
    const Eigen::Matrix3d R_T = T_map.linear().transpose();
    const detail::Ray local(R_T * (ray_map.origin - T_map.translation()), R_T * ray_map.direction);
    const double t = intersectLocal(local, t_max);
    return t <= t_max ? t : kInf;
  }
};

Shape makeShape(const Obstacle& ob, double cloud_point_radius_m) {
  Shape s;
  s.type = ob.type;
  s.T_map_shape = ob.T_map_obstacle;
  switch (ob.type) {
    case Obstacle::Type::Box:
      s.half_size_m = 0.5 * ob.box_size_m;
      s.local_box = Eigen::AlignedBox3d(-s.half_size_m, s.half_size_m);
      break;
    case Obstacle::Type::Sphere:
      s.radius_m = ob.radius_m;
      s.local_box = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-ob.radius_m),
                                        Eigen::Vector3d::Constant(ob.radius_m));
      break;
    case Obstacle::Type::Cylinder:
      s.radius_m = ob.radius_m;
      s.half_length_m = 0.5 * ob.length_m;
      s.local_box = Eigen::AlignedBox3d(Eigen::Vector3d(-ob.radius_m, -ob.radius_m, -s.half_length_m),
                                        Eigen::Vector3d(ob.radius_m, ob.radius_m, s.half_length_m));
      break;
    case Obstacle::Type::Mesh: {
      s.vertices = ob.mesh_vertices_obstacle;
      s.triangles.reserve(ob.mesh_triangles.size());
      const int nv = static_cast<int>(s.vertices.size());
      for (const Eigen::Vector3i& f : ob.mesh_triangles) {
        if ((f.array() < 0).any() || (f.array() >= nv).any()) {
          throw std::invalid_argument("CameraModel: obstacle '" + ob.name +
                                      "': mesh triangle index out of range");
        }
        s.triangles.push_back(f);
        Eigen::AlignedBox3d b(s.vertices[f[0]]);
        b.extend(s.vertices[f[1]]);
        b.extend(s.vertices[f[2]]);
        s.prim_boxes.push_back(b);
        s.local_box.extend(b);
      }
      s.bvh.build(s.prim_boxes);
      break;
    }
    case Obstacle::Type::Cloud: {
      // Cloud points are in the map frame: the shape frame is the map frame.
      s.T_map_shape = Eigen::Isometry3d::Identity();
      s.radius_m = cloud_point_radius_m;
      const Eigen::Vector3d r = Eigen::Vector3d::Constant(cloud_point_radius_m);
      for (const Eigen::Vector3d& p : ob.cloud_points_map) {
        if (!p.allFinite()) continue;
        s.vertices.push_back(p);
        s.prim_boxes.emplace_back(p - r, p + r);
        s.local_box.extend(s.prim_boxes.back());
      }
      s.bvh.build(s.prim_boxes);
      break;
    }
  }
  return s;
}

}  // namespace

struct CameraModel::Impl {
  CameraModelConfig config;
  Eigen::Isometry3d T_body_camera = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> directions_camera;
  std::vector<Shape> statics;
  std::vector<Eigen::AlignedBox3d> static_boxes_map;
  detail::Bvh static_bvh;
  std::vector<Shape> movers;
  std::optional<double> floor_z;
  std::mt19937_64 rng;

  /// Closest hit along a map-frame ray over statics, movers (at T_map_movers) and the floor.
  double cast(const detail::Ray& ray, double t_max,
              const std::vector<Eigen::Isometry3d>& T_map_movers) const {
    double best = static_bvh.closestHit(ray, t_max, [&](int i, double t_lim) {
      return statics[i].intersect(ray, statics[i].T_map_shape, t_lim);
    });
    for (std::size_t m = 0; m < movers.size(); ++m) {
      const Eigen::Isometry3d& T = T_map_movers.empty() ? movers[m].T_map_shape : T_map_movers[m];
      const double lim = std::min(best, t_max);
      if (!detail::rayHitsBox(ray, transformBox(movers[m].local_box, T), lim)) continue;
      best = std::min(best, movers[m].intersect(ray, T, lim));
    }
    if (floor_z && ray.direction.z() < 0.0 && ray.origin.z() > *floor_z) {
      best = std::min(best, (*floor_z - ray.origin.z()) / ray.direction.z());
    }
    return best <= t_max ? best : kInf;
  }

  void checkMovers(const std::vector<Eigen::Isometry3d>& T_map_movers) const {
    if (!T_map_movers.empty() && T_map_movers.size() != movers.size()) {
      throw std::invalid_argument("CameraModel::capture: T_map_movers has " +
                                  std::to_string(T_map_movers.size()) + " poses, the scene has " +
                                  std::to_string(movers.size()) + " movers");
    }
  }
};

CameraModel::CameraModel(const Scene& scene, const CameraModelConfig& config)
    : impl_(std::make_unique<Impl>()) {
  const CameraModelConfig& c = config;
  auto require = [](bool ok, const char* field, const char* rule) {
    if (!ok) throw std::invalid_argument(std::string("CameraModelConfig.") + field + ": " + rule);
  };
  require(std::isfinite(c.hfov_deg) && c.hfov_deg > 0.0 && c.hfov_deg < 180.0, "hfov_deg",
          "must be in (0, 180)");
  require(std::isfinite(c.vfov_deg) && c.vfov_deg > 0.0 && c.vfov_deg < 180.0, "vfov_deg",
          "must be in (0, 180)");
  require(c.cols > 0 && c.rows > 0 && c.cols <= 10000 && c.rows <= 10000, "cols/rows",
          "must be in [1, 10000]");
  require(std::isfinite(c.tilt_down_deg), "tilt_down_deg", "must be finite");
  require(c.p_body_camera_m.allFinite(), "p_body_camera_m", "must be finite");
  require(std::isfinite(c.range_max_m) && c.range_max_m > 0.0, "range_max_m", "must be > 0");
  require(std::isfinite(c.range_min_m) && c.range_min_m >= 0.0 && c.range_min_m < c.range_max_m,
          "range_min_m", "must be in [0, range_max_m)");
  require(std::isfinite(c.range_noise_sigma_m) && c.range_noise_sigma_m >= 0.0,
          "range_noise_sigma_m", "must be >= 0");
  require(c.dropout_probability >= 0.0 && c.dropout_probability <= 1.0, "dropout_probability",
          "must be in [0, 1]");
  require(std::isfinite(c.feature_edge_jump_m) && c.feature_edge_jump_m > 0.0,
          "feature_edge_jump_m", "must be > 0");
  require(c.feature_texture_fraction >= 0.0 && c.feature_texture_fraction <= 1.0,
          "feature_texture_fraction", "must be in [0, 1]");
  require(std::isfinite(c.feature_texture_cell_m) && c.feature_texture_cell_m > 0.0,
          "feature_texture_cell_m", "must be > 0");
  require(std::isfinite(c.cloud_point_radius_m) && c.cloud_point_radius_m > 0.0,
          "cloud_point_radius_m", "must be > 0");

  Impl& im = *impl_;
  im.config = config;
  im.rng.seed(config.seed);

  // Camera axes in the body frame (optical: z forward, x right, y down), tilted down by t.
  const double t = deg2rad(config.tilt_down_deg);
  Eigen::Matrix3d R_body_camera;
  R_body_camera.col(0) = Eigen::Vector3d(0.0, -1.0, 0.0);                   // x: right
  R_body_camera.col(1) = Eigen::Vector3d(-std::sin(t), 0.0, -std::cos(t));  // y: down
  R_body_camera.col(2) = Eigen::Vector3d(std::cos(t), 0.0, -std::sin(t));   // z: optical axis
  im.T_body_camera.linear() = R_body_camera;
  im.T_body_camera.translation() = config.p_body_camera_m;

  // Pinhole grid on the image plane z = 1, pixel centres.
  const double tx = std::tan(0.5 * deg2rad(config.hfov_deg));
  const double ty = std::tan(0.5 * deg2rad(config.vfov_deg));
  im.directions_camera.reserve(static_cast<std::size_t>(config.rows) * config.cols);
  for (int r = 0; r < config.rows; ++r) {
    const double v = -ty + (2.0 * r + 1.0) * ty / config.rows;
    for (int col = 0; col < config.cols; ++col) {
      const double u = -tx + (2.0 * col + 1.0) * tx / config.cols;
      im.directions_camera.push_back(Eigen::Vector3d(u, v, 1.0).normalized());
    }
  }

  for (const Obstacle& ob : scene.obstacles) {
    Shape s = makeShape(ob, config.cloud_point_radius_m);
    if (s.local_box.isEmpty()) continue;  // empty mesh / cloud
    im.static_boxes_map.push_back(transformBox(s.local_box, s.T_map_shape));
    im.statics.push_back(std::move(s));
  }
  im.static_bvh.build(im.static_boxes_map, 2);
  for (const Mover& m : scene.movers) im.movers.push_back(makeShape(m.shape, config.cloud_point_radius_m));
  im.floor_z = scene.floor_z;
}

CameraModel::~CameraModel() = default;

const Eigen::Isometry3d& CameraModel::T_body_camera() const { return impl_->T_body_camera; }
const std::vector<Eigen::Vector3d>& CameraModel::rayDirectionsCamera() const {
  return impl_->directions_camera;
}
const CameraModelConfig& CameraModel::config() const { return impl_->config; }

double CameraModel::castRay(const Eigen::Vector3d& origin_map, const Eigen::Vector3d& direction_map,
                            double max_range_m,
                            const std::vector<Eigen::Isometry3d>& T_map_movers) const {
  impl_->checkMovers(T_map_movers);
  const double n = direction_map.norm();
  if (!origin_map.allFinite() || !(n > 0.0) || !std::isfinite(n)) return kInf;
  return impl_->cast(detail::Ray(origin_map, direction_map / n), max_range_m, T_map_movers);
}

CameraFrame CameraModel::capture(const Eigen::Isometry3d& T_map_body,
                                 const std::vector<Eigen::Isometry3d>& T_map_movers) {
  Impl& im = *impl_;
  const CameraModelConfig& c = im.config;
  im.checkMovers(T_map_movers);
  CameraFrame frame;
  frame.T_body_camera = im.T_body_camera;
  const int n = static_cast<int>(im.directions_camera.size());
  frame.rays = n;
  if (!T_map_body.matrix().allFinite()) return frame;

  const Eigen::Isometry3d T_map_camera = T_map_body * im.T_body_camera;
  const Eigen::Matrix3d& R_map_camera = T_map_camera.linear();
  const Eigen::Vector3d origin_map = T_map_camera.translation();

  // Range image (noise-free), +inf = no return.
  std::vector<double> range(n, kInf);
  for (int i = 0; i < n; ++i) {
    const detail::Ray ray(origin_map, R_map_camera * im.directions_camera[i]);
    const double t = im.cast(ray, c.range_max_m, T_map_movers);
    if (t >= c.range_min_m && t <= c.range_max_m) range[i] = t;
  }

  std::normal_distribution<double> noise(0.0, c.range_noise_sigma_m);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  frame.points_camera.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& d = im.directions_camera[i];
    if (!std::isfinite(range[i])) {
      if (!c.features_only) frame.no_return_camera.push_back(d * c.range_max_m);
      continue;
    }
    ++frame.hits;
    if (c.features_only) {
      // Edge feature: a depth discontinuity or a silhouette against a no-return neighbour.
      const int r = i / c.cols;
      const int col = i % c.cols;
      bool edge = false;
      const int nbr[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
      for (const auto& o : nbr) {
        const int rr = r + o[0];
        const int cc = col + o[1];
        if (rr < 0 || rr >= c.rows || cc < 0 || cc >= c.cols) continue;
        const double rn = range[rr * c.cols + cc];
        if (!std::isfinite(rn) || std::abs(rn - range[i]) > c.feature_edge_jump_m) {
          edge = true;
          break;
        }
      }
      bool textured = false;
      if (!edge) {
        // Texture: map-fixed cubic patches, a fraction of which carries features.
        const Eigen::Vector3d p_map = origin_map + range[i] * (R_map_camera * d);
        const Eigen::Vector3d cell = (p_map / c.feature_texture_cell_m).array().floor();
        std::uint64_t h = c.seed;
        for (int k = 0; k < 3; ++k) {
          h = mix64(h ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(cell[k])));
        }
        textured = static_cast<double>(h >> 11) * 0x1.0p-53 < c.feature_texture_fraction;
      }
      if (!edge && !textured) continue;
    }
    if (c.dropout_probability > 0.0 && uniform(im.rng) < c.dropout_probability) {
      ++frame.dropped;
      continue;
    }
    double rng_m = range[i];
    if (c.range_noise_sigma_m > 0.0) rng_m = std::max(0.0, rng_m + noise(im.rng));
    frame.points_camera.push_back(d * rng_m);
  }
  return frame;
}

}  // namespace aquanav
