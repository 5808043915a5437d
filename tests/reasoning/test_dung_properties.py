"""Property tests: native and ASP engines against the brute-force oracle.

Random AFs of up to 12 arguments mix random attacks with planted cycles
(length 1 = self-attack, 2 = even, 3+ = odd or even); isolated arguments and
the empty framework arise naturally.  Every semantics, every task (EE, SE,
DC, DS, CE); witnesses are checked against the oracle's extension list.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reasoning import (
    AF,
    SEMANTICS,
    acceptance,
    accepted,
    count_extensions,
    extensions,
    oracle,
    some_extension,
)


@st.composite
def afs(draw: st.DrawFn, max_args: int = 12) -> AF:
    n = draw(st.integers(0, max_args))
    labels = draw(st.permutations(range(n)))
    names = [f"x{p}" for p in labels]
    if n == 0:
        return AF([])
    arg = st.integers(0, n - 1)
    attacks = set(draw(st.sets(st.tuples(arg, arg), max_size=2 * n + 2)))
    for cycle in draw(st.lists(st.lists(arg, min_size=1, max_size=5, unique=True), max_size=2)):
        attacks.update(zip(cycle, cycle[1:] + cycle[:1], strict=True))
    return AF(names, [(names[a], names[b]) for a, b in attacks])


def check_tasks(fw: AF, engine: str, arguments: list[str]) -> None:
    """EE, CE and SE for every semantics and DC/DS of ``arguments`` against the oracle."""
    for sem in SEMANTICS:
        expected = oracle.extensions(fw, sem)
        assert extensions(fw, sem, engine) == expected, sem
        assert count_extensions(fw, sem, engine) == len(expected), sem
        some = some_extension(fw, sem, engine)
        assert (some is None) if not expected else (some in expected), sem
        for a in arguments:
            cred = acceptance(fw, a, sem, "credulous", engine)
            assert cred.accepted == any(a in e for e in expected), (sem, a)
            assert cred.witness is None or (a in cred.witness and cred.witness in expected)
            skep = acceptance(fw, a, sem, "skeptical", engine)
            assert skep.accepted == all(a in e for e in expected), (sem, a)
            assert skep.witness is None or (a not in skep.witness and skep.witness in expected)
            assert accepted(fw, a, sem, "skeptical", engine) == skep.accepted


@settings(max_examples=400, deadline=None)
@given(fw=afs(), data=st.data())
def test_native_matches_oracle(fw: AF, data: st.DataObject) -> None:
    args = sorted(fw.names)
    some = data.draw(st.lists(st.sampled_from(args), max_size=4, unique=True)) if args else []
    check_tasks(fw, "native", some)


@settings(max_examples=100, deadline=None)
@given(fw=afs(), data=st.data())
def test_asp_matches_oracle(fw: AF, data: st.DataObject) -> None:
    args = sorted(fw.names)
    some = data.draw(st.lists(st.sampled_from(args), max_size=2, unique=True)) if args else []
    check_tasks(fw, "asp", some)


@settings(max_examples=60, deadline=None)
@given(fw=afs(max_args=9), data=st.data())
def test_crosscheck_agrees(fw: AF, data: st.DataObject) -> None:
    args = sorted(fw.names)
    some = data.draw(st.lists(st.sampled_from(args), max_size=1)) if args else []
    check_tasks(fw, "both", some)


@pytest.mark.parametrize("sem", list(SEMANTICS))
def test_every_argument_of_dense_frameworks(sem: str) -> None:
    """All arguments of a few fixed dense 10-argument AFs (complements the sampled ones)."""
    import random

    rng = random.Random(sem)
    for _ in range(3):
        names = [str(i) for i in range(10)]
        fw = AF(names, [(a, b) for a in names for b in names if rng.random() < 0.2])
        expected = oracle.extensions(fw, sem)
        for a in names:
            assert accepted(fw, a, sem) == any(a in e for e in expected)
            assert accepted(fw, a, sem, "skeptical") == all(a in e for e in expected)
