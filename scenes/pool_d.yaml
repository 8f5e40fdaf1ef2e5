# Paper Fig. 5 (d), shallow pool (50 x 25 x 2 m): three vertical obstacles, a weave in the plane.
#
# Pool: walls = bounds x in [-25, 25], y in [-12.5, 12.5]; floor z = -2, surface 0; d_min 0.6 m.
# Vertical pipes need no depth to pass, so this set-up uses the shallow pool: with d_min from the
# floor and the body below the surface, a level body has its centre in z [-1.34, -0.07]
# (any attitude: [-1.0, -0.4]).
#   * Three vertical pipes (r 0.1) staggered 0.4 m to alternate sides of the start-goal line at
#     x = -6, 0, 6. Each is 0.3 m from the line (< 0.6 + 0.225 m), so the line is blocked and the
#     vehicle weaves: pass each one on the far side (e.g. y <= -0.53 at x = -6). Consecutive pipes
#     are 6 m apart and 0.8 m apart laterally: ample room (>= 2.0 m) for the body between them.
#   * Start and goal at z = -1.0, 30 m apart.
name: pool_d
description: "Shallow pool: weave between three vertical pipes (paper Fig. 5d)"
surface_z: 0.0
floor_z: -2.0
bounds:
  min: [-25.0, -12.5, -2.0]
  max: [25.0, 12.5, 0.0]
planner:
  d_min: 0.6
start: {position: [-15.0, 0.0, -1.0], rpy_deg: [0, 0, 0]}
goal:  {position: [15.0, 0.0, -1.0], rpy_deg: [0, 0, 0]}
obstacles:
  - {name: vertical_1, type: cylinder, radius: 0.1, length: 2.4, position: [-6.0, 0.4, -1.0]}
  - {name: vertical_2, type: cylinder, radius: 0.1, length: 2.4, position: [0.0, -0.4, -1.0]}
  - {name: vertical_3, type: cylinder, radius: 0.1, length: 2.4, position: [6.0, 0.4, -1.0]}
