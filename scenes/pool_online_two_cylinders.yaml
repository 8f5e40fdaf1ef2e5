# Paper Fig. 8: online navigation in the (deep) pool with two vertical cylinders between start
# and goal, discovered by the vehicle's camera on the way (scripts/sim --mode online).
#
# Pool: walls = bounds x in [-12.5, 12.5], y in [-7.5, 7.5]; floor z = -4, surface 0; d_min 0.6 m.
#   * Two vertical cylinders (r 0.2) 5 m apart along the start-goal line, offset 0.4 m to
#     opposite sides of it: each blocks the line (0.2 m from it), so the vehicle swerves right
#     then left. Lateral room between them: 0.8 m offset over 5 m, ample for the 2.0 m needed.
#   * Start and goal at z = -2 (mid-depth), 16 m apart.
name: pool_online_two_cylinders
description: "Deep pool: two vertical cylinders to find and avoid online (paper Fig. 8)"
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
  - {name: cylinder_1, type: cylinder, radius: 0.2, length: 4.4, position: [-2.5, 0.4, -2.0]}
  - {name: cylinder_2, type: cylinder, radius: 0.2, length: 4.4, position: [2.5, -0.4, -2.0]}
