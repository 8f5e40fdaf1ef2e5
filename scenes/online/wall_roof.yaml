# Online failure mode: a wall with a roof beyond it. The vehicle must climb over a wall across
# the channel; right behind the wall a roof spans the channel, so the climb ends under it. The
# camera, tilted 40 deg down, does not see the roof while the vehicle climbs the wall: a plan
# that treats unknown water as free climbs into it. A safe vehicle looks up before it climbs
# and commits only to water it has observed.
#
# Geometry: channel x in [-3, 25], y in [-5, 5], surface z = 0, floor z = -8; d_min 0.6 m.
#   x = 8        wall from the floor to z = -3.5 (0.4 m thick), the whole width: over it
#                (z >= -2.84 for a level body)
#   x in [9, 15] roof 0.3 m thick, its underside at z = -1.8, the whole width: between the wall
#                top and the roof there are 1.7 m (2 x 0.6 + 0.13 = 1.33 m needed)
# Start (0, 0, -6) facing +x, goal (20, 0, -6).
name: wall_roof
description: "A wall to climb over with a roof right behind it"
surface_z: 0.0
floor_z: -8.0
bounds:
  min: [-3.0, -5.0, -8.0]
  max: [25.0, 5.0, 0.0]
planner:
  d_min: 0.6
start: {position: [0.0, 0.0, -6.0], rpy_deg: [0, 0, 0]}
goal:  {position: [20.0, 0.0, -6.0]}
obstacles:
  - {name: wall, type: box, size: [0.4, 10.0, 4.5], position: [8.0, 0.0, -5.75]}
  - {name: roof, type: box, size: [6.0, 10.0, 0.3], position: [12.0, 0.0, -1.65]}
