"""Expert knowledge that a person adds to a learner's KB framework (DESIGN.md).

The learners keep their working model in memory; arguments and attacks whose
source is ``expert`` in the learner's framework are read into an
:class:`ExpertKnowledge` overlay that takes part in every prediction until it
is retracted (``learners.persistence.attach`` keeps it in step with the KB).

* An expert argument with premises and a conclusion is a hypothesis
  ``premises → conclusion : weight`` (weight 1 when none is given, the weight
  the thesis gives the not-correctly rule, Eq. 2.11).  In ABL it joins the AF
  unit, where Eq. 2.15 applies to it as to every other hypothesis; in AABL it
  is a supporting node of its conclusion that fires whenever all its premises
  hold.
* An expert attack ``a → b`` joins the attack relation; ``b`` may be a learned
  hypothesis (ABL) or a supporting node (AABL).  Which arguments survive is the
  grounded extension computed by ``reasoning.grounded``.
* Any other expert argument is a plain argument that can attack.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class ExpertRule:
    """An expert hypothesis ``premises → conclusion : weight`` named ``name`` in the KB."""

    name: str
    premises: tuple[str, ...]
    conclusion: str
    weight: float = 1.0


@dataclass(frozen=True)
class ExpertKnowledge:
    """The expert arguments and attacks of one learner framework."""

    rules: tuple[ExpertRule, ...] = ()
    others: tuple[str, ...] = ()
    attacks: tuple[tuple[str, str], ...] = field(default=())

    def __bool__(self) -> bool:
        return bool(self.rules or self.others or self.attacks)

    @property
    def names(self) -> list[str]:
        """Every expert argument name."""
        return [r.name for r in self.rules] + list(self.others)
