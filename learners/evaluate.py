"""Online evaluation of learners on the thesis's streams (§2.5.1).

Each run draws one stream (a robot scenario with a fresh best-behaviour table,
or a shuffle of a UCI data set) from ``Random(seed, run)``; every method sees
the same streams.  At each attempt a learner guesses, the environment tries
the guess and then the others in run-time order (:func:`scenarios.episode`),
and the learner learns the behaviour that succeeded.  The accuracy after ``t``
attempts is ``successes / t`` (§2.5.1), averaged over runs.

Each method runs in a forked child process, so ``peak_rss_mb`` is the growth
of that child's peak resident set over what it inherited, and a method's
memory cannot leak into the next.  ``seconds_per_run`` times guessing,
the episode and learning (the stream is drawn before the clock starts).
"""

from __future__ import annotations

import multiprocessing as mp
import random
import resource
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from queue import Empty
from typing import Any

from learners.aabl import AABL
from learners.abl import ABL
from learners.datasets import DATASETS
from learners.datasets import stream as data_stream
from learners.multi_success import RewardABL
from learners.peers import PEERS
from learners.scenarios import (
    BEHAVIOURS,
    UnknownScenarioError,
    ceiling_curve,
    episode,
    multi_episode,
    reward,
    scenario,
    seen_keys,
)

ABL_MAX_FEATURES = 16
"""ABL keeps every combination of every instance (2^n per step, §3.4.3); past
this many features a run takes hours and ABL is reported as not run."""

METHODS: dict[str, Callable[[int], Any]] = {
    "abl": lambda seed: ABL(seed=seed),
    "aabl": lambda seed: AABL(seed=seed),
    "abl_eps": lambda seed: RewardABL(seed=seed),
    **PEERS,
}
METHOD_ALIASES = {"abl-eps": "abl_eps"}
"""Other spellings of :data:`METHODS` keys (``learner train`` calls it ``abl-eps``)."""


def method_name(name: str) -> str:
    """The :data:`METHODS` key of a method as the user spells it (``abl-eps``: ``abl_eps``)."""
    return METHOD_ALIASES.get(name, name)


def known_methods() -> str:
    """The method names for help and errors, other spellings in parentheses."""
    other = {key: alias for alias, key in METHOD_ALIASES.items()}
    return ", ".join(f"{m} (or {other[m]})" if m in other else m for m in METHODS)


@dataclass(frozen=True)
class Task:
    """What to evaluate: a scenario or data set, runs × attempts from ``seed``."""

    name: str
    runs: int
    attempts: int
    seed: int
    table: str = "joint"
    successes: str = "single"

    @property
    def is_data(self) -> bool:
        return self.name in DATASETS

    def stream(self, run: int) -> list[tuple[dict[str, str], str]]:
        rng = random.Random(f"{self.seed}/{run}")
        if self.is_data:
            return data_stream(self.name, rng, self.attempts)
        try:
            sc = scenario(self.name, self.table)
        except UnknownScenarioError as exc:
            raise UnknownScenarioError(f"{exc}; data sets: {' '.join(DATASETS)}") from None
        if self.successes == "multi":
            return sc.multi_stream(rng, self.attempts)
        return sc.stream(rng, self.attempts)

    def behaviours(self, stream: list[tuple[dict[str, str], str]]) -> tuple[str, ...]:
        """The order in which the environment tries behaviours (§2.4.10)."""
        if self.is_data:
            return tuple(sorted({y for _, y in stream}))
        return BEHAVIOURS


def run_once(learner: Any, stream: list, behaviours: tuple[str, ...]) -> list[int]:
    """One online run: 1 where the learner's guess was the best behaviour.

    On a multi-success stream (§2.4.10) the attempt follows
    :func:`scenarios.multi_episode`; :class:`RewardABL` also learns the reward
    (Eq. 2.19) and which behaviours failed, the others the behaviour that
    succeeded."""
    out = []
    for x, y in stream:
        choice = learner.predict_one(x)
        if isinstance(y, frozenset):
            ok, found, tried = multi_episode(choice, y, behaviours)
        else:
            ok, found, tried = episode(choice, y, behaviours)
        out.append(int(ok))
        if isinstance(learner, RewardABL):
            learner.learn_one(x, found, reward=reward(found), failed=tried[:-1])
        else:
            learner.learn_one(x, found)
    return out


def _rss_mb() -> float:
    with open("/proc/self/statm", encoding="ascii") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def _method_child(method: str, task: Task, runs: int, queue: Any) -> None:
    """Run the first ``runs`` runs of ``method`` and put the raw results on ``queue``
    (or, if the method raises, ``("failed", method, why)``)."""
    try:
        _run_method(method, task, runs, queue)
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises it
        queue.put(("failed", method, f"{type(exc).__name__}: {exc}"))


def _run_method(method: str, task: Task, runs: int, queue: Any) -> None:
    start_rss = _rss_mb()
    successes, seconds, stored = [], 0.0, []
    for run in range(runs):
        stream = task.stream(run)
        learner = METHODS[method](task.seed + run)
        t0 = time.perf_counter()
        successes.append(run_once(learner, stream, task.behaviours(stream)))
        seconds += time.perf_counter() - t0
        size = getattr(learner, "size", None)
        if size is not None:
            stored.append(size()["nodes"])
        queue.put(("tick", method, 1))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    queue.put(("done", method, (successes, seconds, stored, max(0.0, peak - start_rss))))


