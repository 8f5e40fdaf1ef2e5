# Test scene of aquanav_plan's cloud obstacles: a 4 x 3 m wall given only as points (x = 5),
# across the straight line from start to goal; the path must swim round it.
name: cloud_wall
surface_z: 0.0
bounds:
  min: [-1.0, -5.0, -4.0]
  max: [11.0, 5.0, 0.0]
start: {position: [0.0, 0.0, -2.0], rpy_deg: [0, 0, 0]}
goal:  {position: [10.0, 0.0, -2.0]}
obstacles:
  - {name: point_wall, type: cloud, file: clouds/wall.pcd}
