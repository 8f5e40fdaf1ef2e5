# Small test scene of the OMPL baselines and aquanav_bench: two staggered walls, 3 m gaps.
name: two_walls
description: "two staggered walls; the path weaves left then right"
surface_z: 0.0
bounds:
  min: [-2.0, -4.0, -4.0]
  max: [12.0, 4.0, 0.0]
start: {position: [0.0, 0.0, -2.0], rpy_deg: [0, 0, 0]}
goal:  {position: [10.0, 0.0, -2.0]}
obstacles:
  - {name: wall_a, type: box, size: [0.4, 5.0, 5.0], position: [3.5, -1.5, -2.0]}
  - {name: wall_b, type: box, size: [0.4, 5.0, 5.0], position: [6.5, 1.5, -2.0]}
