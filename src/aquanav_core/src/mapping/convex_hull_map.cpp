/**
 * @file convex_hull_map.cpp
 * @brief ConvexHullMap: per-block greedy projection triangulation (PCL), mesh components,
 * concavity-driven splitting and qhull hulls (pcl::ConvexHull). See convex_hull_map.h for the
 * algorithm and its sources.
 */
#include "aquanav_core/mapping/convex_hull_map.h"
#include "aquanav_core/common/timing.h"

#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/convex_hull.h>
#include <pcl/surface/gp3.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>
#include <unordered_set>

namespace aquanav {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// The height-field fast path takes only sheets whose normal lies within 30 deg of vertical
/// (the seabed).
constexpr double kHeightFieldMinNormalZ = 0.8660254037844386;


class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

pcl::PointCloud<pcl::PointXYZ>::Ptr toCloud(const std::vector<Eigen::Vector3d>& pts,
                                            const std::vector<int>& idx) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(idx.size());
  for (int i : idx) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(pts[i].x()), static_cast<float>(pts[i].y()),
                                   static_cast<float>(pts[i].z())));
  }
  return cloud;
}

/// Convex hull by qhull through pcl::ConvexHull (dimension 3; 2 would fan the polygon). Returns
/// false if qhull fails. With facets != nullptr, also the hull's triangles (indices into vertices).
bool qhull(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int dimension,
           std::vector<Eigen::Vector3d>* vertices, std::vector<Eigen::Vector3i>* facets) {
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setDimension(dimension);
  hull.setInputCloud(cloud);
  pcl::PointCloud<pcl::PointXYZ> out;
  std::vector<pcl::Vertices> polygons;
  hull.reconstruct(out, polygons);
  if (out.size() < static_cast<std::size_t>(dimension + 1)) return false;
  vertices->clear();
  vertices->reserve(out.size());
  for (const auto& p : out) vertices->emplace_back(p.x, p.y, p.z);
  if (facets != nullptr) {
    facets->clear();
    for (const pcl::Vertices& poly : polygons) {  // 3D: triangles; 2D: one ordered polygon
      for (std::size_t k = 1; k + 1 < poly.vertices.size(); ++k) {
        facets->emplace_back(poly.vertices[0], poly.vertices[k], poly.vertices[k + 1]);
      }
    }
  }
  return true;
}

/// The per-block pipeline: reconstruction, components, decomposition, growth.
class BlockDecomposer {
 public:
  explicit BlockDecomposer(const ConvexHullMapConfig& c)
      : cfg_(c), grow_m_(c.inflation_factor * c.resolution_m) {}

  struct Result {
    std::vector<ConvexPolytope> polytopes;
    /// Per polytope: its outward facet planes (n, d) with n . x <= d inside, map frame; empty when
    /// not known (the coverage test then treats the polytope as covering nothing).
    std::vector<std::vector<Eigen::Vector4d>> planes;
    std::size_t triangles = 0;
    std::size_t splits = 0;
    double reconstruction_ms = 0.0;
    double decomposition_ms = 0.0;
  };

  Result run(const std::vector<Eigen::Vector3d>& pts, const std::string& label) {
    Result r;
    pts_ = &pts;
    result_ = &r;
    label_ = &label;
    const int n = static_cast<int>(pts.size());
    if (n == 0) return r;
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    if (n <= cfg_.small_cluster_max_points) {
      const auto t0 = Clock::now();
      emitBox(all);
      r.decomposition_ms = msSince(t0);
      return r;
    }

    if (cfg_.whole_hull_tolerance_m > 0.0 && wholeComponentHulls()) return r;

    // 1-2. Normals and greedy projection triangulation (Marton et al. 2009).
    auto t0 = Clock::now();
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = toCloud(pts, all);
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(cloud);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    ne.setSearchMethod(tree);
    ne.setKSearch(std::min(cfg_.normal_k_neighbours, n));
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);

    pcl::PointCloud<pcl::PointNormal>::Ptr with_normals(new pcl::PointCloud<pcl::PointNormal>);
    std::vector<int> gp3_to_point;  // index in with_normals -> index in pts
    for (int i = 0; i < n; ++i) {
      const pcl::Normal& nm = normals[i];
      if (!std::isfinite(nm.normal_x) || !std::isfinite(nm.normal_y) || !std::isfinite(nm.normal_z)) {
        continue;
      }
      pcl::PointNormal p;
      p.x = (*cloud)[i].x;
      p.y = (*cloud)[i].y;
      p.z = (*cloud)[i].z;
      p.normal_x = nm.normal_x;
      p.normal_y = nm.normal_y;
      p.normal_z = nm.normal_z;
      p.curvature = nm.curvature;
      with_normals->push_back(p);
      gp3_to_point.push_back(i);
    }
    std::vector<pcl::Vertices> triangles;
    if (with_normals->size() >= 3) {
      pcl::search::KdTree<pcl::PointNormal>::Ptr tree2(new pcl::search::KdTree<pcl::PointNormal>);
      tree2->setInputCloud(with_normals);
      pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
      gp3.setSearchRadius(cfg_.gp3_search_radius_factor * cfg_.resolution_m);
      gp3.setMu(cfg_.gp3_mu);
      gp3.setMaximumNearestNeighbors(cfg_.gp3_max_nearest_neighbours);
      gp3.setMaximumSurfaceAngle(cfg_.gp3_max_surface_angle_deg * kPi / 180.0);
      gp3.setMinimumAngle(cfg_.gp3_min_angle_deg * kPi / 180.0);
      gp3.setMaximumAngle(cfg_.gp3_max_angle_deg * kPi / 180.0);
      gp3.setNormalConsistency(false);
      gp3.setInputCloud(with_normals);
      gp3.setSearchMethod(tree2);
      gp3.reconstruct(triangles);
    }
    r.triangles = triangles.size();
    r.reconstruction_ms = msSince(t0);

