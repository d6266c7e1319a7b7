# Deviation of the vehicle from the predetermined path (eqs. 13-15 of the paper).
# header.stamp is the stamp of the odometry it was computed from.
uint8 SEGMENT_LINE=0
uint8 SEGMENT_ARC=1

std_msgs/Header header

float64 e                # signed trajectory deviation, m (positive left of the path)
float64 alpha            # heading deviation, rad, wrapped to [-pi, pi]
float64 delta_theta      # turning angle swept on the current arc, rad (0 on lines)
uint32 segment_index     # index of the current path segment
uint8 segment_type       # SEGMENT_LINE or SEGMENT_ARC
float64 radius           # signed turning radius R of the segment, m (positive left turn, 0 on lines)
float64 nominal_ratio    # nominal track speed ratio of the segment, dimensionless
float64 progress         # distance travelled along the path, m
float64 path_length      # total path length, m
bool finished            # true once the end of the path is reached
float64 radius_ahead     # signed radius of the segment preview_distance ahead along the path, m (0 on lines)
