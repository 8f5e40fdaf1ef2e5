# Outcome of one planning request (same fields as scripts/plan's JSON, docs/cli.md).
Header header
# a path was found AND passed the independent clearance check (PathValidator)
bool success
# empty on success, else a short cause
string reason
# planner name (aquanav, trajopt, bitrrt, rrtconnect, rrtstar, bitstar)
string planner
# planning wall time [ms]
float64 time_ms
# smallest body-obstacle distance along the swept path, from the validator [m]
float64 min_clearance_m
# clearance the plan was required to keep (D_min) [m]
float64 d_min_m
# number of waypoints, start and goal included
int32 waypoints
# warm-start corrections used (aquanav only)
int32 corrections
# polyline length through the waypoints [m]
float64 path_length_m