    // 3. Components of the triangle mesh; untriangulated points join their voxel neighbours.
    t0 = Clock::now();
    UnionFind uf(n);
    std::vector<char> triangulated(n, 0);
    for (const pcl::Vertices& tri : triangles) {
      const int a = gp3_to_point[tri.vertices[0]];
      for (std::size_t k = 0; k < tri.vertices.size(); ++k) {
        const int b = gp3_to_point[tri.vertices[k]];
        triangulated[b] = 1;
        uf.unite(a, b);
      }
    }
    const double adjacency_radius = 1.8 * cfg_.resolution_m;  // 26-neighbourhood of a voxel
    std::vector<int> nbr;
    std::vector<float> nbr_d2;
    for (int i = 0; i < n; ++i) {
      if (triangulated[i]) continue;
      tree->radiusSearch((*cloud)[i], adjacency_radius, nbr, nbr_d2);
      for (int j : nbr) uf.unite(i, j);
    }
    std::map<int, std::vector<int>> components;
    for (int i = 0; i < n; ++i) components[uf.find(i)].push_back(i);
    for (const auto& kv : components) decompose(kv.second, 0);
    r.decomposition_ms = msSince(t0);
    return r;
  }

 private:
  /**
   * Fast path (ConvexHullMapConfig::whole_hull_tolerance_m): the block's voxel-connected
   * components (26-neighbourhood), each as one hull, when every component is a near-horizontal
   * sheet (normal within 30 deg of vertical, its points within whole_hull_tolerance_m of a plane)
   * whose hull hugs its points (hullGap within the same tolerance) - the seabed. A point off the
   * sheet (noise, an edge, a second surface) fails the sheet test, so the hull never tents over
   * it. Steps 1-3 could then only split the component into mesh pieces whose hulls lie inside
   * this one, which is itself within the tolerance of the surface. Emits them and returns true;
   * else emits nothing and returns false (the full pipeline runs).
   */
  bool wholeComponentHulls() {
    const auto t0 = Clock::now();
    const std::vector<Eigen::Vector3d>& pts = *pts_;
    const int n = static_cast<int>(pts.size());
    std::unordered_map<std::uint64_t, int> voxel_of;
    voxel_of.reserve(2 * pts.size());
    // 21 bits per axis of the voxel index (the points are voxel centres), offset to be positive.
    auto key = [this](const Eigen::Vector3d& p, int dx, int dy, int dz) {
      const auto c = [this](double v, int d) {
        const auto k = static_cast<std::int64_t>(std::floor(v / cfg_.resolution_m)) + d + (1 << 20);
        return static_cast<std::uint64_t>(k) & 0x1fffffu;
      };
      return c(p.x(), dx) << 42 | c(p.y(), dy) << 21 | c(p.z(), dz);
    };
    for (int i = 0; i < n; ++i) voxel_of.emplace(key(pts[i], 0, 0, 0), i);
    UnionFind uf(n);
    for (int i = 0; i < n; ++i) {
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = voxel_of.find(key(pts[i], dx, dy, dz));
            if (it != voxel_of.end()) uf.unite(i, it->second);
          }
        }
      }
    }
    std::map<int, std::vector<int>> components;
    for (int i = 0; i < n; ++i) components[uf.find(i)].push_back(i);
    struct Piece {
      const std::vector<int>* idx;
      std::vector<Eigen::Vector3d> vertices;
      std::vector<Eigen::Vector3i> facets;
      bool box = false;
    };
    std::vector<Piece> pieces;
    for (const auto& kv : components) {
      Piece piece{&kv.second, {}, {}, false};
      if (static_cast<int>(kv.second.size()) <= cfg_.small_cluster_max_points) {
        piece.box = true;
      } else {
        // The sheet tests first (principal axes only), the hull and its gap test after them.
        const double tol = cfg_.whole_hull_tolerance_m;
        const Shape sh = shapeOf(kv.second);
        bool keep = sh.collinear ||
                    (sh.thickness_m <= tol && std::abs(sh.normal.z()) >= kHeightFieldMinNormalZ);
        if (keep) {
          const HullKind kind = hullOf(kv.second, sh, &piece.vertices, &piece.facets);
          keep = kind == HullKind::Collinear ||
                 (kind == HullKind::Solid &&
                  hullGap(kv.second, piece.vertices, piece.facets, tol) <= tol);
        }
        if (!keep) {
          result_->decomposition_ms += msSince(t0);
          return false;
        }
      }
      pieces.push_back(std::move(piece));
    }
    for (const Piece& piece : pieces) {
      if (piece.box) {
        emitBox(*piece.idx);
      } else {
        emitGrown(piece.vertices, piece.facets.empty() ? nullptr : &piece.facets);
      }
    }
    result_->decomposition_ms += msSince(t0);
    return true;
  }

  /// Principal axes of a set of points: their mean, the spread along each axis (ascending), the
  /// longest axis and the least one (the normal of a sheet), the extent along the least, and
  /// whether the points are collinear or planar (spread below 5 % of a voxel).
  struct Shape {
    Eigen::Vector3d mean, sd, axis, normal;
    double thickness_m = 0.0;
    bool collinear = false, planar = false;
  };
  Shape shapeOf(const std::vector<int>& idx) const {
    const std::vector<Eigen::Vector3d>& pts = *pts_;
    Shape sh;
    sh.mean = Eigen::Vector3d::Zero();
    for (int i : idx) sh.mean += pts[i];
    sh.mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i : idx) cov += (pts[i] - sh.mean) * (pts[i] - sh.mean).transpose();
    cov /= static_cast<double>(idx.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    sh.sd = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    sh.axis = eig.eigenvectors().col(2);
    sh.normal = eig.eigenvectors().col(0);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i : idx) {
      lo = std::min(lo, pts[i].dot(sh.normal));
      hi = std::max(hi, pts[i].dot(sh.normal));
    }
    sh.thickness_m = hi - lo;
    const double flat = 0.05 * cfg_.resolution_m;
    sh.collinear = sh.sd[1] < flat;
    sh.planar = sh.sd[0] < flat;
    return sh;
  }

  enum class HullKind { Solid, Collinear, Failed };
  /// The hull of idx's points (principal axes sh): a 3D hull (a thin prism for a planar patch)
  /// with its triangles; Collinear: the two extreme points along the principal axis (no facets).
  HullKind hullOf(const std::vector<int>& idx, const Shape& sh,
                  std::vector<Eigen::Vector3d>* vertices,
                  std::vector<Eigen::Vector3i>* facets) const {
    const std::vector<Eigen::Vector3d>& pts = *pts_;
    vertices->clear();
    facets->clear();
    if (sh.collinear) {
      int lo = idx[0], hi = idx[0];
      for (int i : idx) {
        if ((pts[i] - sh.mean).dot(sh.axis) < (pts[lo] - sh.mean).dot(sh.axis)) lo = i;
        if ((pts[i] - sh.mean).dot(sh.axis) > (pts[hi] - sh.mean).dot(sh.axis)) hi = i;
      }
      *vertices = {pts[lo], pts[hi]};
      return HullKind::Collinear;
    }
    // Planar patch: 3D hull of the patch offset by +-1 mm along its normal (a thin prism;
    // qhull's and PCL's 2D paths fail on exactly planar, axis-aligned voxel sets).
    bool ok = false;
    if (sh.planar) {
      const Eigen::Vector3d offset = sh.normal * 1e-3;
      std::vector<Eigen::Vector3d> prism;
      prism.reserve(2 * idx.size());
      for (int i : idx) {
        prism.push_back(pts[i] + offset);
        prism.push_back(pts[i] - offset);
      }
      std::vector<int> all(prism.size());
      std::iota(all.begin(), all.end(), 0);
      ok = qhull(toCloud(prism, all), 3, vertices, facets);
    } else {
      ok = qhull(toCloud(pts, idx), 3, vertices, facets);
    }
    return ok && !facets->empty() ? HullKind::Solid : HullKind::Failed;
  }

  /// Recursive concavity-driven decomposition of one component (see the header).
  void decompose(const std::vector<int>& idx, int depth) {
    if (static_cast<int>(idx.size()) <= cfg_.small_cluster_max_points) {
      emitBox(idx);
      return;
    }
    const std::vector<Eigen::Vector3d>& pts = *pts_;
    std::vector<Eigen::Vector3d> vertices;
    std::vector<Eigen::Vector3i> facets;
    const Shape sh = shapeOf(idx);
    const HullKind kind = hullOf(idx, sh, &vertices, &facets);
    if (kind == HullKind::Collinear) {
      emitGrown(vertices, nullptr);
      return;
    }
    if (kind == HullKind::Failed) {
      emitBox(idx);
      return;
    }
    if (depth < cfg_.max_split_depth &&
        hullGap(idx, vertices, facets, cfg_.concavity_tolerance_m) > cfg_.concavity_tolerance_m) {
      std::vector<int> left, right;
      for (int i : idx) ((pts[i] - sh.mean).dot(sh.axis) < 0.0 ? left : right).push_back(i);
      if (!left.empty() && !right.empty()) {
        ++result_->splits;
        decompose(left, depth + 1);
        decompose(right, depth + 1);
        return;
      }
    }
    emitGrown(vertices, &facets);
  }

  /**
   * Largest distance from the hull's boundary to the component's points, the boundary sampled on
   * a barycentric grid of spacing <= tolerance_m on every facet (one-sided Hausdorff
   * distance hull -> surface). Small when the hull hugs the surface (a wall, the visible faces
   * of a box); large when it bridges free water (an L of two walls, a window in a wall, a bowl).
   * Stops as soon as tolerance_m is exceeded.
   */
  double hullGap(const std::vector<int>& idx, const std::vector<Eigen::Vector3d>& vertices,
                 const std::vector<Eigen::Vector3i>& facets, double tolerance_m) const {
    const std::vector<Eigen::Vector3d>& pts = *pts_;
    const double h = tolerance_m;
    const double tol2 = h * h;
    double gap2 = 0.0;
    for (const Eigen::Vector3i& f : facets) {
      const Eigen::Vector3d& a = vertices[f[0]];
      const Eigen::Vector3d ab = vertices[f[1]] - a;
      const Eigen::Vector3d ac = vertices[f[2]] - a;
      const double longest = std::max({ab.norm(), ac.norm(), (ac - ab).norm()});
      const int n = std::max(1, static_cast<int>(std::ceil(longest / h)));
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; i + j <= n; ++j) {
          const Eigen::Vector3d q = a + (static_cast<double>(i) / n) * ab + (static_cast<double>(j) / n) * ac;
          double best = std::numeric_limits<double>::infinity();
          for (int k : idx) {
            best = std::min(best, (pts[k] - q).squaredNorm());
            if (best <= gap2) break;  // cannot raise the maximum
          }
          gap2 = std::max(gap2, best);
          if (gap2 > tol2) return std::sqrt(gap2);
        }
      }
    }
    return std::sqrt(gap2);
  }

  /**
   * Hull of the vertices grown by the cube [-g, g]^3 (Minkowski sum), re-hulled to its vertices.
   * With the hull's facets (triangles, indices into vertices), only the candidates v + g * s that
   * can be vertices of the sum go to qhull: v + g * s is a vertex iff the normal cone of v meets
   * the open orthant of the sign vector s, which needs, on every axis j, an incident facet normal
   * n with s_j * n_j > 0 (a superset test, so the re-hull is exact; typically 2-3 of the 8 corners).
   */
  void emitGrown(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>* facets) {
    // Per vertex: bit (2 j) set if some incident outward normal has n_j > 0, bit (2 j + 1) if < 0.
    std::vector<unsigned> signs(vertices.size(), facets != nullptr ? 0u : 0x3fu);
    if (facets != nullptr) {
      const Eigen::Vector3d centroid = centroidOf(vertices);
      for (const Eigen::Vector3i& f : *facets) {
        const Eigen::Vector3d n = outwardNormal(vertices, f, centroid);
        const double tiny = 1e-12 * std::max(1.0, n.cwiseAbs().maxCoeff());
        unsigned bits = 0;
        for (int j = 0; j < 3; ++j) {
          if (n[j] > tiny) bits |= 1u << (2 * j);
          if (n[j] < -tiny) bits |= 1u << (2 * j + 1);
        }
        for (int k = 0; k < 3; ++k) signs[f[k]] |= bits;
      }
    }
    std::vector<Eigen::Vector3d> grown;
    grown.reserve(8 * vertices.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const Eigen::Vector3d& v = vertices[i];
      for (int k = 0; k < 8; ++k) {
        bool possible = true;
        for (int j = 0; j < 3 && possible; ++j) {
          const bool positive = (k >> j) & 1;
          possible = (signs[i] >> (2 * j + (positive ? 0 : 1))) & 1u;
        }
        if (!possible) continue;
        grown.emplace_back(v.x() + ((k & 1) ? grow_m_ : -grow_m_), v.y() + ((k & 2) ? grow_m_ : -grow_m_),
                           v.z() + ((k & 4) ? grow_m_ : -grow_m_));
      }
    }
    std::vector<int> all(grown.size());
    std::iota(all.begin(), all.end(), 0);
    std::vector<Eigen::Vector3d> hull_vertices;
    std::vector<Eigen::Vector3i> hull_facets;
    if (grown.size() > 8 && qhull(toCloud(grown, all), 3, &hull_vertices, &hull_facets)) {
      std::vector<Eigen::Vector4d> planes = facetPlanes(hull_vertices, hull_facets);
      push(std::move(hull_vertices), std::move(planes));
    } else {
      // The candidates are the sum's vertices (a grown box: its 8 corners). Its planes: those of
      // the hull pushed out by the cube's support g |n|_1 (exact for axis-aligned faces; else
      // slightly beyond the sum near edges, which the coverage test tolerates).
      std::vector<Eigen::Vector4d> planes;
      if (facets != nullptr) {
        planes = facetPlanes(vertices, *facets);
        for (Eigen::Vector4d& pl : planes) pl[3] += grow_m_ * pl.head<3>().lpNorm<1>();
      }
      push(std::move(grown), std::move(planes));
    }
  }

  static Eigen::Vector3d centroidOf(const std::vector<Eigen::Vector3d>& vertices) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& v : vertices) centroid += v;
    return centroid / static_cast<double>(std::max<std::size_t>(1, vertices.size()));
  }

  /// Normal of a hull triangle (not normalised), pointing away from `centroid` (inside the hull).
  static Eigen::Vector3d outwardNormal(const std::vector<Eigen::Vector3d>& vertices,
                                       const Eigen::Vector3i& f, const Eigen::Vector3d& centroid) {
    const Eigen::Vector3d& a = vertices[f[0]];
    const Eigen::Vector3d n = (vertices[f[1]] - a).cross(vertices[f[2]] - a);
    return n.dot(a - centroid) < 0.0 ? Eigen::Vector3d(-n) : n;
  }

  /// Outward planes (n, d), |n| = 1, of a hull's triangles; degenerate triangles are skipped.
  static std::vector<Eigen::Vector4d> facetPlanes(const std::vector<Eigen::Vector3d>& vertices,
                                                  const std::vector<Eigen::Vector3i>& facets) {
    const Eigen::Vector3d centroid = centroidOf(vertices);
    std::vector<Eigen::Vector4d> planes;
    planes.reserve(facets.size());
    for (const Eigen::Vector3i& f : facets) {
      Eigen::Vector3d n = outwardNormal(vertices, f, centroid);
      const double len = n.norm();
      if (!(len > 1e-12)) continue;
      n /= len;
      planes.emplace_back(n.x(), n.y(), n.z(), n.dot(vertices[f[0]]));
    }
    return planes;
  }

  /// Small-cluster fast path: the grown axis-aligned bounding box.
  void emitBox(const std::vector<int>& idx) {
    Eigen::AlignedBox3d box;
    for (int i : idx) box.extend((*pts_)[i]);
    box.min().array() -= grow_m_;
    box.max().array() += grow_m_;
    std::vector<Eigen::Vector3d> corners;
    for (int k = 0; k < 8; ++k) corners.push_back(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
    std::vector<Eigen::Vector4d> planes;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector4d up = Eigen::Vector4d::Zero();
      up[j] = 1.0;
      up[3] = box.max()[j];
      Eigen::Vector4d down = Eigen::Vector4d::Zero();
      down[j] = -1.0;
      down[3] = -box.min()[j];
      planes.push_back(up);
      planes.push_back(down);
    }
    push(std::move(corners), std::move(planes));
  }

  void push(std::vector<Eigen::Vector3d> vertices, std::vector<Eigen::Vector4d> planes) {
    ConvexPolytope p;
    p.vertices_map = std::move(vertices);
    p.name = *label_ + "#" + std::to_string(result_->polytopes.size());
    result_->polytopes.push_back(std::move(p));
    result_->planes.push_back(std::move(planes));
  }

  const ConvexHullMapConfig& cfg_;
  const double grow_m_;
  const std::vector<Eigen::Vector3d>* pts_ = nullptr;
  Result* result_ = nullptr;
  const std::string* label_ = nullptr;
};

