# One context-action-outcome record (Sect. 3.4): what a robot did to which object, and
# whether the sound detector heard a sound.
std_msgs/Header header        # stamp of the outcome
string robot                  # who acted, e.g. "jenny"
uint32 sequence               # per robot, starts at 1, no gaps
string object_id              # the object in the world's layout, e.g. "small-green"
diagnostic_msgs/KeyValue[] context     # perceived features, e.g. colour=green, size=small
string action_type            # "poke" or "grasp"
diagnostic_msgs/KeyValue[] parameters  # e.g. distance=close, speed=very-fast
bool sound                    # the outcome, from the sound detector
float32 sound_level           # dBFS of the detected event, NaN when silent
string strategy               # the exploration strategy or partner behaviour that chose it
string demonstration          # partner only: goal, action, object or negative; else ""
