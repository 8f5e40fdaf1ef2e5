<library path="lib/libaquanav_ros_nodelets">
  <class name="aquanav_ros/PlannerNodelet" type="aquanav_ros::PlannerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Plans on the known map (scene file); NavigateTo action, nav_msgs/Path, markers.</description>
  </class>
  <class name="aquanav_ros/ControllerNodelet" type="aquanav_ros::ControllerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Waypoint-seeking controller: path + odometry to aquanav_msgs/Command.</description>
  </class>
  <class name="aquanav_ros/SwimmerNodelet" type="aquanav_ros::SwimmerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Simulated Aqua2: integrates commands, publishes ground truth, IMU, depth, /clock.</description>
  </class>
  <class name="aquanav_ros/EstimatorNodelet" type="aquanav_ros::EstimatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Primitive dead-reckoning estimator: IMU, depth, expected speed to odometry.</description>
  </class>
  <class name="aquanav_ros/CameraNodelet" type="aquanav_ros::CameraNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Simulated front camera: ray-casts the ground-truth scene (movers included) to a PointCloud2 in the camera frame.</description>
  </class>
  <class name="aquanav_ros/MapNodelet" type="aquanav_ros::MapNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Online map: clouds + tf to an OctoMap history and an incremental convex-hull map; snapshots, hull markers, timing.</description>
  </class>
</library>
