# Simulated hardware only, for evaluation: what a robot physically executed on an object, as
# the world measured and classified it, and whether the object sounded. A motion that reached
# no object (a sweep through air, a grasp of nothing) has object_id "" and no distance.
std_msgs/Header header        # stamp of the contact (poke) or of the end of the closing sweep (grasp)
string robot
string object_id
string action_type            # "poke" or "grasp"
diagnostic_msgs/KeyValue[] parameters   # the classification, e.g. distance=close, speed=fast
string action                 # the same as an action string, e.g. "poke speed=fast distance=close"
float32 measured_distance     # m, object centre to the base front at contact; NaN for a miss
float32 measured_speed        # rad/s, peak speed of the poking shoulder; NaN for a grasp
float32 measured_width        # m, hand gap at the end of the closing sweep; NaN for a poke
bool sound_maker
bool sound                    # the environment's rule applied to the executed action
