# The behaviour FSM's state, published on every transition.
std_msgs/Header header
string robot
string role                   # "learner" or "partner"
string state                  # observe, approach, act, observe_outcome, return, update, observe_partner, wait_turn, done, failed
string previous_state
uint32 interaction            # interactions completed so far
uint32 budget                 # interactions planned
string target_object
string target_action          # e.g. "poke speed=fast distance=close"
string failure                # named failure of the last transition, empty when none
string detail
