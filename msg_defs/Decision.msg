# The answer to "make a sound": the pair the model is most confident will sound (Sect. 7.1.2).
std_msgs/Header header
string robot
uint32 version
bool valid                    # false when no model exists yet
string object_id
string action_type
diagnostic_msgs/KeyValue[] parameters
float32 confidence