std::string blockLabel(const BlockIndex& b) {
  return "hull(" + std::to_string(b.x) + "," + std::to_string(b.y) + "," + std::to_string(b.z) + ")";
}

void validate(const ConvexHullMapConfig& c) {
  auto require = [](bool ok, const char* field, const char* rule) {
    if (!ok) throw std::invalid_argument(std::string("ConvexHullMapConfig.") + field + ": " + rule);
  };
  require(std::isfinite(c.resolution_m) && c.resolution_m >= 0.01 && c.resolution_m <= 5.0,
          "resolution_m", "must be in [0.01, 5]");
  const double ratio = c.block_size_m / c.resolution_m;
  require(std::isfinite(c.block_size_m) && c.block_size_m >= c.resolution_m &&
              std::abs(ratio - std::round(ratio)) < 1e-6,
          "block_size_m", "must be a positive multiple of resolution_m");
  require(std::isfinite(c.inflation_factor) && c.inflation_factor > 0.0 && c.inflation_factor <= 5.0,
          "inflation_factor", "must be in (0, 5]");
  require(c.small_cluster_max_points >= 1, "small_cluster_max_points", "must be >= 1");
  require(c.normal_k_neighbours >= 3, "normal_k_neighbours", "must be >= 3");
  require(std::isfinite(c.gp3_search_radius_factor) && c.gp3_search_radius_factor >= 1.0,
          "gp3_search_radius_factor", "must be >= 1");
  require(std::isfinite(c.gp3_mu) && c.gp3_mu > 1.0, "gp3_mu", "must be > 1");
  require(c.gp3_max_nearest_neighbours >= 3, "gp3_max_nearest_neighbours", "must be >= 3");
  require(c.gp3_max_surface_angle_deg > 0.0 && c.gp3_max_surface_angle_deg <= 180.0,
          "gp3_max_surface_angle_deg", "must be in (0, 180]");
  require(c.gp3_min_angle_deg > 0.0 && c.gp3_min_angle_deg < 60.0, "gp3_min_angle_deg",
          "must be in (0, 60)");
  require(c.gp3_max_angle_deg > 60.0 && c.gp3_max_angle_deg < 180.0, "gp3_max_angle_deg",
          "must be in (60, 180)");
  require(std::isfinite(c.concavity_tolerance_m) && c.concavity_tolerance_m > 0.0,
          "concavity_tolerance_m", "must be > 0");
  require(std::isfinite(c.whole_hull_tolerance_m) && c.whole_hull_tolerance_m >= 0.0,
          "whole_hull_tolerance_m", "must be >= 0 (0 = off)");
  require(c.max_split_depth >= 0 && c.max_split_depth <= 20, "max_split_depth", "must be in [0, 20]");
  require(c.rebuild_min_changed_voxels >= 1, "rebuild_min_changed_voxels", "must be >= 1");
  require(c.rebuild_max_deferred_updates >= 0, "rebuild_max_deferred_updates", "must be >= 0");
  require(c.rebuild_covered_max_deferred_updates >= 0, "rebuild_covered_max_deferred_updates", "must be >= 0");
  require(c.rebuild_covered_tolerance_factor >= 0.0 && c.rebuild_covered_tolerance_factor <= 2.0,
          "rebuild_covered_tolerance_factor", "must be in [0, 2]");
  require(c.rebuild_threads >= 1 && c.rebuild_threads <= 64, "rebuild_threads", "must be in [1, 64]");
}

}  // namespace

