# Simulated hardware only, for evaluation: the object table of the running setting.
std_msgs/Header header
string setting                # e.g. "act50-obj50"
string description
string sounding_actions       # the setting's rule in words, e.g. "[{action_type: poke}]"
GroundTruthObject[] objects
