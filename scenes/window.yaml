# Paper Fig. 4 (left): two rooms separated by a wall whose window is the only passage.
#
# Geometry (map frame, z up, surface at z = 0, floor at z = -7):
#   * Room A is x in [-7, 1.85], room B is x in [2.15, 11]; both share the floor, a south wall
#     (y = -5) and an end wall each (x = -7, x = 11). The rooms are open to the north (+y): the
#     planning volume ends at y = 6 while the dividing wall runs on to y = 7, so nothing can
#     swim round its end.
#   * The dividing wall (0.3 m thick, centred on x = 2) reaches from below the floor to above the
#     surface, so the window is the only way from A to B. Window: y in [0.5, 5.0],
#     z in [-6.0, -1.5], i.e. 4.5 m x 4.5 m, centre (2, 2.75, -3.75).
#   * Gap check with d_min = 1.0 m: the body (0.65 x 0.45 x 0.13 m, bounding sphere radius 0.40 m)
#     needs 2 * (1.0 + 0.40) = 2.8 m in any attitude; the window leaves 4.5 - 2.8 = 1.7 m of
#     free centre positions in y and in z (2.6 m x 2.37 m when swimming level, nose first).
#   * Start and goal are at the same depth (z = -5) 12 m apart; the straight line between them
#     (y = -2) hits the wall 4.75 m to the side of and 1.25 m below the window centre, so an
#     optimiser initialised with the straight line is stuck against the wall.
name: window
description: "Two rooms, a wall with a 4.5 x 4.5 m window offset up and to the side (paper Fig. 4)"
surface_z: 0.0
floor_z: -7.0
bounds:
  min: [-7.0, -5.0, -7.0]
  max: [11.0, 6.0, 0.0]
planner:
  d_min: 1.0
start: {position: [-4.0, -2.0, -5.0], rpy_deg: [0, 0, 0]}
goal:  {position: [8.0, -2.0, -5.0], rpy_deg: [0, 0, 0]}
obstacles:
  # Dividing wall at x = 2 (x in [1.85, 2.15]) around the window, spanning y [-5.5, 7], z [-7.5, 0.5].
  - {name: wall_south_of_window, type: box, size: [0.3, 6.0, 8.0], position: [2.0, -2.5, -3.5]}
  - {name: wall_north_of_window, type: box, size: [0.3, 2.0, 8.0], position: [2.0, 6.0, -3.5]}
  - {name: wall_below_window,    type: box, size: [0.3, 4.5, 1.5], position: [2.0, 2.75, -6.75]}
  - {name: wall_above_window,    type: box, size: [0.3, 4.5, 2.0], position: [2.0, 2.75, -0.5]}
  # Room walls: south side (inner face y = -5) and the two end walls (inner faces x = -7, x = 11).
  - {name: south_wall,    type: box, size: [18.6, 0.3, 8.0], position: [2.0, -5.15, -3.5]}
  - {name: room_a_end,    type: box, size: [0.3, 12.5, 8.0], position: [-7.15, 0.75, -3.5]}
  - {name: room_b_end,    type: box, size: [0.3, 12.5, 8.0], position: [11.15, 0.75, -3.5]}
