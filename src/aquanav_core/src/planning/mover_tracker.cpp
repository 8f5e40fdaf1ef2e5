/**
 * @file mover_tracker.cpp
 * @brief Moving obstacles in the online map (see mover_tracker.h).
 */
#include "aquanav_core/planning/mover_tracker.h"

#include "aquanav_core/mapping/free_space_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

namespace aquanav {
namespace {

bool overlap(const Eigen::Vector3d& a_min, const Eigen::Vector3d& a_max,
             const Eigen::Vector3d& b_min, const Eigen::Vector3d& b_max, double grow_m) {
  return ((a_min.array() - grow_m) <= b_max.array()).all() &&
         ((b_min.array() - grow_m) <= a_max.array()).all();
}

/// Volume of the intersection of two boxes, each grown by grow_m [m^3].
double overlapVolume(const Eigen::Vector3d& a_min, const Eigen::Vector3d& a_max,
                     const Eigen::Vector3d& b_min, const Eigen::Vector3d& b_max, double grow_m) {
  const Eigen::Array3d lo = (a_min.array() - grow_m).max(b_min.array() - grow_m);
  const Eigen::Array3d hi = (a_max.array() + grow_m).min(b_max.array() + grow_m);
  const Eigen::Array3d side = (hi - lo).max(0.0);
  return side.prod();
}

int findRoot(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

void requirePositive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("MoverTrackerConfig.") + field +
                                ": must be > 0 and finite");
  }
}

void requireNonNegative(double value, const char* field) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("MoverTrackerConfig.") + field +
                                ": must be >= 0 and finite");
  }
}

/// True iff a box of this extent [m] is at most max_cross_m [m] across the main axis of the
/// velocity (the axis of its largest component).
bool narrowAcrossMotion(const Eigen::Vector3d& extent_m, const Eigen::Vector3d& velocity_mps,
                        double max_cross_m) {
  int main_axis = 0;
  velocity_mps.cwiseAbs().maxCoeff(&main_axis);
  for (int i = 0; i < 3; ++i) {
    if (i != main_axis && extent_m[i] > max_cross_m) return false;
  }
  return true;
}

/// Support of the box [lo, hi] along v: max over the box of v . x [m^2/s].
double supportAlong(const Eigen::Vector3d& v, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double support = 0.0;
  for (int i = 0; i < 3; ++i) support += v[i] * (v[i] >= 0.0 ? hi[i] : lo[i]);
  return support;
}

/// The water test's probe of a polytope reaching beyond front_then along v (supportAlong's
/// scale): the centre of its leading end (its vertices within voxel_m of the furthest one),
/// pulled voxel_m towards its centroid, inside the body and away from the hull's corners (grown
/// half a voxel beyond the surface, into the water in front). Empty when it does not reach
/// beyond or has no finite vertex.
std::optional<Eigen::Vector3d> leadingProbe(const ConvexPolytope& polytope, const Eigen::Vector3d& v,
                                            double front_then, double voxel_m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), lead = Eigen::Vector3d::Zero();
  double lead_support = -std::numeric_limits<double>::infinity();
  int count = 0;
  for (const auto& vertex : polytope.vertices_map) {
    if (!vertex.allFinite()) continue;
    c += vertex;
    ++count;
    lead_support = std::max(lead_support, v.dot(vertex));
  }
  if (count == 0 || !(lead_support > front_then)) return std::nullopt;
  c /= count;
  int leading = 0;
  for (const auto& vertex : polytope.vertices_map) {
    if (!vertex.allFinite() || v.dot(vertex) < lead_support - voxel_m * v.norm()) continue;
    lead += vertex;
    ++leading;
  }
  lead /= leading;
  const double to_centre = (c - lead).norm();
  return to_centre > 1e-9 ? lead + std::min(to_centre, voxel_m) / to_centre * (c - lead) : lead;
}

/// The peak velocity is held only against a front within this cosine of its direction [-].
constexpr double kPeakMinCosine = 0.7;
/// A front at least this fraction of the held peak speed refreshes the peak (rounding) [-].
constexpr double kPeakRefresh = 0.95;

}  // namespace

