# The model's prediction for one object-action pair.
string object_id
string action                 # e.g. "poke speed=fast distance=close"
bool sound
float32 confidence            # the classifier's confidence that the pair makes a sound
