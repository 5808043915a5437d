"""Solver limits: a timeout and a memory guard give UNKNOWN, never a killed caller."""

from __future__ import annotations

import time

import pytest
from typer.testing import CliRunner

from reasoning import AF
from reasoning.limits import LimitExceeded, run_limited
from ui.iccma import app as iccma


def _sleep(seconds: float) -> str:
    time.sleep(seconds)
    return "done"


def _allocate(mb: int) -> int:
    return len(bytearray(mb << 20))


def _fail() -> None:
    raise ValueError("bad input")


def test_results_and_errors_pass_through():
    assert run_limited(_sleep, 0, timeout=10, memory_mb=500) == "done"
    assert run_limited(_sleep, 0) == "done"  # no limits: runs in this process
    with pytest.raises(ValueError, match="bad input"):
        run_limited(_fail, timeout=10)


def test_timeout_is_reported_not_waited_for():
    start = time.perf_counter()
    result = run_limited(_sleep, 60, timeout=0.5)
    assert result == LimitExceeded("timeout", 0.5) and "timeout" in str(result)
    assert time.perf_counter() - start < 10


def test_memory_guard_stops_a_runaway_allocation():
    assert run_limited(_allocate, 4000, memory_mb=200) == LimitExceeded("memory", 200)
    assert run_limited(_allocate, 20, memory_mb=200) == 20 << 20


def test_iccma_cli_answers_unknown_on_timeout(tmp_path):
    k = 22  # 2^22 preferred extensions: far beyond a second
    af = AF([str(i) for i in range(1, 2 * k + 1)],
            [(str(i), str(i + 1)) for i in range(1, 2 * k, 2)]
            + [(str(i + 1), str(i)) for i in range(1, 2 * k, 2)])  # fmt: skip
    path = tmp_path / "cycles.af"
    path.write_text(f"p af {2 * k}\n" + "".join(f"{a} {b}\n" for a, b in sorted(af.attacks)))
    result = CliRunner().invoke(iccma, ["-p", "EE-PR", "-f", str(path), "--timeout", "1"])
    assert result.exit_code == 0 and result.stdout == "UNKNOWN\n"
    small = tmp_path / "small.af"
    small.write_text("p af 2\n1 2\n")
    result = CliRunner().invoke(iccma, ["-p", "SE-GR", "-f", str(small), "--timeout", "30"])
    assert result.exit_code == 0 and result.stdout == "w 1\n"


@pytest.mark.parametrize(
    ("limits", "message"),
    [
        ({"timeout": float("inf")}, "--timeout must be a positive number"),
        ({"timeout": 1e10}, "--timeout must be at most"),
        ({"memory_mb": float("inf")}, "--memory-mb must be a positive number"),
        ({"memory_mb": 1e300}, "--memory-mb must be at most"),
        ({"memory_mb": float("nan")}, "--memory-mb must be a positive number"),
    ],
)
def test_limits_that_cannot_be_applied_are_refused(limits, message):
    with pytest.raises(ValueError, match=message):
        run_limited(_sleep, 0, **limits)
