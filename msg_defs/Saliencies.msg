# The learner's attention after an update, for a view like the paper's Fig. 2.
std_msgs/Header header
string robot
string strategy
uint32 interaction            # number of interactions done when this was computed
string update_source          # "self" or "partner"
Saliency[] objects
Saliency[] actions
