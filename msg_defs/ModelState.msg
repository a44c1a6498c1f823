# The learner's model after a training (Sect. 3.4), with its evaluation when ground truth exists.
std_msgs/Header header
string robot
string classifier             # e.g. "svm-linear-c1"
uint32 version                # increases with every training
uint32 examples               # training set size
uint32 positives              # examples that made a sound
bool trained                  # false before the first training
uint32 test_cases             # 0 when no ground truth is available
float32 recall                # NaN when not evaluated
float32 accuracy
float32 precision
float32 correct_decision      # 1 if "make a sound" picks a pair that sounds, else 0; NaN if unknown