struct ConvexHullMap::Impl {
  ConvexHullMapConfig config;
  /// Writer state, guarded by update_mutex.
  mutable std::mutex update_mutex;
  std::map<BlockIndex, std::shared_ptr<const std::vector<ConvexPolytope>>> blocks;
  std::size_t total_rebuilt = 0;
  /// Published snapshot, guarded by snapshot_mutex (held only to copy / swap the pointer).
  mutable std::mutex snapshot_mutex;
  std::shared_ptr<const MapSnapshot> published = std::make_shared<const MapSnapshot>();

  /// Per block: the sorted voxel centres its polytopes were built from (deferral test) and the
  /// number of update() calls it has been deferred for. Guarded by update_mutex.
  struct BlockState {
    std::vector<Eigen::Vector3d> built_from;
    /// The facet planes of the block's polytopes (BlockDecomposer::Result::planes).
    std::vector<std::vector<Eigen::Vector4d>> planes;
    int deferred = 0;
  };

  /// True if every voxel centre of `pts` missing from `built_from` (both sorted) lies inside one
  /// of the block's polytopes (`planes`) grown by `tolerance_m`: the block's map still contains
  /// it up to that tolerance.
  static bool additionsCovered(const std::vector<Eigen::Vector3d>& pts, const BlockState& st,
                               double tolerance_m) {
    auto inside = [&](const Eigen::Vector3d& x) {
      for (const std::vector<Eigen::Vector4d>& poly : st.planes) {
        if (poly.empty()) continue;
        bool in = true;
        for (const Eigen::Vector4d& pl : poly) {
          if (pl.head<3>().dot(x) > pl[3] + tolerance_m) {
            in = false;
            break;
          }
        }
        if (in) return true;
      }
      return false;
    };
    std::size_t j = 0;
    for (const Eigen::Vector3d& p : pts) {
      while (j < st.built_from.size() && lexLess(st.built_from[j], p)) ++j;
      if (j < st.built_from.size() && !lexLess(p, st.built_from[j])) continue;  // was there
      if (!inside(p)) return false;
    }
    return true;
  }
  std::map<BlockIndex, BlockState> states;

