"""What the machine asks of a role: what to do next, and what to learn from an outcome.

The learner chooses by its exploration strategy (the most salient object and action, saliencies
updated by the rules of Table 6); the partner chooses by its demonstration policy (Table 7 and
the goal-demonstrating partner of Sect. 6.2). Both rule sets live in the learning core; the
adapters that bind them to this protocol are in playmates.behaviour.adapters.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol


@dataclass(frozen=True)
class Choice:
    """The interaction a role wants next."""

    object_id: str
    action_type: str  # "poke" or "grasp"
    parameters: Mapping[str, str] = field(hash=False)  # e.g. {"speed": "fast", "distance": "close"}
    demonstration: str = ""  # partner only: goal, action, object or negative
    #: what chose it, for the record: the strategy, or ``<switcher>:<strategy>`` (learner only)
    strategy: str = ""

    @property
    def primitive_parameter(self) -> str:
        """The value the arm needs: poke speed or grasp width."""
        return next((v for k, v in self.parameters.items() if k != "distance"), "")

    @property
    def distance(self) -> str:
        return self.parameters["distance"]

    def action_string(self) -> str:
        """``poke speed=fast distance=close`` (docs/architecture.md)."""
        items = sorted(self.parameters.items(), key=lambda kv: (kv[0] == "distance", kv[0]))
        return " ".join([self.action_type, *(f"{k}={v}" for k, v in items)])


Saliencies = tuple[tuple[tuple[str, str, float], ...], tuple[tuple[str, str, float], ...]]


class Role(Protocol):
    """A learner (strategy) or a partner (demonstration policy)."""

    kind: str  # "learner" or "partner"
    label: str  # the strategy, switcher or partner behaviour the role was configured with
    social: bool  # whether it takes turns with a partner

    def choose(self) -> Choice:
        """Return the next interaction (may draw from the role's random generator)."""

    def after_own(self, record: Mapping[str, Any]) -> Saliencies | None:
        """Learn from the robot's own completed interaction; return the saliencies, if any."""

    def after_partner(self, record: Mapping[str, Any]) -> Saliencies | None:
        """Learn from the partner's interaction; return the saliencies, if any."""

    def saliencies(self) -> Saliencies | None:
        """The current saliencies (objects, actions), or None for a role that has none."""

    def state(self) -> dict[str, Any]:
        """Everything needed to resume: saliencies, random generator state (JSON-able)."""

    def restore(self, state: Mapping[str, Any]) -> None:
        """Resume from :meth:`state`."""
