<!-- Closed-loop simulation on a scene (paper section III-D): the simulated swimmer (time source,
     /clock at `rate` x real time) + the vehicle pipeline, all in one nodelet manager.
     mode:=known plans on the scene's known map; mode:=online adds the simulated camera and the
     convex-hull map (online.launch) and the planner replans on the map's snapshots. -->
<launch>
  <arg name="scene" doc="scene file (docs/scene-format.md)"/>
  <arg name="mode" default="known" doc="known | online"/>
  <arg name="rate" default="1.0" doc="simulated seconds per wall second"/>
  <arg name="planner" default="" doc="empty = the planner nodelet's default (aquanav)"/>
  <arg name="odom_source" default="ground_truth" doc="ground_truth | estimator: odometry the controller follows"/>
  <arg name="planner_params" default="" doc="YAML file of planner parameters"/>
  <arg name="plan_on_start" default="" doc="plan to the scene goal without an action goal (empty = the default, false)"/>
  <arg name="time_limit_s" default="" doc="planning time limit [s] (empty = the default, 1 s)"/>
  <arg name="record" default="false" doc="record a bag"/>
  <arg name="bag" default="/tmp/aquanav_sim.bag" doc="bag file when record:=true"/>
  <arg name="rviz" default="false" doc="also start RViz"/>
  <arg name="map_known_floor_scene" default="$(arg scene)" doc="online: scene whose known floor the map does not map (online.launch); empty = map the floor (roslaunch drops an empty value on its command line: use map_known_floor_band_m:=0 there)"/>
  <arg name="map_known_floor_band_m" default="" doc="online: hits less than this above the known floor are not mapped; 0 = map the floor; empty = MapNodelet's default (known_floor_band_m) [m]"/>
  <arg name="manager" default="aquanav_manager"/>

  <param name="/use_sim_time" value="true"/>
  <param name="/aquanav/mode" value="$(arg mode)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true"/>

  <node pkg="nodelet" type="nodelet" name="swimmer" output="screen"
        args="load aquanav_ros/SwimmerNodelet $(arg manager) --no-bond">
    <param name="scene_file" value="$(arg scene)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="publish_tf" value="$(eval arg('odom_source') == 'ground_truth')"/>
  </node>

  <!-- The swimmer also publishes the static transforms map -> odom (identity: odom starts at the
       map origin, no drift correction in simulation) and base_link -> camera (front camera,
       optical frame: z forward, x right, y down; parameters camera_xyz_m, camera_rpy_rad). -->

  <include file="$(dirname)/vehicle.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="odom_topic" value="$(eval 'odom' if arg('odom_source') == 'ground_truth' else 'estimator/odom')"/>
    <arg name="estimator_tf" value="$(eval arg('odom_source') == 'estimator')"/>
    <arg name="planner_params" value="$(arg planner_params)"/>
    <arg name="plan_on_start" value="$(arg plan_on_start)"/>
    <arg name="time_limit_s" value="$(arg time_limit_s)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="max_path_age_s" value="$(eval '1.0' if arg('mode') == 'online' else '')"/>
  </include>

  <node if="$(arg record)" pkg="rosbag" type="record" name="recorder" output="log"
        args="-O $(arg bag) /clock /tf /tf_static /plan /plan_status /plan_markers /obstacles /trail
              /command /controller/status /ground_truth/odom /ground_truth/clearance /odom
              /estimator/odom /imu /depth /camera/points /map/hulls /navigate_to/goal
              /navigate_to/result /navigate_to/feedback"/>

  <include if="$(eval arg('mode') == 'online')" file="$(dirname)/online.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="map_known_floor_scene" value="$(arg map_known_floor_scene)"/>
    <arg name="map_known_floor_band_m" value="$(arg map_known_floor_band_m)"/>
  </include>

  <include if="$(arg rviz)" file="$(dirname)/rviz.launch"/>
</launch>
