# A motion primitive request for the dynamixel node.
string POKE=poke
string GRASP=grasp
string NECK=neck
string TORSO=torso
string HOME=home

std_msgs/Header header
uint32 id                     # echoed in ArmStatus; chosen by the requester
string primitive              # one of the constants above
string parameter              # poke speed or grasp width value, e.g. "very-fast", "small"
float32 angle                 # rad, for neck and torso
