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


@st.composite
def layered_afs(draw: st.DrawFn, max_args: int = 12) -> AF:
    """Blocks of 1–4 arguments with random attacks (and a planted cycle) inside and
    attacks between blocks only from an earlier block to a later one: frameworks
    with a non-trivial condensation (chains and trees of strongly connected
    components, disconnected parts) for the SCC-recursive native search."""
    sizes = draw(st.lists(st.integers(1, 4), min_size=1, max_size=6))
    blocks: list[list[int]] = []
    n = 0
    for size in sizes:
        size = min(size, max_args - n)
        if size > 0:
            blocks.append(list(range(n, n + size)))
            n += size
    attacks: set[tuple[int, int]] = set()
    for block in blocks:
        member = st.sampled_from(block)
        attacks.update(draw(st.sets(st.tuples(member, member), max_size=2 * len(block))))
        if len(block) > 1 and draw(st.booleans()):
            attacks.update(zip(block, block[1:] + block[:1], strict=True))
    for i, later in enumerate(blocks[1:], start=1):
        earlier = st.sampled_from([a for block in blocks[:i] for a in block])
        attacks.update(draw(st.sets(st.tuples(earlier, st.sampled_from(later)), max_size=3)))
    names = [f"x{p}" for p in draw(st.permutations(range(n)))]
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


@settings(max_examples=300, deadline=None)
@given(fw=layered_afs())
def test_native_matches_oracle_on_layered_frameworks(fw: AF) -> None:
    """Every task for every argument: the pieces, their order, the conditioning on
    outside labels and the upstream closures of the constrained arguments."""
    check_tasks(fw, "native", sorted(fw.names))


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


@settings(max_examples=60, deadline=None)
@given(fw=afs(max_args=8), data=st.data())
def test_search_constraints_match_oracle(fw: AF, data: st.DataObject) -> None:
    """``Engine.search`` with ``include``/``exclude``/``escape`` on both engines: the
    oracle's extensions filtered by the same constraints (the escape sets are
    drawn preferred extensions, as in the counter-example loop)."""
    from reasoning import native
    from reasoning.asp import engine as asp

    args = sorted(fw.names)
    pick = st.frozensets(st.sampled_from(args), max_size=2) if args else st.just(frozenset())
    include, exclude = data.draw(pick), data.draw(pick)
    escape = data.draw(st.lists(st.sampled_from(oracle.extensions(fw, "PR")), max_size=2))
    for mode in ("CO", "ST"):
        expected = {
            e
            for e in oracle.extensions(fw, mode)
            if include <= e and not e & exclude and all(not e <= p for p in escape)
        }
        for engine in (native.ENGINE, asp.ENGINE):
            found = list(engine.search(fw, mode, include, exclude, escape))
            assert len(found) == len(set(found)) and set(found) == expected, (engine.name, mode)
