"""The behaviour system of Sect. 3: the exploration state machine of one robot, without ROS.

A robot (learner or partner) observes the playground, approaches the chosen object, acts on it,
observes the outcome from the sound detector, returns home and updates its saliencies; in social
exploration the two robots take turns and the learner updates from the partner's demonstration.
The machine is event-driven: the node feeds it messages and the time, and executes what it
returns (velocities, arm actions, reports). See docs/behaviour.md.
"""

from playmates.errors import PlaymatesError


class BehaviourError(PlaymatesError):
    """A behaviour parameter, layout, session file or event is invalid (the message says which)."""


__all__ = ["BehaviourError"]