std::vector<Eigen::Vector3d> sweptVertices(const std::vector<Eigen::Vector3d>& vertices_map,
                                           const Eigen::Vector3d& displacement_m) {
  std::vector<Eigen::Vector3d> out = vertices_map;
  if (!displacement_m.allFinite() || displacement_m.norm() < 1e-9) return out;
  out.reserve(2 * vertices_map.size());
  for (const auto& v : vertices_map) out.push_back(v + displacement_m);
  return out;
}

std::vector<Eigen::Vector3d> grownVertices(const std::vector<Eigen::Vector3d>& vertices_map,
                                           double margin_m) {
  if (!(margin_m > 0.0)) return vertices_map;
  std::vector<Eigen::Vector3d> out;
  out.reserve(8 * vertices_map.size());
  for (const auto& v : vertices_map) {
    for (int c = 0; c < 8; ++c) {
      out.emplace_back(v.x() + ((c & 1) ? margin_m : -margin_m),
                       v.y() + ((c & 2) ? margin_m : -margin_m),
                       v.z() + ((c & 4) ? margin_m : -margin_m));
    }
  }
  return out;
}

MoverTracker::MoverTracker(const MoverTrackerConfig& config) : config_(config) {
  requireNonNegative(config.cluster_gap_m, "cluster_gap_m");
  requireNonNegative(config.gate_m, "gate_m");
  requirePositive(config.window_s, "window_s");
  requireNonNegative(config.min_history_s, "min_history_s");
  requireNonNegative(config.min_speed_mps, "min_speed_mps");
  requirePositive(config.max_speed_mps, "max_speed_mps");
  if (!(config.max_speed_mps > config.min_speed_mps)) {
    throw std::invalid_argument("MoverTrackerConfig.max_speed_mps: must exceed min_speed_mps");
  }
  requirePositive(config.max_cross_section_m, "max_cross_section_m");
  requireNonNegative(config.min_travel_m, "min_travel_m");
  if (!(config.max_vertical_fraction >= 0.0 && config.max_vertical_fraction <= 1.0)) {
    throw std::invalid_argument("MoverTrackerConfig.max_vertical_fraction: must be in [0, 1]");
  }
  requireNonNegative(config.horizon_s, "horizon_s");
  requireNonNegative(config.hold_s, "hold_s");
  requireNonNegative(config.peak_hold_s, "peak_hold_s");
  requireNonNegative(config.max_sweep_m, "max_sweep_m");
  requireNonNegative(config.unseen_spread, "unseen_spread");
  requireNonNegative(config.max_unseen_margin_m, "max_unseen_margin_m");
  if (!(config.min_free_front_fraction >= 0.0 && config.min_free_front_fraction <= 1.0)) {
    throw std::invalid_argument("MoverTrackerConfig.min_free_front_fraction: must be in [0, 1]");
  }
}

void MoverTracker::reset() {
  tracks_.clear();
  objects_.clear();
  free_history_.clear();
  last_t_s_ = -1e300;
}

std::size_t MoverTracker::moverCount() const {
  return static_cast<std::size_t>(std::count_if(
      objects_.begin(), objects_.end(), [](const TrackedObject& o) { return o.mover; }));
}

