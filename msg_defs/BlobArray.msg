# All blobs seen in one camera frame; header stamp and frame_id are the image's.
std_msgs/Header header
float32 neck_angle            # rad, the neck tilt used for the distance estimates
Blob[] blobs
