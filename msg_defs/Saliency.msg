# The saliency of one feature value or action parameter value (Sect. 3.5).
string attribute              # e.g. "colour", "poke.speed", "action_type"
string value                  # e.g. "green", "very-fast", "grasp"
float32 saliency              # in [0, 1]
