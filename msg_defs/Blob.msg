# One colour blob: a connected region of the image that matches a colour template.
string colour                 # template name, e.g. "green"
string size_class             # "small", "large" or "" when the area fits no class
float32 centroid_x            # pixels, image coordinates (x right)
float32 centroid_y            # pixels, image coordinates (y down)
uint32 area                   # pixels
int32 bbox_x                  # bounding box, pixels
int32 bbox_y
int32 bbox_width
int32 bbox_height
float32 bearing               # rad, left of the optical axis is positive (REP 103)
float32 distance              # m along the floor from the robot base; NaN when unknown