  static bool lexLess(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  }

  /// |A xor B| for sorted sets, stopping once `limit` is reached.
  static std::size_t symmetricDifference(const std::vector<Eigen::Vector3d>& a,
                                         const std::vector<Eigen::Vector3d>& b, std::size_t limit) {
    std::size_t i = 0, j = 0, n = 0;
    while ((i < a.size() || j < b.size()) && n < limit) {
      if (j == b.size() || (i < a.size() && lexLess(a[i], b[j]))) {
        ++i;
        ++n;
      } else if (i == a.size() || lexLess(b[j], a[i])) {
        ++j;
        ++n;
      } else {
        ++i;
        ++j;
      }
    }
    return n;
  }

  /// Rebuilds blocks (caller holds update_mutex) and publishes. `points_of(block)` gives points.
  /// With `defer`, small changes of existing blocks wait (see the config).
  template <class PointsOf>
  HullMapUpdateStats rebuild(const std::vector<BlockIndex>& which, PointsOf&& points_of, bool defer) {
    const auto t0 = Clock::now();
    HullMapUpdateStats stats;
    BlockDecomposer decomposer(config);
    bool changed = false;
    std::set<BlockIndex> todo(which.begin(), which.end());
    if (defer) {
      for (const auto& kv : states) {
        if (kv.second.deferred > 0) todo.insert(kv.first);
      }
    }
    // 1. Sequential: the blocks' voxels, the deferral test, emptied blocks.
    struct Job {
      BlockIndex block;
      std::vector<Eigen::Vector3d> pts;
      BlockDecomposer::Result result;
    };
    std::vector<Job> jobs;
    for (const BlockIndex& b : todo) {
      std::vector<Eigen::Vector3d> pts = points_of(b);
      std::sort(pts.begin(), pts.end(), lexLess);
      auto st = states.find(b);
      if (defer && st != states.end() && !pts.empty()) {
        const std::size_t limit = static_cast<std::size_t>(config.rebuild_min_changed_voxels);
        const std::size_t diff = symmetricDifference(pts, st->second.built_from, limit);
        if (diff == 0) {
          st->second.deferred = 0;
          continue;
        }
        if (diff < limit && st->second.deferred < config.rebuild_max_deferred_updates) {
          ++st->second.deferred;
          ++stats.blocks_deferred;
          continue;
        }
        if (st->second.deferred < config.rebuild_covered_max_deferred_updates &&
            additionsCovered(pts, st->second, config.rebuild_covered_tolerance_factor * config.resolution_m + 1e-9)) {
          ++st->second.deferred;
          ++stats.blocks_deferred;
          ++stats.blocks_deferred_covered;
          continue;
        }
      }
      ++stats.blocks_rebuilt;
      stats.points += pts.size();
      if (pts.empty()) {
        auto it = blocks.find(b);
        if (it != blocks.end()) {
          blocks.erase(it);
          changed = true;
        }
        if (st != states.end()) states.erase(st);
        ++stats.blocks_removed;
        continue;
      }
      jobs.push_back(Job{b, std::move(pts), {}});
    }
    // 2. The blocks' reconstruction and decomposition, independent of each other: on up to
    //    rebuild_threads threads (the calling one included), each with its own decomposer.
    const std::size_t threads =
        std::min<std::size_t>(static_cast<std::size_t>(config.rebuild_threads), jobs.size());
    std::atomic<std::size_t> next_job{0};
    std::atomic<long long> helper_cpu_us{0};
    auto work = [&](BlockDecomposer& decomposer) {
      for (std::size_t j = next_job++; j < jobs.size(); j = next_job++) {
        jobs[j].result = decomposer.run(jobs[j].pts, blockLabel(jobs[j].block));
      }
    };
    // A helper's exception is rethrown here, after every thread has stopped (as if the calling
    // thread had thrown it), instead of terminating the process.
    std::vector<std::exception_ptr> helper_errors(threads);
    std::vector<std::thread> helpers;
    for (std::size_t t = 1; t < threads; ++t) {
      helpers.emplace_back([&, t] {
        const double cpu0_ms = threadCpuMs();
        try {
          BlockDecomposer own(config);
          work(own);
        } catch (...) {
          helper_errors[t] = std::current_exception();
          next_job = jobs.size();  // the others stop too
        }
        helper_cpu_us += static_cast<long long>(1e3 * (threadCpuMs() - cpu0_ms));
      });
    }
    try {
      work(decomposer);
    } catch (...) {
      helper_errors[0] = std::current_exception();
      next_job = jobs.size();
    }
    for (auto& h : helpers) h.join();
    for (const auto& e : helper_errors) {
      if (e) std::rethrow_exception(e);
    }
    stats.helper_cpu_ms = 1e-3 * static_cast<double>(helper_cpu_us.load());
    // 3. Sequential, in block order: the new polytopes and rebuild states.
    for (Job& job : jobs) {
      BlockDecomposer::Result& r = job.result;
      stats.triangles += r.triangles;
      stats.splits += r.splits;
      stats.reconstruction_ms += r.reconstruction_ms;
      stats.decomposition_ms += r.decomposition_ms;
      stats.polytopes_built += r.polytopes.size();
      blocks[job.block] = std::make_shared<const std::vector<ConvexPolytope>>(std::move(r.polytopes));
      BlockState& state = states[job.block];
      state.built_from = std::move(job.pts);
      state.planes = std::move(r.planes);
      state.deferred = 0;
      changed = true;
    }
    total_rebuilt += stats.blocks_rebuilt;
    std::shared_ptr<const MapSnapshot> current = snapshotCopy();
    if (changed) {
      auto next = std::make_shared<MapSnapshot>();
      next->version = current->version + 1;
      std::size_t count = 0;
      for (const auto& kv : blocks) count += kv.second->size();
      next->polytopes.reserve(count);
      for (const auto& kv : blocks) {
        next->block_ranges[kv.first] = {next->polytopes.size(), kv.second->size()};
        next->polytopes.insert(next->polytopes.end(), kv.second->begin(), kv.second->end());
      }
      stats.polytopes_total = next->polytopes.size();
      std::lock_guard<std::mutex> lock(snapshot_mutex);
      published = std::move(next);
    } else {
      stats.polytopes_total = current->polytopes.size();
    }
    stats.time_ms = msSince(t0);
    return stats;
  }

