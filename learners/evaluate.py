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
from typing import Any

from learners.aabl import AABL
from learners.abl import ABL
from learners.datasets import DATASETS
from learners.datasets import stream as data_stream
from learners.peers import PEERS
from learners.scenarios import BEHAVIOURS, ceiling_curve, episode, scenario

ABL_MAX_FEATURES = 16
"""ABL keeps every combination of every instance (2^n per step, §3.4.3); past
this many features a run takes hours and ABL is reported as not run."""

METHODS: dict[str, Callable[[int], Any]] = {
    "abl": lambda seed: ABL(seed=seed),
    "aabl": lambda seed: AABL(seed=seed),
    **PEERS,
}


@dataclass(frozen=True)
class Task:
    """What to evaluate: a scenario or data set, runs × attempts from ``seed``."""

    name: str
    runs: int
    attempts: int
    seed: int

    @property
    def is_data(self) -> bool:
        return self.name in DATASETS

    def stream(self, run: int) -> list[tuple[dict[str, str], str]]:
        rng = random.Random(f"{self.seed}/{run}")
        if self.is_data:
            return data_stream(self.name, rng, self.attempts)
        return scenario(self.name).stream(rng, self.attempts)

    def behaviours(self, stream: list[tuple[dict[str, str], str]]) -> tuple[str, ...]:
        """The order in which the environment tries behaviours (§2.4.10)."""
        if self.is_data:
            return tuple(sorted({y for _, y in stream}))
        return BEHAVIOURS


def run_once(learner: Any, stream: list, behaviours: tuple[str, ...]) -> list[int]:
    """One online run: 1 where the learner's guess was the best behaviour."""
    out = []
    for x, y in stream:
        ok, found, _ = episode(learner.predict_one(x), y, behaviours)
        out.append(int(ok))
        learner.learn_one(x, found)
    return out


def _rss_mb() -> float:
    with open("/proc/self/statm", encoding="ascii") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def _method_child(method: str, task: Task, queue: Any) -> None:
    """Run every run of ``method`` and put the raw results on ``queue``."""
    start_rss = _rss_mb()
    successes, seconds, stored = [], 0.0, []
    for run in range(task.runs):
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


def ceilings(task: Task) -> dict[str, dict[str, Any]]:
    """The oracle ceilings of a robot scenario on the very streams of the run."""
    if task.is_data:
        return {}
    sc = scenario(task.name)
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


def evaluate(task: Task, methods: list[str], on_tick: Callable[[str], None] | None = None) -> dict:
    """Evaluate ``methods`` on ``task``; the JSON-ready result of ``seewhy learn``."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; known: {', '.join(METHODS)}")
    features = len(task.stream(0)[0][0])
    results: dict[str, Any] = {}
    ctx = mp.get_context("fork")
    for method in methods:
        if method == "abl" and features > ABL_MAX_FEATURES:
            results[method] = {"skipped": f"{features} features: 2^{features} combinations a step"}
            continue
        queue = ctx.Queue()
        child = ctx.Process(target=_method_child, args=(method, task, queue))
        child.start()
        while True:
            kind, _, payload = queue.get()
            if kind == "done":
                break
            if on_tick is not None:
                on_tick(method)
        child.join()
        successes, seconds, stored, peak = payload
        results[method] = {
            **summarise(successes),
            "seconds_per_run": seconds / task.runs,
            "peak_rss_mb": peak,
            "arguments_stored": statistics.fmean(stored) if stored else None,
        }
    return {
        "task": task.name,
        "runs": task.runs,
        "attempts": task.attempts,
        "seed": task.seed,
        "methods": results,
        "ceilings": ceilings(task),
    }
