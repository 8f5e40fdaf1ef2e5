# One convex polytope of the online convex-hull map (aquanav::ConvexPolytope): the obstacle is the
# convex hull of `vertices`, map frame (frame of the enclosing ConvexHullMap's header) [m].
string name
geometry_msgs/Point[] vertices
