# Online failure mode: obstacles seen from below, with the route starting near the floor.
# The vehicle starts 0.8 m above the floor and its goal is high up beyond a row of pillars and a
# low wall. The camera, tilted 40 deg down, sees only 5 deg above the horizon: the pillars and
# the wall are seen from below, their tops and the water above them late. A plan that treats
# unknown water as free climbs over tops it has not seen; a safe vehicle commits only to water
# it has observed and pitches up to look before it climbs.
#
# Geometry: channel x in [-3, 27], y in [-5, 5], surface z = 0, floor z = -8; d_min 0.6 m.
#   x = 6    pillar_a on the axis (r 0.4, floor to z = -3.5)
#   x = 10   pillar_b, pillar_c at y = +-2.0 (r 0.4): 3.2 m gap on the axis
#   x = 14   pillar_d at y = -1.0 (r 0.4)
#   x = 18   a wall across the channel from the floor to z = -5.0 (0.4 m thick): over it
#            (z >= -4.34 for a level body) or not at all
# Start (0, 0, -7.2) facing +x, goal (24, 0, -2.5). Every gap is at least 2 (0.6 + 0.40) m.
name: pillars_from_below
description: "Pillars and a low wall seen from below, route from near the floor up to a high goal"
surface_z: 0.0
floor_z: -8.0
bounds:
  min: [-3.0, -5.0, -8.0]
  max: [27.0, 5.0, 0.0]
planner:
  d_min: 0.6
start: {position: [0.0, 0.0, -7.2], rpy_deg: [0, 0, 0]}
goal:  {position: [24.0, 0.0, -2.5]}
obstacles:
  - {name: pillar_a, type: cylinder, radius: 0.4, length: 4.5, position: [6.0, 0.0, -5.75]}
  - {name: pillar_b, type: cylinder, radius: 0.4, length: 4.5, position: [10.0, 2.0, -5.75]}
  - {name: pillar_c, type: cylinder, radius: 0.4, length: 4.5, position: [10.0, -2.0, -5.75]}
  - {name: pillar_d, type: cylinder, radius: 0.4, length: 4.5, position: [14.0, -1.0, -5.75]}
  - {name: low_wall, type: box, size: [0.4, 10.0, 3.0], position: [18.0, 0.0, -6.5]}
