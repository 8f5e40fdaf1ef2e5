<!-- RViz with AquaNav's display set: obstacles, plan, swept volumes, trail, goal, vehicle pose,
     camera point cloud (camera/points) and hull markers (map/hulls). -->
<launch>
  <arg name="config" default="$(dirname)/../rviz/aquanav.rviz"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="log"/>
</launch>
