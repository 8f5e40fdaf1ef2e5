<!-- Online navigation in unknown space (paper sections III-B1, IV-B): the simulated front camera
     and the convex-hull map, loaded into the manager of sim.launch (mode:=online). The planner
     (vehicle.launch) switches to the map's snapshots through /aquanav/mode = online.
     camera/points (PointCloud2, camera frame) -> map nodelet -> map/snapshot (ConvexHullMap,
     zero-copy in the manager), map/hulls (markers), map/update_ms. Any SVIn-style cloud on
     camera/points (with tf to the map frame) can replace the simulated camera (camera:=false).
     Arguments left empty keep the nodelets' defaults (docs/parameters.md: CameraNodelet, MapNodelet). -->
<launch>
  <arg name="scene" doc="scene file: the ground truth the camera sees"/>
  <arg name="manager" default="aquanav_manager"/>
  <arg name="camera" default="true" doc="run the simulated camera"/>
  <arg name="camera_rate_hz" default="" doc="capture rate, simulated time [Hz]"/>
  <arg name="cols" default="" doc="rays per image row"/>
  <arg name="rows" default="" doc="rays per image column"/>
  <arg name="range_max_m" default=""/>
  <arg name="range_noise_sigma_m" default=""/>
  <arg name="dropout_probability" default=""/>
  <arg name="features_only" default="" doc="sparse SVIn-like feature cloud"/>
  <arg name="max_points_per_cloud" default=""/>
  <arg name="map_rebuild_threads" default="" doc="threads rebuilding the map's blocks (ConvexHullMapConfig rebuild_threads)"/>
  <arg name="map_known_floor_scene" default="$(arg scene)" doc="scene whose floor_z the planner knows: hits on that floor are free rays only, not mapped; empty = map the floor"/>
  <arg name="map_known_floor_band_m" default="" doc="hits less than this above the known floor are not mapped (0 = off) [m]"/>
  <arg name="map_covered_deferral" default="" doc="updates a block whose new voxels its hulls cover may wait (ConvexHullMapConfig rebuild_covered_max_deferred_updates; 0 = off)"/>

  <node if="$(arg camera)" pkg="nodelet" type="nodelet" name="camera" output="screen"
        args="load aquanav_ros/CameraNodelet $(arg manager) --no-bond">
    <param name="scene_file" value="$(arg scene)"/>
    <param if="$(eval arg('camera_rate_hz') != '')" name="rate_hz" value="$(arg camera_rate_hz)"/>
    <param if="$(eval arg('cols') != '')" name="cols" value="$(arg cols)"/>
    <param if="$(eval arg('rows') != '')" name="rows" value="$(arg rows)"/>
    <param if="$(eval arg('range_max_m') != '')" name="range_max_m" value="$(arg range_max_m)"/>
    <param if="$(eval arg('range_noise_sigma_m') != '')" name="range_noise_sigma_m" value="$(arg range_noise_sigma_m)"/>
    <param if="$(eval arg('dropout_probability') != '')" name="dropout_probability" value="$(arg dropout_probability)"/>
    <param if="$(eval arg('features_only') != '')" name="features_only" value="$(arg features_only)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="map" output="screen"
        args="load aquanav_ros/MapNodelet $(arg manager) --no-bond">
    <param if="$(eval arg('max_points_per_cloud') != '')" name="max_points_per_cloud" value="$(arg max_points_per_cloud)"/>
    <param if="$(eval arg('range_max_m') != '')" name="max_range_m" value="$(arg range_max_m)"/>
    <param name="scene_file" value="$(arg map_known_floor_scene)"/>
    <param if="$(eval arg('map_known_floor_band_m') != '')" name="known_floor_band_m" value="$(arg map_known_floor_band_m)"/>
    <param if="$(eval arg('map_rebuild_threads') != '')" name="rebuild_threads" value="$(arg map_rebuild_threads)"/>
    <param if="$(eval arg('map_covered_deferral') != '')" name="rebuild_covered_max_deferred_updates" value="$(arg map_covered_deferral)"/>
  </node>
</launch>
