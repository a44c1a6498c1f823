"""The simulated hardware of Jimmy and Jenny: the playground, virtual servos, cameras, microphones.

The bridge stands in, at the lowest level, for everything physical: servos answer protocol 1.0
behind a pseudo-terminal (``playmates_sim.servos``), cameras and microphones publish what the
world renders and synthesises, and the world decides outcomes from what the servos physically
did. docs/sim.md describes it.
"""

from playmates.errors import PlaymatesError


class SimError(PlaymatesError):
    """Something the simulated hardware cannot do or a file it cannot use; says which and why."""


__all__ = ["SimError"]
