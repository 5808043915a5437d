"""Bipolar semantics: native and ASP engines against the brute-force oracle, thesis Fig. 2.3."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reasoning import bipolar
from reasoning.bipolar import BIPOLAR_SEMANTICS, attack_closure, bipolar_extensions
from reasoning.bipolar_oracle import closed_attacks, oracle_extensions
from reasoning.framework import BAF
from reasoning.semantics import CrosscheckError, UnknownSemanticsError

CODES = sorted(BIPOLAR_SEMANTICS)


@st.composite
def bafs(draw, max_args: int = 10) -> BAF:
    """Random BAFs with self-attacks, cycles of both relations and isolated arguments."""
    n = draw(st.integers(0, max_args))
    names = [f"a{i}" for i in range(n)]
    pairs = st.tuples(st.sampled_from(names), st.sampled_from(names)) if n else st.nothing()
    attacks = draw(st.lists(pairs, max_size=2 * n))
    supports = draw(st.lists(pairs, max_size=n))
    return BAF(names, attacks, supports)


SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(bafs())
def test_native_matches_oracle(baf: BAF) -> None:
    for code in CODES:
        assert bipolar_extensions(baf, code) == oracle_extensions(baf, code), code


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bafs(max_args=8))
def test_crosscheck_native_asp_oracle(baf: BAF) -> None:
    for code in CODES:
        assert bipolar_extensions(baf, code, engine="both") == oracle_extensions(baf, code), code


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bafs(max_args=12).filter(lambda b: len(b) >= 11))
def test_twelve_arguments(baf: BAF) -> None:
    for code in ("SPR", "CPR", "DST"):
        assert bipolar_extensions(baf, code) == oracle_extensions(baf, code), code


@SETTINGS
@given(bafs())
def test_closure_matches_rule_fixpoint(baf: BAF) -> None:
    assert attack_closure(baf).attacks == closed_attacks(baf)


@SETTINGS
@given(bafs(max_args=8))
def test_stable_extensions_are_preferred(baf: BAF) -> None:
    for stable, preferred in (("DST", "DPR"), ("CST", "CPR")):
        assert set(bipolar_extensions(baf, stable)) <= set(bipolar_extensions(baf, preferred))


def test_thesis_fig_2_3() -> None:
    """Thesis Fig. 2.3 (§2.2.2), reconstructed: the figure is not in the text.

    Stated facts: the admissible sets are exactly {}, {E}, {A,C,E}, {A,C,E,F};
    the preferred extension is {A,C,E,F}; "E attacks D which attacks C", "C
    defends A", "no argument attacks F".  Reconstruction: arguments A..F,
    attacks D→C, E→D, B→A, C→B; supports C→A, F→A.

    Derivation under the thesis admissibility (CAD: conflict-free, closed for
    R_sup, defends its members against direct attacks):
    - E is unattacked and supports nothing, so {E} is admissible.
    - C supports A, so C needs A; A is attacked by B, which only C attacks; C is
      attacked by D, which only E attacks: any set with A or C contains A, C, E.
      {A,C,E} has no internal attack and is closed, so it is admissible.
    - F supports A, so F needs A, C, E: {A,C,E,F} is admissible, {F} and
      {E,F} are not closed.
    - B is attacked by C and D by E; neither C nor E is attacked by anything B
      or D could enlist ({B,D} leaves D undefended against E), so no admissible
      set contains B or D.
    Hence exactly {}, {E}, {A,C,E}, {A,C,E,F}, and CPR = {A,C,E,F}.
    """
    baf = BAF(
        "ABCDEF",
        [("D", "C"), ("E", "D"), ("B", "A"), ("C", "B")],
        [("C", "A"), ("F", "A")],
    )
    expected = [set(), {"A", "C", "E"}, {"A", "C", "E", "F"}, {"E"}]
    for engine in ("native", "asp"):
        assert [set(e) for e in bipolar_extensions(baf, "CAD", engine=engine)] == expected
        assert bipolar_extensions(baf, "CPR", engine=engine) == [frozenset("ACEF")]
    # the figure's text facts, checked on the reconstruction itself
    assert ("E", "D") in baf.attacks and ("D", "C") in baf.attacks
    assert not baf.attackers("F")


def test_complex_attack_readings() -> None:
    """Boella et al. 2010, Fig. 1: supports a ⇒ b ⇒ c, attacks b → d, e → c.

    general: the supported attack a → d (a ⇒ b, b → d); no secondary attack,
    as neither c nor d supports anything.  deductive: a → d, plus the mediated
    attacks e → b and e → a (e attacks c, which b and a support).  necessary:
    the deductive reading of the reversed supports.
    """
    baf = BAF("abcde", [("b", "d"), ("e", "c")], [("a", "b"), ("b", "c")])
    direct = {("b", "d"), ("e", "c")}
    assert attack_closure(baf).attacks == direct | {("a", "d")}
    assert attack_closure(baf, "deductive").attacks == direct | {("a", "d"), ("e", "b"), ("e", "a")}
    # necessary = deductive on reversed supports (c ⇒ b ⇒ a read deductively)
    reversed_ = BAF("abcde", [("b", "d"), ("e", "c")], [("b", "a"), ("c", "b")])
    assert (
        attack_closure(baf, "necessary").attacks == attack_closure(reversed_, "deductive").attacks
    )
    with pytest.raises(ValueError):
        attack_closure(baf, "abstract")  # type: ignore[arg-type]


def test_safety_differs_from_conflict_freeness() -> None:
    """a attacks c, b supports c: {a, b} is d-admissible but not safe (2005, Def. 5)."""
    baf = BAF("abc", [("a", "c")], [("b", "c")])
    assert frozenset("ab") in bipolar_extensions(baf, "DAD")
    assert frozenset("ab") not in bipolar_extensions(baf, "SAD")


def test_empty_framework() -> None:
    for code in CODES:
        assert bipolar_extensions(BAF([]), code, engine="both") == [frozenset()]


def test_bad_input_and_disagreement(monkeypatch: pytest.MonkeyPatch) -> None:
    baf = BAF("ab", [("a", "b")], [])
    with pytest.raises(UnknownSemanticsError):
        bipolar_extensions(baf, "XPR")
    with pytest.raises(ValueError):
        bipolar_extensions(baf, "DAD", engine="sat")
    monkeypatch.setattr(bipolar, "_asp", lambda fw, code: [frozenset("b")])
    with pytest.raises(CrosscheckError):
        bipolar_extensions(baf, "DPR", engine="both")
