# The learner's answer to one interaction record.
# rejected false: the record is durable (journalled) and will not be lost.
# rejected true: the learner refused the record for good (reason names it by sequence and says
# why; a copy is kept aside beside the journal); sending it again would be refused again.
std_msgs/Header header
string robot
uint32 sequence
bool rejected
string reason
