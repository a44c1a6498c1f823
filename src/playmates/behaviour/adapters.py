"""The two roles bound to the learning core: a learner by its strategy, a partner by its policy.

No update rule or demonstration rule is written here: the learner calls
playmates.strategies.Strategy (Table 6) or a playmates.switching.SwitchingStrategy (which picks
a Table 6 strategy per interaction) and playmates.attention.Saliencies, the partner calls
playmates.partner.PartnerBehaviour (Table 7, Sect. 6.2). This module only translates between
interaction records (plain dicts) and the core's objects, and keeps the random generator whose
state makes a restarted session continue the same random stream.

A switcher updates once per step, after the partner's demonstration, from both interactions
(the order of the simulation study): the learner's own outcome is taken in when it is decided,
and each choice carries the strategy that made it (``switch-sides:blind-imitation``) into the
interaction record's ``strategy``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from playmates.attention import Saliencies as CoreSaliencies
from playmates.behaviour import BehaviourError
from playmates.behaviour.roles import Choice, Saliencies
from playmates.domain import Domain, DomainError, Environment, Interaction
from playmates.partner import PartnerBehaviour
from playmates.strategies import Strategy
from playmates.switching import SwitchingStrategy


def interaction_of(record: Mapping[str, Any], who: str) -> Interaction:
    """The core's Interaction of a record: object id, action string, outcome."""
    params = record.get("parameters", {})
    action = " ".join([str(record["action_type"]), *(f"{k}={v}" for k, v in params.items())])
    return Interaction(str(record["object_id"]), action, bool(record["sound"]), who)


def _choice(obj_id: str, action: Any, demonstration: str = "", strategy: str = "") -> Choice:
    return Choice(obj_id, action.action_type, dict(action.parameters), demonstration, strategy)


def _rng_state(rng: np.random.Generator) -> dict[str, Any]:
    return rng.bit_generator.state


def _restore_rng(rng: np.random.Generator, state: Any) -> None:
    try:
        rng.bit_generator.state = state
    except (TypeError, ValueError, KeyError) as exc:
        raise BehaviourError(f"session file: bad random generator state ({exc})") from exc


class LearnerRole:
    """A learner exploring by one strategy of Table 6, or by a switcher choosing among them
    (build either with playmates.switching.make_strategy)."""

    kind = "learner"

    def __init__(self, strategy: Strategy | SwitchingStrategy, domain: Domain, layout: Iterable[str],
                 seed: int) -> None:
        self.strategy = strategy
        self.domain = domain
        self.layout = list(layout)
        for object_id in self.layout:
            try:
                domain.object_index(object_id)
            except DomainError as exc:
                raise BehaviourError(f"layout object {object_id!r} is not in the {domain.name} domain: {exc}") from exc
        self.rng = np.random.default_rng(seed)
        self.values = CoreSaliencies(domain)
        strategy.initialize(self.values, self.rng)

    @property
    def label(self) -> str:
        """The configured strategy or switcher (constant over a session)."""
        return self.strategy.name

    @property
    def switching(self) -> bool:
        return isinstance(self.strategy, SwitchingStrategy)

    @property
    def current(self) -> str:
        """What chooses the next interaction: the strategy, or ``<switcher>:<strategy>``."""
        return self.strategy.label if self.switching else self.strategy.name

    @property
    def social(self) -> bool:
        return self.strategy.social

    def choose(self) -> Choice:
        obj, action = self.values.select(self.rng, self.layout)
        return _choice(obj.id, action, strategy=self.current)

    def _update(self, **interaction: Interaction) -> Saliencies:
        try:
            self.strategy.update(self.values, self.rng, **interaction)
        except DomainError as exc:
            raise BehaviourError(f"cannot update the saliencies from {interaction}: {exc}") from exc
        return self.saliencies()

    def after_own(self, record: Mapping[str, Any]) -> Saliencies | None:
        # Table 6: non-social strategies update from the learner's previous interaction; the
        # social ones from the partner's, so the learner's own outcome leaves them unchanged.
        # A switcher takes the outcome in now and updates after the partner's turn.
        if self.switching:
            try:
                self.strategy.observe_own(interaction_of(record, "self"))
            except DomainError as exc:
                raise BehaviourError(f"cannot take in the interaction {dict(record)}: {exc}") from exc
            return None
        if self.social:
            return None
        return self._update(own=interaction_of(record, "self"))

    def after_partner(self, record: Mapping[str, Any]) -> Saliencies | None:
        if not self.social:
            return None
        return self._update(partner=interaction_of(record, "partner"))

    def saliencies(self) -> Saliencies:
        triples = self.values.triples()
        features = {f.name for f in self.domain.features}
        objects = tuple(t for t in triples if t[0] in features)
        actions = tuple(t for t in triples if t[0] not in features)
        return objects, actions

    def state(self) -> dict[str, Any]:
        out = {"saliencies": self.values.values.tolist(), "rng": _rng_state(self.rng)}
        if self.switching:
            out["switcher"] = self.strategy.state_json()
        return out

    def restore(self, state: Mapping[str, Any]) -> None:
        try:
            self.values = CoreSaliencies(self.domain, state["saliencies"])
        except (KeyError, DomainError) as exc:
            raise BehaviourError(f"session file: bad saliencies ({exc})") from exc
        if self.switching:
            try:
                self.strategy.restore_json(state["switcher"])
            except (KeyError, TypeError, DomainError) as exc:
                raise BehaviourError(f"session file: bad switcher state ({exc})") from exc
        _restore_rng(self.rng, state.get("rng"))


class PartnerRole:
    """A social partner demonstrating by a policy of Table 7 or the goal-only one of Sect. 6.2.

    ``environment`` is the scripted teacher's knowledge of which objects make a sound and which
    actions produce it; only the partner's demonstration policy gets it, never the learner.
    """

    kind = "partner"
    social = True

    def __init__(self, behaviour: PartnerBehaviour, environment: Environment, layout: Iterable[str],
                 seed: int) -> None:
        self.behaviour = behaviour
        self.environment = environment
        self.layout = list(layout)
        self.rng = np.random.default_rng(seed)
        try:
            present = np.zeros(environment.domain.n_objects, bool)
            for object_id in self.layout:
                present[environment.domain.object_index(object_id)] = True
            behaviour.check(environment, present)
        except DomainError as exc:
            raise BehaviourError(f"partner {behaviour.name!r} cannot demonstrate here: {exc}") from exc

    @property
    def label(self) -> str:
        return self.behaviour.name

    def choose(self) -> Choice:
        kind, obj, action = self.behaviour.demonstrate(self.environment, self.rng, self.layout)
        return _choice(obj.id, action, kind)

    def after_own(self, record: Mapping[str, Any]) -> None:
        return None

    def after_partner(self, record: Mapping[str, Any]) -> None:
        return None

    def saliencies(self) -> None:
        return None

    def state(self) -> dict[str, Any]:
        return {"rng": _rng_state(self.rng)}

    def restore(self, state: Mapping[str, Any]) -> None:
        _restore_rng(self.rng, state.get("rng"))