const std::vector<TrackedObject>& MoverTracker::update(
    double t_s, const std::vector<ConvexPolytope>& polytopes,
    std::shared_ptr<const FreeSpaceSnapshot> free_map) {
  if (!std::isfinite(t_s)) return objects_;
  if (t_s < last_t_s_) reset();  // time went backwards (simulation restart)
  last_t_s_ = t_s;
  // The free water of window_s ago (the oldest kept no later than that), for the water test.
  if (!free_map) {
    free_history_.clear();
  } else {
    free_history_.emplace_back(t_s, std::move(free_map));
    while (free_history_.size() > 1 && free_history_[1].first <= t_s - config_.window_s + 1e-9) {
      free_history_.pop_front();
    }
  }
  const FreeSpaceSnapshot* free_before =
      free_history_.empty() ? nullptr : free_history_.front().second.get();

  // 1. Objects: connected components of the polytopes' boxes grown by cluster_gap_m.
  const std::size_t n = polytopes.size();
  std::vector<Eigen::Vector3d> lo(n), hi(n);
  std::vector<bool> usable(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    lo[i] = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    hi[i] = -lo[i];
    for (const auto& v : polytopes[i].vertices_map) {
      if (!v.allFinite()) continue;
      lo[i] = lo[i].cwiseMin(v);
      hi[i] = hi[i].cwiseMax(v);
      usable[i] = true;
    }
  }
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!usable[j] || !overlap(lo[i], hi[i], lo[j], hi[j], config_.cluster_gap_m)) continue;
      const int a = findRoot(parent, static_cast<int>(i));
      const int b = findRoot(parent, static_cast<int>(j));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  std::vector<TrackedObject> objects;
  std::vector<int> object_of_root(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    const int root = findRoot(parent, static_cast<int>(i));
    int& k = object_of_root[static_cast<std::size_t>(root)];
    if (k < 0) {
      k = static_cast<int>(objects.size());
      objects.emplace_back();
      objects.back().min_map = lo[i];
      objects.back().max_map = hi[i];
    }
    TrackedObject& o = objects[static_cast<std::size_t>(k)];
    o.min_map = o.min_map.cwiseMin(lo[i]);
    o.max_map = o.max_map.cwiseMax(hi[i]);
    o.polytope_indices.push_back(i);
  }

  // 2. Tracks: the best-overlapping (gate-grown) previous track, each track taken at most once,
  // best pairs first.
  struct Pair {
    double score;
    std::size_t object;
    std::size_t track;
  };
  std::vector<Pair> pairs;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const Sample& last = tracks_[t].history.back();
      if (!overlap(objects[k].min_map, objects[k].max_map, last.min_map, last.max_map,
                   config_.gate_m)) {
        continue;
      }
      pairs.push_back({overlapVolume(objects[k].min_map, objects[k].max_map, last.min_map,
                                     last.max_map, config_.gate_m),
                       k, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.score > b.score || (a.score == b.score && a.track < b.track);
  });
  std::vector<int> track_of_object(objects.size(), -1);
  std::vector<bool> track_taken(tracks_.size(), false);
  // 2a. A (recent) mover's object that splits - the camera clears the middle of its trail, the
  // front and the rest of the trail become separate objects - continues as the piece at its
  // front: the piece reaching furthest along its velocity among those inside its last box.
  // Matched by overlap alone, the trail (the larger piece) kept the track and the front started
  // a new one without history, not a mover for seconds (in pool_diver online the diver swam
  // into the vehicle, which had planned past its front as if it were static).
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const Track& track = tracks_[t];
    const Eigen::Vector3d v = track.last_velocity_mps;
    if (!(t_s - track.last_mover_t_s <= config_.hold_s) || !(v.norm() > 0.0)) continue;
    // Its last box swept on along v since it was last seen moving (at most hold_s of travel,
    // not capped by max_sweep_m): where it can be by now (the map may publish nothing for
    // seconds while a diver is out of the camera's view, as in pool_diver online, and seen
    // again metres on it must still continue the track).
    const Sample& last = track.history.back();
    const Eigen::Vector3d d = v * std::min(std::max(0.0, t_s - track.last_mover_t_s), config_.hold_s);
    const Eigen::Vector3d reach_min = last.min_map.cwiseMin(last.min_map + d);
    const Eigen::Vector3d reach_max = last.max_map.cwiseMax(last.max_map + d);
    int best = -1;
    double best_reach = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < objects.size(); ++k) {
      if (track_of_object[k] >= 0 ||
          !overlap(objects[k].min_map, objects[k].max_map, reach_min, reach_max, 0.0)) {
        continue;
      }
      const double reach = supportAlong(v, objects[k].min_map, objects[k].max_map);
      if (reach > best_reach) {
        best_reach = reach;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) continue;
    track_of_object[static_cast<std::size_t>(best)] = static_cast<int>(t);
    track_taken[t] = true;
    // Its front seen again at least min_travel_m beyond where it was last seen, along v: the
    // mover is still there and swimming on, whatever the slope of the first samples (its reveal,
    // which classify() holds): the hold restarts (else a front seen again after a long gap is
    // dropped soon after, its hold counted from before the gap).
    if (best_reach - supportAlong(v, last.min_map, last.max_map) >=
        config_.min_travel_m * v.norm()) {
      tracks_[t].last_mover_t_s = t_s;
      tracks_[t].reacquired_t_s = t_s;
    }
  }
  for (const Pair& p : pairs) {
    if (track_of_object[p.object] >= 0 || track_taken[p.track]) continue;
    track_of_object[p.object] = static_cast<int>(p.track);
    track_taken[p.track] = true;
  }
  std::vector<Track> tracks;
  tracks.reserve(objects.size());
  for (std::size_t k = 0; k < objects.size(); ++k) {
    Track track;
    if (track_of_object[k] >= 0) {
      track = std::move(tracks_[static_cast<std::size_t>(track_of_object[k])]);
    } else {
      track.id = next_id_++;
      track.start_t_s = t_s;
      track.first = {t_s, objects[k].min_map, objects[k].max_map};
    }
    track.history.push_back({t_s, objects[k].min_map, objects[k].max_map});
    while (track.history.size() > 1 && track.history.front().t_s < t_s - config_.window_s - 1e-9) {
      track.history.pop_front();
    }
    objects[k].track_id = track.id;
    const TrackedObject& object = objects[k];
    const WaterTest front_in_seen_water = [&](const Eigen::Vector3d& v, const Sample& oldest) {
      if (!free_before || !(config_.min_free_front_fraction > 0.0)) return true;
      const double front_then = supportAlong(v, oldest.min_map, oldest.max_map);
      int beyond = 0, seen_free = 0;
      for (std::size_t i : object.polytope_indices) {
        const std::optional<Eigen::Vector3d> probe =
            leadingProbe(polytopes[i], v, front_then, free_before->resolution());
        if (!probe) continue;
        ++beyond;
        if (free_before->isFree(*probe)) ++seen_free;
      }
      return beyond > 0 && seen_free >= config_.min_free_front_fraction * beyond;
    };
    classify(track, objects[k], front_in_seen_water);
    tracks.push_back(std::move(track));
  }
  tracks_ = std::move(tracks);
  objects_ = std::move(objects);
  return objects_;
}

