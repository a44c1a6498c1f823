# Predictions for every object-action pair of the layout.
std_msgs/Header header
string robot
uint32 version                # the ModelState version they come from
Prediction[] predictions
