# Turn-taking between the two robots: "robot" hands the turn to "next_robot".
std_msgs/Header header
string robot
string next_robot
uint32 turn                   # strictly increasing; a repeated turn is a resend
uint32 last_sequence          # the sender's last interaction sequence in this turn