void MoverTracker::classify(Track& track, TrackedObject& object,
                            const WaterTest& front_in_seen_water) const {
  const auto& h = track.history;
  const double now_s = h.back().t_s;
  object.history_s = now_s - track.start_t_s;
  object.velocity_map_mps.setZero();
  object.stalled_s = 0.0;
  object.unseen_s = 0.0;
  object.mover = false;
  // Least-squares slopes of the box's min and max corners over the window.
  double st = 0.0, stt = 0.0;
  Eigen::Vector3d s_lo = Eigen::Vector3d::Zero(), st_lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d s_hi = Eigen::Vector3d::Zero(), st_hi = Eigen::Vector3d::Zero();
  int count = 0;
  for (const Sample& s : h) {
    const double t = s.t_s - now_s;
    st += t;
    stt += t * t;
    s_lo += s.min_map;
    st_lo += t * s.min_map;
    s_hi += s.max_map;
    st_hi += t * s.max_map;
    ++count;
  }
  // Hold: a recent mover whose front is not seen to advance keeps its last velocity while its
  // shape still qualifies (small across that velocity).
  const auto hold = [&]() {
    if (!(now_s - track.last_mover_t_s <= config_.hold_s)) return;
    const Eigen::Vector3d v = track.last_velocity_mps;
    if (!narrowAcrossMotion(object.max_map - object.min_map, v, config_.max_cross_section_m)) {
      return;
    }
    object.velocity_map_mps = v;
    object.stalled_s = now_s - track.peak_t_s;
    object.unseen_s = now_s - track.last_mover_t_s;
    object.mover = true;
  };
  if (count < 3) return hold();
  const double denom = count * stt - st * st;
  if (!(denom > 1e-12)) return hold();
  const Eigen::Vector3d v_lo = (count * st_lo - st * s_lo) / denom;
  const Eigen::Vector3d v_hi = (count * st_hi - st * s_hi) / denom;
  // The front: per axis, the face moving outwards faster (max face +, min face -).
  Eigen::Vector3d front = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const double out_hi = std::max(0.0, v_hi[i]), out_lo = std::max(0.0, -v_lo[i]);
    front[i] = out_hi >= out_lo ? out_hi : -out_lo;
  }
  object.velocity_map_mps = front;
  const double speed = front.norm();
  if (object.history_s < config_.min_history_s) return;
  if (!(speed >= config_.min_speed_mps)) return hold();  // stalled front
  // Too fast or too steep: a merge or a reveal, not a new body; a recent mover is held (its
  // front, seen again after a gap, is revealed fast and in odd directions, as in
  // pool_diver).
  if (speed > config_.max_speed_mps) return hold();
  if (std::abs(front.z()) > config_.max_vertical_fraction * speed) return hold();
  // Cross-section: the extent along the axes other than the main axis of the motion.
  if (!narrowAcrossMotion(object.max_map - object.min_map, front, config_.max_cross_section_m)) {
    return;
  }
  int main_axis = 0;
  front.cwiseAbs().maxCoeff(&main_axis);
  // Travel of the front since the track started (a small object revealed stops growing).
  const Sample& first = track.first;
  const double travel = front[main_axis] >= 0.0
                            ? object.max_map[main_axis] - first.max_map[main_axis]
                            : first.min_map[main_axis] - object.min_map[main_axis];
  object.mover = travel >= config_.min_travel_m;
  if (!object.mover) return hold();  // (a recent mover's front revealed backwards: held)
  // A front that only ever met unseen water is a surface being revealed (a recent mover, seen
  // again, is held).
  object.mover = front_in_seen_water(front, h.front());
  if (!object.mover) return hold();
  // Peak hold: a slower front within peak_hold_s of a faster one is a stall being averaged in
  // (the window mixes moving and stalled samples), not a slower body; the faster velocity is
  // kept until peak_hold_s has passed.
  // The hold (above) counts from the last time the front was seen moving at any mover speed;
  // before, it counted from the peak, and a diver seen moving 3.4 s before its object split was
  // dropped soon after its (earlier) peak (a contact in pool_diver online).
  // The peak is held for peak_hold_s only and only while the front keeps its direction: the
  // first seconds of a reveal grow the box sideways and backwards faster than the body swims,
  // and a faster velocity in another direction held for hold_s swept the diver the wrong way
  // (in pool_diver online a wrong velocity was held while the diver swam across it, and the
  // vehicle crossed in front of it: a contact).
  // Re-acquired (not seen moving for longer than window_s, still held): the new front's slope
  // is its reveal (in pool_diver, after a long time out of view, far slower than the diver
  // swims); the held velocity, seen over seconds before, restarts its peak hold. (Reveals
  // backwards, too fast or too steep are held above.)
  const double held_speed = track.last_velocity_mps.norm();
  if (held_speed > 0.0 && ((now_s - track.last_mover_t_s > config_.window_s &&
                            now_s - track.last_mover_t_s <= config_.hold_s) ||
                           now_s - track.reacquired_t_s <= config_.window_s)) {
    track.peak_t_s = now_s;
  }
  track.last_mover_t_s = now_s;
  const bool same_direction =
      front.dot(track.last_velocity_mps) >= kPeakMinCosine * speed * held_speed;
  if (now_s - track.peak_t_s > config_.peak_hold_s || speed >= kPeakRefresh * held_speed ||
      !same_direction) {
    track.peak_t_s = now_s;
    track.last_velocity_mps = front;
  } else {
    object.velocity_map_mps = track.last_velocity_mps;
    object.stalled_s = now_s - track.peak_t_s;
  }
}

