# Immutable snapshot of the online convex-hull map (aquanav::MapSnapshot, paper section III-B1),
# published by the map nodelet each time the map changes. Inside one nodelet manager it is passed
# as a shared_ptr<const ConvexHullMap> (no copy, no serialisation).
# header.frame_id: map frame; header.stamp: stamp of the last cloud integrated.
Header header
# aquanav::MapSnapshot::version: incremented by every map update that changed a block
uint64 version
# every polytope of every block
Polytope[] polytopes
# wall time of the map update (octomap insertion + hull rebuild) that produced this snapshot [ms]
float64 update_ms
# clouds integrated into the map so far
uint32 clouds_integrated
# observed-free water (aquanav::FreeSpaceSnapshot::toBinary: 8 x 8 x 8-voxel bit chunks of the free
# voxels and of the voxels holding returns); empty when the map keeps none
uint8[] free_space
# voxel edge of free_space [m]
float64 free_space_resolution_m
# depth of the returns' shadows that free_space holds (FreeSpaceMapConfig::surface_band_m), for display [m]
float64 free_space_band_m
