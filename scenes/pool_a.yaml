# Paper Fig. 5 (a), deep pool (25 x 15 x 4 m): two vertical obstacles and one horizontal; the
# vehicle passes between the vertical ones and over the horizontal one.
#
# Pool: the walls are the bounds x in [-12.5, 12.5], y in [-7.5, 7.5]; floor z = -4, surface 0.
# d_min = 0.6 m (PlannerConfig default); body bounding-sphere radius 0.40 m.
#   * Two vertical pipes (r 0.1) at x = -3, y = +-1.75: 3.3 m between surfaces, 2.0 m needed in
#     any attitude - the straight line passes between them with 1.65 - 0.225 = 1.4 m clearance.
#   * A horizontal pipe (r 0.1) across the whole pool at x = 3, z = -3.0: 0.9 m to the floor is
#     less than the 1.33 m a level body needs, so the only way is over it (body centre
#     z >= -2.235 level, >= -1.9 in any attitude; 2.9 m of water above the pipe).
#   * Start and goal at z = -2.6 (body 1.33 m above the floor), 18 m apart: the straight line
#     passes 0.3 m above the pipe top, so it is blocked and the vehicle has to climb ~0.4 m.
name: pool_a
description: "Deep pool: between two vertical pipes, over a horizontal one (paper Fig. 5a)"
surface_z: 0.0
floor_z: -4.0
bounds:
  min: [-12.5, -7.5, -4.0]
  max: [12.5, 7.5, 0.0]
planner:
  d_min: 0.6
start: {position: [-9.0, 0.0, -2.6], rpy_deg: [0, 0, 0]}
goal:  {position: [9.0, 0.0, -2.6], rpy_deg: [0, 0, 0]}
obstacles:
  - {name: vertical_left,  type: cylinder, radius: 0.1, length: 4.4, position: [-3.0, 1.75, -2.0]}
  - {name: vertical_right, type: cylinder, radius: 0.1, length: 4.4, position: [-3.0, -1.75, -2.0]}
  # roll 90 deg: axis along map y, spanning the pool's width.
  - {name: horizontal,     type: cylinder, radius: 0.1, length: 15.4, position: [3.0, 0.0, -3.0], rpy_deg: [90, 0, 0]}