std::size_t MoverTracker::sweptMoverCount() const {
  if (config_.horizon_s <= 0.0) return 0;
  // The hold is judged at snapshots only (see predict()): between them every held mover is
  // still swept.
  return static_cast<std::size_t>(
      std::count_if(objects_.begin(), objects_.end(), [&](const TrackedObject& o) {
        return o.mover && o.unseen_s <= config_.hold_s + 1e-9;
      }));
}

std::vector<ConvexPolytope> MoverTracker::predict(const std::vector<ConvexPolytope>& polytopes,
                                                  double horizon_scale, double now_s,
                                                  MoverVolume volume) const {
  std::vector<ConvexPolytope> out = polytopes;
  if (!(horizon_scale > 0.0) || config_.horizon_s <= 0.0) return out;
  const double since_update_s = std::isfinite(now_s) ? std::max(0.0, now_s - last_t_s_) : 0.0;
  std::vector<ConvexPolytope> seen;  // kAhead: the movers' polytopes as seen, appended
  for (const TrackedObject& o : objects_) {
    if (!o.mover) continue;
    // Expired only by a snapshot taken more than hold_s after the mover was last seen moving:
    // a map that does not change publishes no snapshot, and with no new observation the mover
    // is taken to go on (in pool_diver online the vehicle, routing round the diver's front,
    // turned nearly parallel to it and lost it from view; no snapshot for seconds, and a hold
    // expiring between snapshots let the plans cut through where it had gone: contacts).
    if (o.unseen_s > config_.hold_s + 1e-9) continue;  // too long: as seen
    const Eigen::Vector3d& v = o.velocity_map_mps;
    // Where it would be by now and then over the horizon: its travel since its front was last
    // seen moving at all (unseen, at most hold_s of it), then, capped at max_sweep_m, the
    // horizon and the time since the held (peak) velocity was seen before that. Before,
    // max_sweep_m capped the sum, so a diver unseen for more than ~5 s swam out of its own
    // prediction (in pool_diver online: unseen beside the vehicle, then a contact).
    // A front that is seen growing (unseen 0: also a pipe revealed along its axis, the known
    // false positive, seen in cluttered_online) keeps the capped sweep.
    const double unseen_s = std::min(o.unseen_s + since_update_s, config_.hold_s);
    const Eigen::Vector3d travel = v * unseen_s;
    Eigen::Vector3d ahead =
        v * (config_.horizon_s * horizon_scale + std::max(0.0, o.stalled_s - o.unseen_s));
    if (ahead.norm() > config_.max_sweep_m) ahead *= config_.max_sweep_m / ahead.norm();
    // kAhead: the sweep starts where it would be by now (the water it has swum through since
    // it was last seen moving is dropped); what the map shows of it stays, appended as seen (a
    // false mover, e.g. a pipe revealed along its axis, is a real obstacle there).
    const Eigen::Vector3d from =
        volume == MoverVolume::kAhead ? travel : Eigen::Vector3d::Zero().eval();
    const Eigen::Vector3d to = travel + ahead;
    // Out of view it may drift off its line: the volume grows by unseen_spread of the distance
    // travelled unseen on every side (at most max_unseen_margin_m; in pool_diver online its
    // front came back closer than the body waiting beside the volume after a long time unseen).
    const double margin_m =
        std::min(config_.max_unseen_margin_m, config_.unseen_spread * travel.norm());
    for (std::size_t i : o.polytope_indices) {
      if (i >= polytopes.size()) continue;
      std::vector<Eigen::Vector3d> start = polytopes[i].vertices_map;
      for (auto& p : start) p += from;
      out[i].vertices_map = sweptVertices(start, to - from);
      if (margin_m > 0.0) out[i].vertices_map = grownVertices(out[i].vertices_map, margin_m);
      if (from.norm() > 1e-9) {
        seen.push_back(polytopes[i]);
        seen.back().name += " (as seen)";
      }
    }
  }
  out.insert(out.end(), seen.begin(), seen.end());
  return out;
}