class MethodError(RuntimeError):
    """A method raised, or its process died, while it was being evaluated."""


def _next_message(queue: Any, child: Any, method: str) -> tuple[str, str, Any]:
    """The child's next message; a child that died without one is an error, not a hang."""
    while True:
        try:
            return queue.get(timeout=1.0)
        except Empty:
            if child.is_alive():
                continue
            try:  # it may have put its last message just before it exited
                return queue.get(timeout=1.0)
            except Empty:
                raise MethodError(f"{method} died with exit code {child.exitcode}") from None


def summarise(successes: list[list[int]]) -> dict[str, Any]:
    """Mean cumulative accuracy curve and its statistics."""
    finals, curve = [], [0.0] * len(successes[0])
    for row in successes:
        total = 0
        for t, s in enumerate(row):
            total += s
            curve[t] += total / (t + 1)
        finals.append(total / len(row))
    curve = [c / len(successes) for c in curve]
    return {
        "accuracy_curve": curve,
        "acc_at_30": curve[min(29, len(curve) - 1)],
        "acc_final": curve[-1],
        "std_final": statistics.pstdev(finals),
    }


BREAKDOWN_SPLIT = 30
"""The per-step breakdown separates the first 30 attempts (``acc_at_30``) from the rest."""


def seen_flags(task: Task) -> list[list[bool]] | None:
    """Per run and attempt, whether the attempt's relevant key came up before in
    the run (:func:`scenarios.seen_keys`); ``None`` for a data set."""
    if task.is_data:
        return None
    sc = scenario(task.name, task.table)
    return [seen_keys(task.stream(run), sc) for run in range(task.runs)]


def breakdown(
    seen: list[list[bool]] | None, successes: list[list[int]]
) -> dict[str, dict[str, float]] | None:
    """Where a method's successes and failures come from (a per-step analysis):
    per run, the mean number of attempts whose relevant key had been seen
    before in the run (an oracle answers those) or not, split into successes
    and failures, for the first 30 attempts and for the rest."""
    if seen is None:
        return None
    out = {
        part: dict.fromkeys(("seen_ok", "seen_wrong", "unseen_ok", "unseen_wrong"), 0.0)
        for part in ("first_30", "after_30")
    }
    for flags, row in zip(seen, successes, strict=False):
        for t, (was_seen, ok) in enumerate(zip(flags, row, strict=True)):
            part = "first_30" if t < BREAKDOWN_SPLIT else "after_30"
            kind = f"{'seen' if was_seen else 'unseen'}_{'ok' if ok else 'wrong'}"
            out[part][kind] += 1 / len(successes)
    return out


def ceilings(task: Task) -> dict[str, dict[str, Any]]:
    """The oracle ceilings of a robot scenario on the very streams of the run."""
    if task.is_data:
        return {}
    sc = scenario(task.name, task.table)
    out = {}
    for name, guessing in (("ceiling", False), ("ceiling_guess", True)):
        rows = [ceiling_curve(task.stream(r), sc, guessing) for r in range(task.runs)]
        curve = [sum(col) / task.runs for col in zip(*rows, strict=True)]
        cum, total = [], 0.0
        for t, c in enumerate(curve):
            total += c
            cum.append(total / (t + 1))
        out[name] = {
            "accuracy_curve": cum,
            "acc_at_30": cum[min(29, len(cum) - 1)],
            "acc_final": cum[-1],
        }
    return out


def check_methods(methods: list[str]) -> None:
    """Refuse a method name that is not one of :data:`METHODS`."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; known: {known_methods()}")


def evaluate(
    task: Task,
    methods: list[str],
    on_tick: Callable[[str], None] | None = None,
    abl_runs: int | None = None,
) -> dict:
    """Evaluate ``methods`` on ``task``; the JSON-ready result of ``seewhy learn``.

    ``abl_runs`` evaluates ABL, whose cost grows as 2^features, on only the first
    that many of the runs (the same streams the other methods see first)."""
    check_methods(methods)
    features = len(task.stream(0)[0][0])
    results: dict[str, Any] = {}
    seen = seen_flags(task)
    ctx = mp.get_context("fork")
    for method in methods:
        if method.startswith("abl") and features > ABL_MAX_FEATURES:
            results[method] = {"skipped": f"{features} features: 2^{features} combinations a step"}
            continue
        runs = min(task.runs, abl_runs or task.runs) if method.startswith("abl") else task.runs
        queue = ctx.Queue()
        child = ctx.Process(target=_method_child, args=(method, task, runs, queue))
        child.start()
        while True:
            kind, _, payload = _next_message(queue, child, method)
            if kind != "tick":
                break
            if on_tick is not None:
                on_tick(method)
        child.join()
        if kind == "failed":
            raise MethodError(f"{method} failed: {payload}")
        successes, seconds, stored, peak = payload
        results[method] = {
            **summarise(successes),
            "runs": runs,
            "seconds_per_run": seconds / runs,
            "peak_rss_mb": peak,
            "arguments_stored": statistics.fmean(stored) if stored else None,
            "breakdown": breakdown(seen, successes),
        }
    return {
        "task": task.name,
        "table": task.table,
        "successes": task.successes,
        "runs": task.runs,
        "attempts": task.attempts,
        "seed": task.seed,
        "methods": results,
        "ceilings": ceilings(task),
    }
