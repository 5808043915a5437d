"""Explanations: every produced certificate verifies, tampered ones do not."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reasoning.api import acceptance
from reasoning.explanation import Explanation, ExplanationError, explain, verify
from reasoning.framework import AF
from reasoning.semantics import UnknownArgumentError, UnknownSemanticsError

CASES = [(s, m) for s in ("GR", "CO", "PR", "ST") for m in ("credulous", "skeptical")]


@st.composite
def afs(draw, max_args: int = 7) -> AF:
    n = draw(st.integers(1, max_args))
    names = [f"a{i}" for i in range(n)]
    pairs = st.tuples(st.sampled_from(names), st.sampled_from(names))
    return AF(names, draw(st.lists(pairs, max_size=2 * n)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(afs())
def test_every_explanation_verifies(af: AF) -> None:
    for semantics, mode in CASES:
        for a in af.names:
            e = explain(af, a, semantics, mode)
            verify(af, e)
            assert e.accepted == acceptance(af, a, semantics, mode).accepted
            json.loads(e.to_json())
            assert a in e.to_text()
            with pytest.raises(ExplanationError):
                verify(af, dataclasses.replace(e, accepted=not e.accepted))


def tamper(e: Explanation, **changes) -> Explanation:
    return dataclasses.replace(e, **changes)


def rejects(af: AF, e: Explanation) -> None:
    with pytest.raises(ExplanationError):
        verify(af, e)


CHAIN = AF(["a", "b", "c", "d", "e"], [("a", "b"), ("b", "c"), ("c", "d"), ("d", "e")])


def test_grounded_witness_and_dispute_tree() -> None:
    e = explain(CHAIN, "e")
    verify(CHAIN, e)
    assert e.kind == "strongly-admissible" and e.witness == {"a", "c", "e"}
    assert e.numbering == {"a": 1, "c": 2, "e": 3}
    tree = e.to_dict()["tree"]
    assert tree["proponent"] == "e" and tree["attacks"][0]["opponent"] == "d"
    assert tree["attacks"][0]["defeated_by"]["proponent"] == "c"
    rejects(CHAIN, tamper(e, numbering={"a": 1, "c": 3, "e": 3}))  # defender not earlier
    rejects(CHAIN, tamper(e, numbering={"a": 1, "c": 2, "e": 0}))
    rejects(CHAIN, tamper(e, defence={**e.defence, "e": {"d": "a"}}))  # a does not attack d
    rejects(CHAIN, tamper(e, defence={**e.defence, "e": {}}))  # attacker d left out
    rejects(CHAIN, tamper(e, witness=frozenset({"c", "e"})))


def test_self_defending_set_is_not_strongly_admissible() -> None:
    """{a} defends itself against b (a ↔ b), but only with itself: no numbering exists."""
    af = AF(["a", "b"], [("a", "b"), ("b", "a")])
    fake = Explanation(
        "a",
        "GR",
        "credulous",
        True,
        "strongly-admissible",
        witness=frozenset("a"),
        numbering={"a": 1},
        defence={"a": {"b": "a"}},
    )
    rejects(af, fake)
    assert explain(af, "a").kind == "grounded-undefended"


def test_grounded_rejection() -> None:
    e = explain(CHAIN, "d")
    verify(CHAIN, e)
    assert e.kind == "grounded-undefended" and e.attackers == ("c",)
    rejects(CHAIN, tamper(e, attackers=()))
    smaller = explain(CHAIN, "c")  # its witness {a, c} is not the whole grounded extension
    rejects(
        CHAIN,
        tamper(e, witness=smaller.witness, numbering=smaller.numbering, defence=smaller.defence),
    )


def test_refutation_of_odd_cycle() -> None:
    af = AF(["a", "b", "c", "d"], [("a", "b"), ("b", "c"), ("c", "a"), ("a", "d")])
    for semantics in ("PR", "CO", "ST"):
        e = explain(af, "a", semantics)
        verify(af, e)
        assert e.kind == "refutation" and not e.accepted
    root = explain(af, "a", "PR").refutation
    assert root is not None and root["rule"] == "defend"
    pruned = {**root, "branches": {}}
    rejects(af, tamper(explain(af, "a", "PR"), refutation=pruned))
    rejects(af, tamper(explain(af, "a", "PR"), refutation={"set": ["a"], "conflict": ["a", "a"]}))


def test_an_attack_nothing_answers_is_said_in_words() -> None:
    """a → b: {b} is attacked by a, which nothing attacks; the text says so instead of
    listing no branch to try."""
    af = AF(["a", "b"], [("a", "b")])
    e = explain(af, "b", "PR")
    verify(af, e)
    assert e.refutation == {"set": ["b"], "rule": "defend", "pivot": "a", "branches": {}}
    assert "{b}: a attacks the set; no argument attacks a, so nothing defends the set" in (
        e.to_text()
    )


def test_stable_cover_rule() -> None:
    """a ↔ b, b → c, c → c: {a} is admissible but no stable set exists (c is uncovered)."""
    af = AF(["a", "b", "c"], [("a", "b"), ("b", "a"), ("b", "c"), ("c", "c")])
    pr = explain(af, "a", "PR")
    assert pr.kind == "admissible" and pr.witness == {"a"}
    st_ = explain(af, "a", "ST")
    verify(af, st_)
    assert st_.kind == "refutation"
    as_pr = tamper(st_, semantics="PR")  # cover steps prove nothing about admissibility
    rejects(af, as_pr)


def test_credulous_and_skeptical_witnesses() -> None:
    af = AF(["a", "b", "c"], [("a", "b"), ("b", "a"), ("b", "c")])
    e = explain(af, "c", "PR")
    verify(af, e)
    assert e.kind == "admissible" and e.defence["c"] == {"b": "a"}
    rejects(af, tamper(e, witness=frozenset("c"), defence={"c": {"b": "a"}}))
    s = explain(af, "c", "ST")
    verify(af, s)
    assert s.kind == "stable"
    counter = explain(af, "a", "PR", "skeptical")
    verify(af, counter)
    assert counter.kind == "counter-extension" and counter.witness == {"b"}
    rejects(af, tamper(counter, maximality={}))
    rejects(af, tamper(counter, witness=frozenset(), maximality={}))  # {} is not preferred
    co = explain(af, "c", "CO", "skeptical")
    verify(af, co)
    assert co.kind == "counter-extension" and co.witness == frozenset()
    verify(af, tamper(co, witness=frozenset("b")))  # {b} is another complete counter-extension
    rejects(af, tamper(co, witness=frozenset("a")))  # {a} defends c, so it is not complete


def test_bad_input() -> None:
    with pytest.raises(UnknownSemanticsError):
        explain(CHAIN, "a", "SST")
    with pytest.raises(UnknownArgumentError):
        explain(CHAIN, "z")
    with pytest.raises(ValueError):
        explain(CHAIN, "a", "GR", "sometimes")


def test_the_package_names_the_function_whichever_module_came_first():
    """``reasoning``'s names load on first use; ``explain`` is the function even
    when its module, and every other, was imported before the name was asked for."""
    probe = (
        "import pkgutil, importlib, reasoning\n"
        "for m in pkgutil.iter_modules(reasoning.__path__):\n"
        "    importlib.import_module('reasoning.' + m.name)\n"
        "from reasoning import explain, AF, extensions\n"
        "assert all(getattr(reasoning, name) is not None for name in reasoning.__all__)\n"
        "print(callable(explain) and not isinstance(explain, type(reasoning)), AF.__name__,"
        " extensions.__module__)\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.stdout.split() == ["True", "AF", "reasoning.api"], done.stderr


def test_an_unknown_name_of_the_package_is_an_attribute_error():
    import reasoning

    with pytest.raises(AttributeError, match="no attribute 'explains'"):
        reasoning.explains  # noqa: B018


def test_skeptical_acceptance_without_any_stable_extension_says_it_is_vacuous() -> None:
    """1 → 2 → 3 → 1, 3 → 4, 4 → 4: no stable extension, so 4 is skeptically accepted."""
    af = AF(["1", "2", "3", "4"], [("1", "2"), ("2", "3"), ("3", "1"), ("3", "4"), ("4", "4")])
    e = explain(af, "4", "ST", "skeptical")
    verify(af, e)
    assert e.accepted and e.kind == "all-extensions" and e.extensions == ()
    text = e.to_text()
    assert "there is no stable extension" in text and "vacuously" in text
    rejects(af, tamper(e, accepted=False))


def test_skeptical_acceptance_in_every_extension_lists_them() -> None:
    """a ↔ b, a → c, b → c, c → d: d is in both preferred extensions, not grounded."""
    af = AF(["a", "b", "c", "d"], [("a", "b"), ("b", "a"), ("a", "c"), ("b", "c"), ("c", "d")])
    e = explain(af, "d", "PR", "skeptical")
    verify(af, e)
    assert e.kind == "all-extensions" and len(e.extensions) == 2
    assert "d is in each of the 2 preferred extensions:" in e.to_text()
    assert "vacuously" not in e.to_text()
