# The learner has made an interaction durable (journalled) and will not lose it.
std_msgs/Header header
string robot
uint32 sequence
