# Paper Fig. 5 (c), deep pool (25 x 15 x 4 m): three horizontal obstacles at alternating depths;
# the vehicle passes under the first, over the second and under the third (vertical gaps).
#
# Pool: walls = bounds x in [-12.5, 12.5], y in [-7.5, 7.5]; floor z = -4, surface 0; d_min 0.6 m.
# The obstacles are large horizontal culvert pipes (r 0.6) across the whole pool width:
#   * high_1 (x = -5) and high_3 (x = 5), axis at z = -1.2, occupy z in [-1.8, -0.6]. Over them:
#     at most 0.6 - 0.13 = 0.47 m between the pipe top and a body below the surface (< d_min), so
#     closed. Under them: 2.2 m to the floor; a level body fits with its centre in [-3.34, -2.47],
#     any attitude fits in [-3.0, -2.8].
#   * low_2 (x = 0), axis at z = -2.8, occupies z in [-3.4, -2.2]. Under it: 0.6 m to the floor,
#     closed. Over it: 2.2 m to the surface (centre z >= -1.54 level).
#   * The pipes overlap in depth by 0.4 m (-2.2 vs -1.8), so no constant depth passes all three:
#     the path must climb ~1 m between high_1 and low_2 and dive again before high_3
#     (3.8 m horizontal clearance between consecutive pipes).
#   * Start and goal at z = -2.5, 20 m apart; the straight line clears the high pipes by 0.64 m
#     but runs 0.3 m below the top of low_2.
name: pool_c
description: "Deep pool: under / over / under three horizontal pipes (paper Fig. 5c)"
surface_z: 0.0
floor_z: -4.0
bounds:
  min: [-12.5, -7.5, -4.0]
  max: [12.5, 7.5, 0.0]
planner:
  d_min: 0.6
start: {position: [-10.0, 0.0, -2.5], rpy_deg: [0, 0, 0]}
goal:  {position: [10.0, 0.0, -2.5], rpy_deg: [0, 0, 0]}
obstacles:
  # roll 90 deg: axis along map y, across the pool.
  - {name: high_1, type: cylinder, radius: 0.6, length: 15.4, position: [-5.0, 0.0, -1.2], rpy_deg: [90, 0, 0]}
  - {name: low_2,  type: cylinder, radius: 0.6, length: 15.4, position: [0.0, 0.0, -2.8], rpy_deg: [90, 0, 0]}
  - {name: high_3, type: cylinder, radius: 0.6, length: 15.4, position: [5.0, 0.0, -1.2], rpy_deg: [90, 0, 0]}
