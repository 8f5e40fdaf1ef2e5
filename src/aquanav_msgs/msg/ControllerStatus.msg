# Progress of the waypoint controller (published with every Command).
Header header
# idle | following | goal_reached | stale_odometry
string state
# index of the current (target) waypoint; the segment followed is (index-1, index)
int32 waypoint_index
# number of waypoints of the path being followed
int32 waypoints
# true on the cycle a waypoint (or the goal) was reached
bool waypoint_reached
# the final waypoint was reached (the controller holds)
bool goal_reached
# header.stamp of the nav_msgs/Path being followed (identifies the plan)
time path_stamp
# distance from the vehicle to the final waypoint [m]
float64 distance_to_goal_m
# e_t, distance to the line between the previous and the current waypoint (paper eq. 4) [m]
float64 tracking_error_m
# progress along the current segment [0,1]
float64 progress
