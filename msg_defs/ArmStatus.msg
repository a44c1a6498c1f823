# Progress of an ArmAction.
uint8 STARTED=1
uint8 DONE=2
uint8 FAILED=3

std_msgs/Header header
uint32 id
string primitive
string parameter
uint8 state
string reason                 # why it failed, empty otherwise
