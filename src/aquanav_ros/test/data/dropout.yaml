# Small open scene for the fault-injection rostests: one pillar between start and goal.
name: fault_tests
description: "8 m swim past one pillar; used by odom_dropout, goal_in_obstacle and preempt tests"
bounds:
  min: [-2.0, -4.0, -4.0]
  max: [10.0, 4.0, 0.0]
floor_z: -4.0
start: {position: [0.0, 0.0, -2.0], rpy_deg: [0, 0, 0]}
goal:  {position: [8.0, 0.0, -2.0]}
obstacles:
  - {name: pillar, type: cylinder, radius: 0.3, length: 4.0, position: [4.0, 0.0, -2.0]}
  - {name: block, type: box, size: [1.0, 1.0, 1.0], position: [4.0, 2.5, -2.0]}
