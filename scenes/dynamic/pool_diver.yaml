# Deep pool with a moving obstacle: a diver swimming back and forth across the vehicle's route
# (uses the `movers:` addition to the scene format, see include/aquanav_core/scene/scene.h).
# Kept out of scenes/*.yaml so that benchmarks over the static scenes do not pick it up; use it
# with `scripts/sim scenes/dynamic/pool_diver.yaml --mode online`.
#
# Pool: walls = bounds x in [-12.5, 12.5], y in [-7.5, 7.5]; floor z = -4, surface 0; d_min 0.6 m.
#   * One static vertical cylinder (r 0.2) at (-3, 0.4): 0.2 m from the start-goal line.
#   * The diver: a horizontal cylinder (r 0.3, 1.8 m long, axis along y) swimming at 0.3 m/s
#     between (2, -6, -2) and (2, 6, -2), there and back (loop), from t = 5 s. It crosses the
#     start-goal line (y = 0) at t = 25 s, 45 s, ...
#   * Start and goal at z = -2, 16 m apart.
name: pool_diver
description: "Deep pool, one pillar and a diver crossing the route (moving obstacle)"
surface_z: 0.0
floor_z: -4.0
bounds:
  min: [-12.5, -7.5, -4.0]
  max: [12.5, 7.5, 0.0]
planner:
  d_min: 0.6
start: {position: [-8.0, 0.0, -2.0], rpy_deg: [0, 0, 0]}
goal:  {position: [8.0, 0.0, -2.0], rpy_deg: [0, 0, 0]}
obstacles:
  - {name: pillar, type: cylinder, radius: 0.2, length: 4.4, position: [-3.0, 0.4, -2.0]}
movers:
  # roll 90 deg: the cylinder axis (local z) along map y, the diver's swimming direction.
  - {name: diver, type: cylinder, radius: 0.3, length: 1.8, rpy_deg: [90, 0, 0],
     waypoints: [[2.0, -6.0, -2.0], [2.0, 6.0, -2.0]], speed: 0.3, loop: true, start_time: 5.0}
