"""Concurrent writers and readers: no lost or duplicated change, consistent reads.

``WRITERS`` processes each run ``TRANSACTIONS`` transactions on one framework
(add an argument, add an attack, retract an argument, undo its own last
transaction), while ``READERS`` processes take snapshots.  Each writer keeps
its own model of its part of the framework after each of its transactions;
since writers touch disjoint names, the state at any revision R is the union
of every writer's model after its last transaction with id <= R.  That checks
the final state, every reader's snapshot (it must equal the state at the
revision it read in the same transaction) and the transaction log.  The
default is a quick 8 x 60; ``SEEWHY_STRESS=full`` (set by ``.ci/run``) runs the
8 x 500 of issue 8.  Then a learner and a UI race with ``expected_revision``.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import random
import sys
import time
from pathlib import Path

from kb.errors import StaleRevisionError
from kb.store import KnowledgeBase

# worker processes are spawned and find this module's functions by its import name
# (``tests.kb.test_concurrency`` under --import-mode=importlib): make it importable
sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

WRITERS, READERS = 8, 4
TRANSACTIONS = 500 if os.environ.get("SEEWHY_STRESS") == "full" else 60
FRAMEWORK = "shared"

State = tuple[frozenset[str], frozenset[tuple[str, str]]]


def _writer(url: str, worker: int) -> list[tuple[int, State]]:
    """Run the transactions; returns ``(txid, model state after it)`` for each."""
    rng = random.Random(worker)
    kb = KnowledgeBase(url)
    args: set[str] = set()
    attacks: set[tuple[str, str]] = set()
    log: list[tuple[int, State]] = []
    for i in range(TRANSACTIONS):
        roll = rng.random()
        actor = f"writer{worker}"
        if roll < 0.15 and log:  # undo own last transaction: back to the state before it
            txid = kb.undo(log[-1][0], actor=actor)
            before = log[-2][1] if len(log) > 1 else (frozenset(), frozenset())
            args, attacks = set(before[0]), set(before[1])
        elif roll < 0.30 and args:
            name = rng.choice(sorted(args))
            txid = kb.retract_argument(FRAMEWORK, name, actor=actor)
            args.discard(name)
            attacks = {e for e in attacks if name not in e}
        elif roll < 0.55 and len(args) >= 2:
            src, dst = rng.sample(sorted(args), 2)
            if (src, dst) in attacks:
                continue
            txid = kb.add_attack(FRAMEWORK, src, dst, actor=actor)
            attacks.add((src, dst))
        else:
            name = f"w{worker}-{i}"
            txid = kb.add_argument(FRAMEWORK, name, actor=actor)
            args.add(name)
        log.append((txid, (frozenset(args), frozenset(attacks))))
    kb.close()
    return log


def _reader(url: str, stop: str) -> list[tuple[int, State]]:
    """Snapshot until the file ``stop`` exists; returns ``(revision, content)`` seen."""
    kb = KnowledgeBase(url)
    seen = []
    while not os.path.exists(stop) or not seen:
        revision, af = kb.versioned_snapshot(FRAMEWORK)
        seen.append((revision, (frozenset(af.names), frozenset(af.attacks))))
    kb.close()
    return seen


def _state_at(logs: list[list[tuple[int, State]]], revision: int) -> State:
    args: set[str] = set()
    attacks: set[tuple[str, str]] = set()
    for log in logs:
        states = [state for txid, state in log if txid <= revision]
        if states:
            args |= states[-1][0]
            attacks |= states[-1][1]
    return frozenset(args), frozenset(attacks)


def test_writers_and_readers_lose_nothing_and_read_consistently(kb_url, tmp_path):
    setup = KnowledgeBase(kb_url)
    setup_tx = setup.create_framework(FRAMEWORK)
    stop = str(tmp_path / "stop")
    with mp.get_context("spawn").Pool(WRITERS + READERS) as pool:
        readers = [pool.apply_async(_reader, (kb_url, stop)) for _ in range(READERS)]
        writers = [pool.apply_async(_writer, (kb_url, w)) for w in range(WRITERS)]
        logs = [w.get(timeout=900) for w in writers]
        Path(stop).touch()
        seen = [snap for r in readers for snap in r.get(timeout=60)]
    committed = [txid for log in logs for txid, _ in log]
    assert len(set(committed)) == len(committed)  # no transaction id handed out twice
    assert {t.txid for t in setup.transactions()} == {setup_tx, *committed}  # none lost/extra
    changed = {c.txid for c in setup.changes_since(0)}
    assert set(committed) <= changed
    final = _state_at(logs, max(committed))
    af = setup.snapshot(FRAMEWORK)
    assert (frozenset(af.names), frozenset(af.attacks)) == final
    for revision, state in seen:
        assert state == _state_at(logs, revision), f"inconsistent snapshot at revision {revision}"
    assert len({revision for revision, _ in seen}) > 1  # readers really ran alongside
    assert setup.integrity_problems() == []
    setup.close()


ROUNDS = 25


def _racer(url: str, who: str) -> list[tuple[int, int]]:
    """Write ``ROUNDS`` arguments, each based on the revision just read; on a stale
    refusal reload and try again.  Returns ``(expected revision, txid)`` per write."""
    kb = KnowledgeBase(url)
    rng = random.Random(who)
    done = []
    for i in range(ROUNDS):
        while True:
            seen = kb.revision(FRAMEWORK)
            time.sleep(rng.uniform(0, 0.01))  # think: the other side may write meanwhile
            try:
                done.append((seen, kb.add_argument(FRAMEWORK, f"{who}{i}", expected_revision=seen)))
                break
            except StaleRevisionError:
                continue
    kb.close()
    return done


def test_learner_and_ui_race_stale_writes_refused_nothing_lost(kb_url):
    kb = KnowledgeBase(kb_url)
    kb.create_framework(FRAMEWORK)
    with mp.get_context("spawn").Pool(2) as pool:
        results = pool.starmap(_racer, [(kb_url, "learner"), (kb_url, "ui")])
    names = set(kb.snapshot(FRAMEWORK).names)
    assert names == {f"{who}{i}" for who in ("learner", "ui") for i in range(ROUNDS)}
    chain = sorted({c.txid for c in kb.history(FRAMEWORK)})
    previous = dict(zip(chain[1:], chain, strict=False))
    for seen, txid in (write for result in results for write in result):
        assert previous[txid] == seen  # each accepted write was based on the latest revision
    kb.close()
