/**
 * @file ray_bvh.h
 * @brief Private: a small binary bounding-volume hierarchy of axis-aligned boxes for ray casting
 * (median split on the longest centroid axis, closest-hit traversal with slab tests; the
 * classic construction of e.g. Wald et al. 2007, "Ray tracing deformable scenes using dynamic
 * bounding volume hierarchies", section 3). Used by CameraModel over obstacles and triangles.
 */
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

namespace aquanav {
namespace detail {

/// Ray with the precomputed reciprocal direction of the slab test.
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  ///< unit
  Eigen::Vector3d inv_direction;
  Ray(const Eigen::Vector3d& o, const Eigen::Vector3d& d) : origin(o), direction(d) {
    for (int i = 0; i < 3; ++i) {
      inv_direction[i] = d[i] != 0.0 ? 1.0 / d[i] : std::numeric_limits<double>::infinity();
    }
  }
};

/// Slab test: true iff the ray enters the box before t_max (and after 0).
inline bool rayHitsBox(const Ray& ray, const Eigen::AlignedBox3d& box, double t_max) {
  double t0 = 0.0;
  double t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    double ta = (box.min()[i] - ray.origin[i]) * ray.inv_direction[i];
    double tb = (box.max()[i] - ray.origin[i]) * ray.inv_direction[i];
    if (std::isnan(ta) || std::isnan(tb)) {  // 0 * inf: origin on the slab plane, parallel ray
      if (ray.origin[i] < box.min()[i] || ray.origin[i] > box.max()[i]) return false;
      continue;
    }
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

class Bvh {
 public:
  /// Builds over primitive boxes (index i = primitive i). Leaves hold <= leaf_size primitives.
  void build(const std::vector<Eigen::AlignedBox3d>& boxes, int leaf_size = 4) {
    nodes_.clear();
    order_.resize(boxes.size());
    std::iota(order_.begin(), order_.end(), 0);
    if (boxes.empty()) return;
    boxes_ = &boxes;
    nodes_.reserve(2 * boxes.size() / std::max(1, leaf_size) + 2);
    buildRecursive(0, static_cast<int>(boxes.size()), leaf_size);
    boxes_ = nullptr;
  }

  bool empty() const { return nodes_.empty(); }
  const Eigen::AlignedBox3d& bounds() const { return nodes_.front().box; }

  /**
   * Closest-hit traversal: `hit(i, t_max)` tests primitive i and returns its hit distance
   * (or +inf); t_max shrinks as hits are found. Returns the closest hit distance.
   */
  template <class HitFn>
  double closestHit(const Ray& ray, double t_max, HitFn&& hit) const {
    if (nodes_.empty()) return std::numeric_limits<double>::infinity();
    double best = std::numeric_limits<double>::infinity();
    int stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (!rayHitsBox(ray, node.box, std::min(best, t_max))) continue;
      if (node.count > 0) {
        for (int k = node.first; k < node.first + node.count; ++k) {
          const double t = hit(order_[k], std::min(best, t_max));
          if (t < best) best = t;
        }
      } else {
        // Visit the nearer child first (pushed last) for earlier pruning.
        const int a = node.first;
        const int b = node.right;
        const double da = (nodes_[a].box.center() - ray.origin).dot(ray.direction);
        const double db = (nodes_[b].box.center() - ray.origin).dot(ray.direction);
        if (top + 2 > 64) continue;  // depth is log2(n); cannot happen for n < 2^60
        if (da < db) {
          stack[top++] = b;
          stack[top++] = a;
        } else {
          stack[top++] = a;
          stack[top++] = b;
        }
      }
    }
    return best <= t_max ? best : std::numeric_limits<double>::infinity();
  }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int first = 0;  ///< leaf: first index into order_; inner: index of the left child
    int count = 0;  ///< leaf: number of primitives; inner: 0
    int right = 0;  ///< inner: index of the right child
  };

  int buildRecursive(int begin, int end, int leaf_size) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Eigen::AlignedBox3d box;
    Eigen::AlignedBox3d centroids;
    for (int k = begin; k < end; ++k) {
      box.extend((*boxes_)[order_[k]]);
      centroids.extend((*boxes_)[order_[k]].center());
    }
    nodes_[index].box = box;
    if (end - begin <= leaf_size) {
      nodes_[index].first = begin;
      nodes_[index].count = end - begin;
      return index;
    }
    int axis = 0;
    centroids.sizes().maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int a, int b) {
                       return (*boxes_)[a].center()[axis] < (*boxes_)[b].center()[axis];
                     });
    const int left = buildRecursive(begin, mid, leaf_size);
    const int right = buildRecursive(mid, end, leaf_size);
    nodes_[index].first = left;
    nodes_[index].count = 0;
    nodes_[index].right = right;
    return index;
  }

  std::vector<Node> nodes_;
  std::vector<int> order_;
  const std::vector<Eigen::AlignedBox3d>* boxes_ = nullptr;
};

}  // namespace detail
}  // namespace aquanav
