# Paper Fig. 5 (b), deep pool (25 x 15 x 4 m): two vertical obstacles and one diagonal.
#
# Pool: walls = bounds x in [-12.5, 12.5], y in [-7.5, 7.5]; floor z = -4, surface 0; d_min 0.6 m.
#   * Two vertical pipes (r 0.1) at x = -4, y = +-1.75: 3.3 m between surfaces (2.0 m needed).
#   * A diagonal pipe (r 0.1) across the pool at x = 3, in the y-z plane, rising 15 deg from the
#     floor on the -y wall to the surface at the +y wall (z = -2 at y = 0). It blocks the
#     start-goal line (0.48 m below it): pass under it where it is high (+y side) or over it where
#     it is low (-y side), or at y = 0 under (z <= -2.8) / over (z >= -1.2).
#   * Start and goal at z = -2.5, 18 m apart.
name: pool_b
description: "Deep pool: two vertical pipes and a diagonal one (paper Fig. 5b)"
surface_z: 0.0
floor_z: -4.0
bounds:
  min: [-12.5, -7.5, -4.0]
  max: [12.5, 7.5, 0.0]
planner:
  d_min: 0.6
start: {position: [-9.0, 0.0, -2.5], rpy_deg: [0, 0, 0]}
goal:  {position: [9.0, 0.0, -2.5], rpy_deg: [0, 0, 0]}
obstacles:
  - {name: vertical_left,  type: cylinder, radius: 0.1, length: 4.4, position: [-4.0, 1.75, -2.0]}
  - {name: vertical_right, type: cylinder, radius: 0.1, length: 4.4, position: [-4.0, -1.75, -2.0]}
  # roll -75 deg: axis (0, cos 15, sin 15), i.e. 15 deg above the horizontal towards +y.
  - {name: diagonal,       type: cylinder, radius: 0.1, length: 16.0, position: [3.0, 0.0, -2.0], rpy_deg: [-75, 0, 0]}
