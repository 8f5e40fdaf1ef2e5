# Autopilot command <v, h, d, o> of the waypoint-seeking controller
# (Xanthidis et al., ICRA 2020, section III-D). Frame of d and o: header.frame_id (map).
Header header
# v: forward speed along the body x axis [m/s]
float64 forward_speed_mps
# h: heave, vertical speed along map +z (up) [m/s]
float64 heave_mps
# d: desired depth as the map-frame z of the body origin [m]. z is UP (REP-103), so underwater
# is z < surface_z and deeper is MORE NEGATIVE (this is not a positive depth below the surface).
float64 depth_m
# o: desired orientation of the body in the map frame
geometry_msgs/Quaternion orientation
# true: hold (zero speed, keep depth_m and orientation): goal reached, stale odometry, no path
bool hold