  std::shared_ptr<const MapSnapshot> snapshotCopy() const {
    std::lock_guard<std::mutex> lock(snapshot_mutex);
    return published;
  }
};

ConvexHullMap::ConvexHullMap(const ConvexHullMapConfig& config) : impl_(std::make_unique<Impl>()) {
  validate(config);
  impl_->config = config;
}

ConvexHullMap::~ConvexHullMap() = default;

HullMapUpdateStats ConvexHullMap::update(const ObservationHistory& history,
                                         const std::vector<BlockIndex>& blocks) {
  const ObservationHistoryConfig& h = history.config();
  if (std::abs(h.resolution_m - impl_->config.resolution_m) > 1e-9 ||
      std::abs(h.block_size_m - impl_->config.block_size_m) > 1e-9) {
    throw std::invalid_argument(
        "ConvexHullMap::update: history resolution_m/block_size_m (" + std::to_string(h.resolution_m) +
        "/" + std::to_string(h.block_size_m) + ") differ from ConvexHullMapConfig (" +
        std::to_string(impl_->config.resolution_m) + "/" + std::to_string(impl_->config.block_size_m) + ")");
  }
  const std::set<BlockIndex> unique(blocks.begin(), blocks.end());
  std::lock_guard<std::mutex> lock(impl_->update_mutex);
  return impl_->rebuild(std::vector<BlockIndex>(unique.begin(), unique.end()),
                        [&](const BlockIndex& b) { return history.occupiedVoxelsInBlock(b); },
                        /*defer=*/true);
}

