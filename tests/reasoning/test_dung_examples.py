"""Fixed textbook examples, bad input and the large-grounded reference check."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from reasoning import (
    AF,
    BAF,
    SEMANTICS,
    FrameworkError,
    UnknownArgumentError,
    UnknownSemanticsError,
    acceptance,
    accepted,
    count_extensions,
    extensions,
    grounded,
    some_extension,
)

ENGINES = ["native", "asp", "both"]


def sets(*members: str) -> list[frozenset[str]]:
    """``sets("AC", "BC")`` → ``[{A, C}, {B, C}]`` (single-letter names)."""
    return [frozenset(m) for m in members]


@pytest.fixture
def fig21() -> AF:
    """Thesis Fig. 2.1: AR = {A..E}, attacks (A,B), (B,A), (C,D), (C,E)."""
    return AF("ABCDE", [("A", "B"), ("B", "A"), ("C", "D"), ("C", "E")])


@pytest.mark.parametrize("engine", ENGINES)
def test_thesis_figure_2_1(fig21: AF, engine: str) -> None:
    assert extensions(fig21, "GR", engine) == sets("C")
    assert extensions(fig21, "AD", engine) == sets("", "A", "AC", "B", "BC", "C")
    assert extensions(fig21, "PR", engine) == sets("AC", "BC")
    assert extensions(fig21, "CF", engine) == sets(
        "", "A", "AC", "AD", "ADE", "AE", "B", "BC", "BD", "BDE", "BE", "C", "D", "DE", "E"
    )
    assert extensions(fig21, "ST", engine) == sets("AC", "BC")
    assert extensions(fig21, "ID", engine) == sets("C")
    assert accepted(fig21, "A", "PR", "credulous", engine)
    assert not accepted(fig21, "A", "PR", "skeptical", engine)
    assert accepted(fig21, "C", "PR", "skeptical", engine)
    assert grounded(fig21) == frozenset("C")


@pytest.mark.parametrize("engine", ENGINES)
def test_odd_cycle(engine: str) -> None:
    c3 = AF("abc", [("a", "b"), ("b", "c"), ("c", "a")])
    assert extensions(c3, "GR", engine) == sets("")
    assert extensions(c3, "PR", engine) == sets("")
    assert extensions(c3, "ST", engine) == []
    assert extensions(c3, "SST", engine) == sets("")
    assert extensions(c3, "STG", engine) == sets("a", "b", "c")
    assert some_extension(c3, "ST", engine) is None
    # no stable extension: skeptically accepted by convention, not credulously
    assert acceptance(c3, "a", "ST", "skeptical", engine).accepted
    assert not accepted(c3, "a", "ST", "credulous", engine)


@pytest.mark.parametrize("engine", ENGINES)
def test_chain_and_self_attack(engine: str) -> None:
    chain = AF("abc", [("a", "b"), ("b", "c")])
    for sem in ("GR", "PR", "ST", "CO", "SST", "STG", "ID"):
        assert extensions(chain, sem, engine) == sets("ac"), sem
    loop = AF("ab", [("a", "a"), ("a", "b")])
    assert extensions(loop, "GR", engine) == sets("")
    assert extensions(loop, "CF", engine) == sets("", "b")
    assert extensions(loop, "ST", engine) == []
    assert extensions(loop, "STG", engine) == sets("b")


@pytest.mark.parametrize("engine", ENGINES)
def test_ideal_differs_from_grounded(engine: str) -> None:
    """a ↔ b, both attack c, c ↔ d: PR = {a, d}, {b, d} and GR = {}, but d is in
    every preferred extension and defends itself, so ID = {d}."""
    fw = AF("abcd", [("a", "b"), ("b", "a"), ("a", "c"), ("b", "c"), ("c", "d"), ("d", "c")])
    assert extensions(fw, "PR", engine) == sets("ad", "bd")
    assert extensions(fw, "GR", engine) == sets("")
    assert extensions(fw, "ID", engine) == sets("d")


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("sem", list(SEMANTICS))
def test_empty_framework(engine: str, sem: str) -> None:
    empty = AF([])
    assert extensions(empty, sem, engine) == [frozenset()]
    assert count_extensions(empty, sem, engine) == 1
    assert some_extension(empty, sem, engine) == frozenset()


def test_baf_dung_semantics_use_attacks_only() -> None:
    baf = BAF("abc", attacks=[("a", "b")], supports=[("c", "b")])
    assert extensions(baf, "PR") == extensions(baf.as_af(), "PR") == sets("ac")


def test_bad_input() -> None:
    fw = AF("ab", [("a", "b")])
    with pytest.raises(UnknownSemanticsError):
        extensions(fw, "XX")
    with pytest.raises(UnknownSemanticsError):
        accepted(fw, "a", "pr")
    with pytest.raises(UnknownArgumentError):
        accepted(fw, "z", "PR")
    with pytest.raises(ValueError, match="mode"):
        accepted(fw, "a", "PR", mode="sometimes")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="engine"):
        extensions(fw, "PR", engine="sat")  # type: ignore[arg-type]


def test_disjoint_two_cycles() -> None:
    """k disjoint 2-cycles: 2^k preferred and stable, 3^k complete extensions."""
    k = 6
    names = [f"{s}{i}" for i in range(k) for s in "ab"]
    fw = AF(names, [(f"a{i}", f"b{i}") for i in range(k)] + [(f"b{i}", f"a{i}") for i in range(k)])
    assert count_extensions(fw, "PR") == count_extensions(fw, "PR", "asp") == 2**k
    assert count_extensions(fw, "CO") == 3**k
    assert not accepted(fw, "a0", "PR", "skeptical")


def _reference_grounded(n: int, src: np.ndarray, dst: np.ndarray) -> set[int]:
    """Reference: sequential worklist labelling in plain Python (one argument at a
    time), as opposed to the engine's vectorised waves."""
    targets: list[list[int]] = [[] for _ in range(n)]
    pending = [0] * n
    for s, d in zip(src.tolist(), dst.tolist(), strict=True):
        targets[s].append(d)
        pending[d] += 1
    todo = deque(a for a in range(n) if pending[a] == 0)
    accepted_, defeated = set(todo), set()
    while todo:
        for t in targets[todo.popleft()]:
            if t not in defeated:
                defeated.add(t)
                for u in targets[t]:
                    pending[u] -= 1
                    if pending[u] == 0 and u not in defeated:
                        accepted_.add(u)
                        todo.append(u)
    return accepted_


