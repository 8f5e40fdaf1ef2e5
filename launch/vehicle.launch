<!-- AquaNav on the vehicle (paper Fig. 2): planner + waypoint controller + primitive estimator,
     loaded into one nodelet manager. Odometry for the controller comes from `odom_topic`:
     estimator/odom (primitive estimator), odom (simulator ground truth) or an external SVIn topic.
     Frames (REP-105): map -> odom comes from the localisation (identity without one; the simulator
     publishes it), odom -> base_link from the estimator (estimator_tf) or the odometry source,
     base_link -> camera from the vehicle's description / camera driver. -->
<launch>
  <arg name="scene" doc="scene file of the known map (docs/scene-format.md)"/>
  <arg name="planner" default="" doc="aquanav | trajopt | bitrrt | rrtconnect | rrtstar | bitstar; empty = PlannerNodelet's default (aquanav)"/>
  <arg name="odom_topic" default="estimator/odom" doc="odometry the controller follows"/>
  <arg name="estimator" default="true" doc="run the primitive estimator"/>
  <arg name="estimator_tf" default="true" doc="the estimator publishes tf odom -> base_link"/>
  <arg name="planner_params" default="" doc="YAML file of planner parameters (PlannerConfig names)"/>
  <arg name="plan_on_start" default="" doc="plan to the scene goal once the scene is loaded (empty = the default, false)"/>
  <arg name="time_limit_s" default="" doc="planning time limit [s] (empty = the default, 1 s)"/>
  <arg name="max_path_age_s" default="" doc="controller holds when the plan is neither replaced nor confirmed (plan_status) for this long [s]; 0 = off (the default when empty); 1.0 when replanning online"/>
  <arg name="manager" default="aquanav_manager"/>
  <arg name="start_manager" default="true" doc="false when an enclosing launch file starts it"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="screen" required="true"/>

  <!-- Every nodelet is loaded with no bond (here, online.launch, sim.launch): with bonds, the
       nodelet manager of Debian 12's nodelet aborted on every shutdown of the goal_in_obstacle
       rostest (boost::lock_error in ~Loader flushing a bond callback into a Loader being
       destroyed, cf. ros/nodelet_core#99). Without one, killing a single loader process does not
       unload its nodelet: restart the whole launch, or call ~unload_nodelet on the manager. -->
  <node pkg="nodelet" type="nodelet" name="planner" output="screen"
        args="load aquanav_ros/PlannerNodelet $(arg manager) --no-bond">
    <param name="scene_file" value="$(arg scene)"/>
    <param if="$(eval arg('planner') != '')" name="planner" value="$(arg planner)"/>
    <param if="$(eval arg('plan_on_start') != '')" name="plan_on_start" value="$(arg plan_on_start)"/>
    <param if="$(eval arg('time_limit_s') != '')" name="time_limit_s" value="$(arg time_limit_s)"/>
    <rosparam if="$(eval arg('planner_params') != '')" command="load" file="$(arg planner_params)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="controller" output="screen"
        args="load aquanav_ros/ControllerNodelet $(arg manager) --no-bond">
    <param name="odom_topic" value="$(arg odom_topic)"/>
    <param if="$(eval arg('max_path_age_s') != '')" name="max_path_age_s" value="$(arg max_path_age_s)"/>
  </node>

  <node if="$(arg estimator)" pkg="nodelet" type="nodelet" name="estimator" output="screen"
        args="load aquanav_ros/EstimatorNodelet $(arg manager) --no-bond">
    <param name="scene_file" value="$(arg scene)"/>
    <param name="publish_tf" value="$(arg estimator_tf)"/>
  </node>
</launch>
