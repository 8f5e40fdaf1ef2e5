# Small test scene: a row of pillars and a floor, goal attitude given, d_min overridden.
name: pillars
surface_z: 0.0
floor_z: -5.0
bounds:
  min: [-1.0, -3.0, -5.0]
  max: [9.0, 3.0, 0.0]
planner:
  d_min: 0.5
start: {position: [0.0, 0.0, -2.5], rpy_deg: [0, 0, 0]}
goal:  {position: [8.0, 0.0, -2.5], rpy_deg: [0, 0, 0]}
obstacles:
  - {name: pillar_1, type: cylinder, radius: 0.3, length: 6.0, position: [2.5, 0.0, -2.5]}
  - {name: pillar_2, type: cylinder, radius: 0.3, length: 6.0, position: [4.5, 1.2, -2.5]}
  - {name: pillar_3, type: cylinder, radius: 0.3, length: 6.0, position: [4.5, -1.2, -2.5]}
  - {name: ball, type: sphere, radius: 0.5, position: [6.5, 0.0, -2.5]}
