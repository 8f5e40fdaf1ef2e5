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