HullMapUpdateStats ConvexHullMap::flush(const ObservationHistory& history) {
  std::lock_guard<std::mutex> lock(impl_->update_mutex);
  std::vector<BlockIndex> pending;
  for (const auto& kv : impl_->states) {
    if (kv.second.deferred > 0) pending.push_back(kv.first);
  }
  return impl_->rebuild(pending, [&](const BlockIndex& b) { return history.occupiedVoxelsInBlock(b); },
                        /*defer=*/false);
}

HullMapUpdateStats ConvexHullMap::updateBlocks(
    const std::map<BlockIndex, std::vector<Eigen::Vector3d>>& block_points) {
  std::vector<BlockIndex> which;
  for (const auto& kv : block_points) which.push_back(kv.first);
  std::lock_guard<std::mutex> lock(impl_->update_mutex);
  return impl_->rebuild(which, [&](const BlockIndex& b) {
    std::vector<Eigen::Vector3d> pts;
    for (const auto& p : block_points.at(b)) {
      if (p.allFinite()) pts.push_back(p);
    }
    return pts;
  }, /*defer=*/false);
}

std::shared_ptr<const MapSnapshot> ConvexHullMap::snapshot() const { return impl_->snapshotCopy(); }

std::size_t ConvexHullMap::totalBlocksRebuilt() const {
  std::lock_guard<std::mutex> lock(impl_->update_mutex);
  return impl_->total_rebuilt;
}

