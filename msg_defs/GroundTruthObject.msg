# Simulated hardware only, for evaluation: one object of the world and its hidden property.
# No node under test subscribes to ground truth.
string id                     # e.g. "small-green"
string colour
string size
string shape                  # "sphere" or "cube"
float32 x                     # m, world frame of the layout (hw/playground.yaml)
float32 y
float32 diameter              # m
bool sound_maker              # the setting's hidden truth