def test_grounded_200k_matches_reference() -> None:
    rng = np.random.default_rng(7)
    n = 200_000
    src, dst = rng.integers(0, n, 2 * n), rng.integers(0, n, 2 * n)
    fw = AF.from_indices([str(i) for i in range(n)], src, dst)
    expected = _reference_grounded(n, fw.src, fw.dst)
    assert grounded(fw) == frozenset(str(i) for i in expected)
    assert 0 < len(expected) < n


@pytest.mark.parametrize("shape", ["chain", "chain-fan-chain", "odd-ring-tail"])
def test_grounded_deep_structures_match_reference(shape: str) -> None:
    """Deep, thin structures run through the worklist waves, wide parts through the
    vectorised ones; both and their alternation must agree with the reference."""
    rng = np.random.default_rng(11)
    if shape == "chain":
        n = 50_000
        src, dst = np.arange(n - 1), np.arange(1, n)
    elif shape == "chain-fan-chain":  # 3000-chain → 5000 leaves → 2-attack mesh → chain
        chain = np.arange(3000)
        fan = np.arange(3000, 8000)
        tail = np.arange(8000, 11000)
        n = 11000
        src = np.concatenate(
            [chain[:-1], np.full(fan.size, chain[-1]), rng.choice(fan, 2 * tail.size), tail[:-1]]
        )
        dst = np.concatenate([chain[1:], fan, np.repeat(tail[0], 2 * tail.size), tail[1:]])
    else:  # a 3-cycle leaves a long attacked chain undecided
        n = 20_000
        src = np.concatenate([[0, 1, 2], np.arange(2, n - 1)])
        dst = np.concatenate([[1, 2, 0], np.arange(3, n)])
    fw = AF.from_indices([str(i) for i in range(n)], src, dst)
    expected = _reference_grounded(n, fw.src, fw.dst)
    assert grounded(fw) == frozenset(str(i) for i in expected)


def test_bipolar_codes_are_delegated() -> None:
    """Codes of ``reasoning.bipolar.BIPOLAR_SEMANTICS`` go to ``bipolar_extensions``;
    SE/DC/DS/CE then read its list."""
    from reasoning.bipolar import BIPOLAR_SEMANTICS, bipolar_extensions

    baf = BAF("abcd", attacks=[("a", "b"), ("b", "a"), ("d", "c")], supports=[("c", "a")])
    for sem in sorted(BIPOLAR_SEMANTICS):
        exts = bipolar_extensions(baf, sem, "native")
        assert extensions(baf, sem) == exts, sem
        assert count_extensions(baf, sem) == len(exts)
        assert some_extension(baf, sem) == (exts[0] if exts else None)
        for a in baf.names:
            cred = acceptance(baf, a, sem, "credulous")
            assert cred.accepted == any(a in e for e in exts)
            assert cred.witness is None or (a in cred.witness and cred.witness in exts)
            skep = acceptance(baf, a, sem, "skeptical")
            assert skep.accepted == all(a in e for e in exts)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: AF([1, 2], [(1, 2)]), "argument names must be strings, not int"),
        (lambda: BAF(["a", None]), "argument names must be strings, not NoneType"),
        (lambda: AF(None, []), "arguments must be an iterable of names, not NoneType"),
        (lambda: AF(["a", "b"], [("a",)]), "attacks must be pairs of names"),
        (lambda: AF(["a", "b"], [("a", "b", "a")]), "attacks must be pairs of names"),
        (lambda: AF(["a", "b"], ["ab"]), "attacks must be pairs of names"),
        (lambda: AF(["a", "b"], None), "attacks must be an iterable of pairs"),
        (lambda: BAF(["a", "b"], [], [("a",)]), "supports must be pairs of names"),
    ],
)
def test_malformed_frameworks_are_refused(build, message) -> None:
    with pytest.raises(FrameworkError, match=message):
        build()


@pytest.mark.parametrize("fw", [[("a", "b")], None, "ab"])
def test_the_api_refuses_what_is_no_framework(fw) -> None:
    for call in (
        lambda: extensions(fw, "PR"),
        lambda: extensions(fw, "DPR"),
        lambda: some_extension(fw, "PR"),
        lambda: count_extensions(fw, "CO"),
        lambda: accepted(fw, "a", "PR"),
        lambda: acceptance(fw, "a", "GR", "skeptical"),
        lambda: grounded(fw),
    ):
        with pytest.raises(FrameworkError, match="an AF or BAF is expected"):
            call()