HullMapMemory ConvexHullMap::memory() const {
  std::lock_guard<std::mutex> lock(impl_->update_mutex);
  HullMapMemory m;
  m.blocks = impl_->blocks.size();
  m.block_states = impl_->states.size();
  for (const auto& kv : impl_->states) {
    m.built_from_points += kv.second.built_from.size();
    for (const auto& poly : kv.second.planes) m.hull_planes += poly.size();
  }
  std::size_t name_chars = 0;
  for (const auto& kv : impl_->blocks) {
    m.polytopes += kv.second->size();
    for (const ConvexPolytope& p : *kv.second) {
      m.polytope_vertices += p.vertices_map.size();
      name_chars += p.name.size();
    }
  }
  const std::size_t map_node = 4 * sizeof(void*);  // std::map node overhead (colour, links)
  m.bytes = m.blocks * (map_node + sizeof(BlockIndex) + 2 * sizeof(void*) + sizeof(std::vector<ConvexPolytope>)) +
            m.block_states * (map_node + sizeof(BlockIndex) + sizeof(Impl::BlockState)) +
            (m.built_from_points + m.polytope_vertices) * sizeof(Eigen::Vector3d) +
            m.hull_planes * sizeof(Eigen::Vector4d) +
            m.polytopes * sizeof(ConvexPolytope) + name_chars;
  return m;
}

const ConvexHullMapConfig& ConvexHullMap::config() const { return impl_->config; }

std::vector<ConvexPolytope> polytopesFromPoints(const std::vector<Eigen::Vector3d>& points_map,
                                                const ConvexHullMapConfig& config) {
  validate(config);
  const double res = config.resolution_m;
  // Voxelise (one centre per occupied voxel, like the observation history), group by block.
  struct KeyHash {
    std::size_t operator()(const Eigen::Vector3i& k) const {
      return (static_cast<std::size_t>(static_cast<std::uint32_t>(k.x())) * 73856093u) ^
             (static_cast<std::size_t>(static_cast<std::uint32_t>(k.y())) * 19349663u) ^
             (static_cast<std::size_t>(static_cast<std::uint32_t>(k.z())) * 83492791u);
    }
  };
  std::unordered_set<Eigen::Vector3i, KeyHash> keys;
  for (const Eigen::Vector3d& p : points_map) {
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e6) continue;
    keys.insert((p / res).array().floor().cast<int>().matrix());
  }
  std::map<BlockIndex, std::vector<Eigen::Vector3d>> blocks;
  for (const Eigen::Vector3i& k : keys) {
    const Eigen::Vector3d c = (k.cast<double>().array() + 0.5).matrix() * res;
    const BlockIndex b{static_cast<int>(std::floor(c.x() / config.block_size_m)),
                       static_cast<int>(std::floor(c.y() / config.block_size_m)),
                       static_cast<int>(std::floor(c.z() / config.block_size_m))};
    blocks[b].push_back(c);
  }
  std::vector<ConvexPolytope> out;
  BlockDecomposer decomposer(config);
  for (auto& kv : blocks) {
    std::sort(kv.second.begin(), kv.second.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });  // deterministic order (unordered_set iteration is not)
    BlockDecomposer::Result r = decomposer.run(kv.second, blockLabel(kv.first));
    for (auto& p : r.polytopes) out.push_back(std::move(p));
  }
  return out;
}

}  // namespace aquanav