// ------------------------------------------------------------------ parameters by name
namespace {

// The one table of mover tracker parameters: names, units, meanings and allowed ranges (the
// field comments of mover_tracker.h say why).
const ParamTable<MoverTrackerConfig>& moverParams() {
  using C = MoverTrackerConfig;
  using R = ParamRange;
  static const ParamTable<C> params =
      ParamTable<C>("mover tracker")
          .real("mover_cluster_gap_m", &C::cluster_gap_m, "m",
                "polytopes whose boxes, grown by this, overlap belong to one object",
                R::atLeast(0))
          .real("mover_gate_m", &C::gate_m, "m",
                "an object continues a previous track whose box grown by this overlaps it",
                R::atLeast(0))
          .real("mover_window_s", &C::window_s, "s",
                "front velocity estimated over this much of a track's history", R::above(0))
          .real("mover_min_history_s", &C::min_history_s, "s",
                "a track needs at least this much history to be a mover", R::atLeast(0))
          .real("mover_min_speed_mps", &C::min_speed_mps, "m/s",
                "slowest mover: slower centres count as static (map jitter)", R::atLeast(0))
          .real("mover_max_speed_mps", &C::max_speed_mps, "m/s",
                "fastest mover: faster centre motion is a mismatch or a merge; above "
                "mover_min_speed_mps",
                R::above(0))
          .real("mover_max_cross_section_m", &C::max_cross_section_m, "m",
                "objects larger than this across the motion are never movers (surfaces, floors)",
                R::above(0))
          .real("mover_min_travel_m", &C::min_travel_m, "m",
                "a mover's front has advanced at least this far since its track started",
                R::atLeast(0))
          .real("mover_max_vertical_fraction", &C::max_vertical_fraction, "",
                "a mover's front moves mostly horizontally: |v_z| <= this times its speed",
                R::between(0, 1))
          .real("mover_horizon_s", &C::horizon_s, "s",
                "prediction horizon of the sweep; 0 = track but do not sweep", R::atLeast(0))
          .real("mover_hold_s", &C::hold_s, "s",
                "a mover no longer seen to advance stays a mover with its last velocity this long "
                "(a diver alongside or above the camera's view stays unseen for many seconds)",
                R::atLeast(0))
          .real("mover_peak_hold_s", &C::peak_hold_s, "s",
                "a slower front in the same direction within this time of a faster one keeps the "
                "faster velocity",
                R::atLeast(0))
          .real("mover_max_sweep_m", &C::max_sweep_m, "m",
                "longest predicted displacement over the horizon (a held mover's unseen travel "
                "comes on top)",
                R::atLeast(0))
          .real("mover_unseen_spread", &C::unseen_spread, "",
                "a held mover's predicted volume grows on every side by this fraction of its "
                "unseen travel",
                R::atLeast(0))
          .real("mover_max_unseen_margin_m", &C::max_unseen_margin_m, "m",
                "... by at most this much", R::atLeast(0))
          .real("mover_min_free_front_fraction", &C::min_free_front_fraction, "",
                "a mover's front advanced into water seen free: at least this fraction of its "
                "polytopes reaching beyond the front of window_s ago had their leading ends in "
                "observed-free water then; 0 = no test",
                R::between(0, 1));
  return params;
}

}  // namespace

std::vector<ParamInfo> moverTrackerParamInfo() { return moverParams().info(); }

void setMoverTrackerParam(MoverTrackerConfig& config, const std::string& name,
                          const std::string& value) {
  moverParams().set(config, name, value);
}

std::string getMoverTrackerParam(const MoverTrackerConfig& config, const std::string& name) {
  return moverParams().get(config, name);
}

bool isMoverTrackerParam(const std::string& name) { return moverParams().has(name); }

}  // namespace aquanav
