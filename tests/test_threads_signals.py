"""The GIL and Ctrl-C.

Long calls release the GIL (a Python heartbeat keeps ticking); two Python threads integrating
two banks at once give the serial results; SIGINT during a call that would run for ~30 s or more
raises `KeyboardInterrupt`, leaves the bank exactly as it was and the next call works. The binding
runs long calls on a worker thread and runs Python's signal handlers every 20 ms; the core looks
at the cancel flag often enough for large systems too.

What depends on the machine's speed and load (the interrupt within half a second, how steadily
the heartbeat ticks, two calls overlapping in time) is in the `timing` tests, which the default
run skips: run them on a quiet machine with `pytest -m timing`.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Iterator
from typing import Any

import amm
import numpy as np
import pytest

P = amm.WireParams.table_a1()
#: Longest accepted time from SIGINT to KeyboardInterrupt (the issue's requirement), s.
LATENCY_LIMIT = 0.5
READOUTS = (
    "temperature",
    "martensite_fraction",
    "strain",
    "stress",
    "energy_electrical",
    "force",
    "peak_temperature",
    "time",
    "status",
    "steps",
)


def _snapshot(bank: amm.WireBank) -> dict[str, np.ndarray]:
    return {name: np.array(getattr(bank, name)) for name in READOUTS}


def _assert_same_state(bank: amm.WireBank, before: dict[str, np.ndarray]) -> None:
    for name, value in _snapshot(bank).items():
        np.testing.assert_array_equal(value, before[name], err_msg=name)


@pytest.fixture
def default_sigint() -> Iterator[None]:
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _interrupt_after(delay: float) -> tuple[threading.Timer, list[float]]:
    sent: list[float] = []

    def fire() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, fire)
    timer.start()
    return timer, sent


#: Calls that would each take from ~30 s to minutes on this machine.
LONG_CALLS: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {
    "rk4, 200 systems": ({"n_systems": 200}, {"current": 0.3}),
    "rk4, one thread": ({"n_systems": 200}, {"current": 0.3, "threads": 1}),
    "adaptive, resolved PWM": (
        {"n_systems": 200},
        {"voltage": 6.0, "duty": 0.5, "method": "adaptive", "pwm": "resolved", "pwm_period": 1e-3},
    ),
    "rk4, one system of 4096 wires": (
        {"n_systems": 1, "sds_per_chain": 64, "channels_per_sds": 64},
        {"current": 0.3},
    ),
    "adaptive, one system of 4096 wires": (
        {"n_systems": 1, "sds_per_chain": 64, "channels_per_sds": 64},
        {"voltage": 6.0, "duty": 0.5, "method": "adaptive", "pwm": "resolved", "pwm_period": 1e-3},
    ),
}


def _interrupt_a_long_call(case: str) -> float:
    """SIGINT 0.3 s into a long call: KeyboardInterrupt, the bank unchanged, the next call works.
    Returns the time from SIGINT to the KeyboardInterrupt, s."""
    bank_options, drive = LONG_CALLS[case]
    bank = amm.WireBank(P, **bank_options)
    bank.advance(2e-3, current=0.2)  # a state that is not the initial one
    before = _snapshot(bank)
    timer, sent = _interrupt_after(0.3)
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        bank.advance(30.0, **drive)
    caught = time.monotonic()
    timer.join()
    assert sent, f"the call ended after {caught - started:.2f} s, before the interrupt"
    _assert_same_state(bank, before)
    # The next call works and continues from the unchanged state.
    reference = amm.WireBank(P, **bank_options)
    reference.advance(2e-3, current=0.2)
    bank.advance(2e-3, current=0.2)
    reference.advance(2e-3, current=0.2)
    _assert_same_state(bank, _snapshot(reference))
    return caught - sent[0]


@pytest.mark.usefixtures("default_sigint")
@pytest.mark.parametrize("case", sorted(LONG_CALLS))
def test_sigint_raises_keyboard_interrupt_and_leaves_the_bank_unchanged(case: str) -> None:
    _interrupt_a_long_call(case)


@pytest.mark.timing
@pytest.mark.usefixtures("default_sigint")
@pytest.mark.parametrize("case", sorted(LONG_CALLS))
def test_sigint_interrupts_within_half_a_second(case: str) -> None:
    latency = _interrupt_a_long_call(case)
    assert latency < LATENCY_LIMIT, f"KeyboardInterrupt {latency:.3f} s after SIGINT"


@pytest.mark.usefixtures("default_sigint")
def test_an_exception_from_any_signal_handler_stops_the_call() -> None:
    class Deadline(Exception):
        pass

    def on_alarm(signum: int, frame: Any) -> None:
        raise Deadline

    previous = signal.signal(signal.SIGALRM, on_alarm)
    try:
        bank = amm.WireBank(P, 200)
        before = _snapshot(bank)
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(Deadline):
            bank.advance(30.0, current=0.3)
        _assert_same_state(bank, before)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def test_a_signal_handler_that_returns_does_not_stop_the_call() -> None:
    """A handler that only records the signal: the call goes on to the end."""
    seen: list[int] = []
    previous = signal.signal(signal.SIGUSR1, lambda signum, frame: seen.append(signum))
    try:
        bank = amm.WireBank(P, 100)
        reference = bank.copy()
        timer = threading.Timer(0.02, lambda: os.kill(os.getpid(), signal.SIGUSR1))
        timer.start()
        bank.advance(0.3, current=0.3)
        timer.join()
        reference.advance(0.3, current=0.3)
        assert seen == [signal.SIGUSR1]
        _assert_same_state(bank, _snapshot(reference))
    finally:
        signal.signal(signal.SIGUSR1, previous)


def _heartbeat_during_a_long_call() -> tuple[float, float, list[float]]:
    """Start, end and the heartbeat's ticks inside one long call."""
    ticks: list[float] = []
    stop = threading.Event()

    def heartbeat() -> None:
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    # Large enough that the call lasts well over 0.3 s with the vectorised RK4 kernel.
    bank = amm.WireBank(P, 2000)
    beat = threading.Thread(target=heartbeat)
    beat.start()
    try:
        time.sleep(0.02)
        start = time.monotonic()
        bank.advance(0.8, current=0.3)
        end = time.monotonic()
    finally:
        stop.set()
        beat.join()
    return start, end, [t for t in ticks if start < t < end]


def test_a_heartbeat_thread_ticks_during_a_long_call() -> None:
    start, end, during = _heartbeat_during_a_long_call()
    # A held GIL would allow no tick at all during the call.
    assert during, f"no tick in {end - start:.2f} s"


@pytest.mark.timing
def test_a_heartbeat_thread_keeps_ticking_steadily_during_a_long_call() -> None:
    start, end, during = _heartbeat_during_a_long_call()
    assert end - start > 0.3, "the call was too short to tell"
    # A held GIL would allow no tick at all during the call; allow a loaded machine 20x slack.
    assert len(during) >= (end - start) / 0.005 / 20, f"{len(during)} ticks in {end - start:.2f} s"
    gaps = np.diff([start, *during, end])
    assert gaps.max() < 0.25, f"the heartbeat stalled for {gaps.max():.3f} s"


def _drive_in_thread(bank: amm.WireBank, results: dict[str, Any], key: str, **drive: Any) -> threading.Thread:
    def work() -> None:
        try:
            calls = []
            for _ in range(3):
                started = time.monotonic()
                bank.advance(0.1, **drive)
                calls.append((started, time.monotonic()))
            results[key] = _snapshot(bank)
            results[f"{key} calls"] = calls
        except BaseException as e:  # reported by the test
            results[key] = e

    return threading.Thread(target=work)


def _two_threads(threads: int | None) -> dict[str, Any]:
    """Two banks driven from two Python threads at once; their readouts equal the serial run's.
    Returns what the threads recorded (readouts and the start and end of every call)."""
    drives = {
        "a": {"current": 0.35, "threads": threads},
        "b": {"voltage": 5.0, "duty": 0.6, "method": "adaptive", "threads": threads},
    }
    banks = {
        "a": amm.WireBank(P, 100, load=amm.Load.bias_spring(400.0)),
        "b": amm.WireBank(P, 40, channels_per_sds=2),
    }
    serial = {}
    for key, bank in banks.items():
        copy = bank.copy()
        for _ in range(3):
            copy.advance(0.1, **drives[key])
        serial[key] = _snapshot(copy)
    results: dict[str, Any] = {}
    workers = [_drive_in_thread(banks[key], results, key, **drives[key]) for key in banks]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    for key in banks:
        assert not isinstance(results[key], BaseException), results[key]
        for name in READOUTS:
            np.testing.assert_array_equal(results[key][name], serial[key][name], err_msg=f"{key}.{name}")
    return results


@pytest.mark.parametrize("threads", [None, 1])
def test_two_python_threads_integrating_two_banks_give_the_serial_results(threads: int | None) -> None:
    _two_threads(threads)


@pytest.mark.timing
@pytest.mark.parametrize("threads", [None, 1])
def test_two_python_threads_integrate_at_once(threads: int | None) -> None:
    results = _two_threads(threads)
    # "At once": some call of the short bank ran from start to end inside a call of the long one,
    # which a call holding the GIL (or a lock shared by the banks) would make impossible.
    inside = [(s, e) for s, e in results["b calls"] for s0, e0 in results["a calls"] if s0 < s and e < e0]
    assert inside, f"the threads did not integrate at once: a {results['a calls']}, b {results['b calls']}"


def test_the_same_bank_from_two_threads_is_an_error_not_a_crash() -> None:
    """While one thread advances a bank, another thread touching it gets a RuntimeError."""
    bank = amm.WireBank(P, 200)
    started = threading.Event()
    errors: list[BaseException] = []

    def advance() -> None:
        started.set()
        bank.advance(0.5, current=0.3)

    worker = threading.Thread(target=advance)
    worker.start()
    started.wait()
    deadline = time.monotonic() + 5.0
    while worker.is_alive() and not errors and time.monotonic() < deadline:
        try:
            bank.advance(1e-3, current=0.3)
        except RuntimeError as e:
            errors.append(e)
        time.sleep(0.001)
    worker.join()
    assert errors, "the second thread never overlapped the first"
    assert "borrow" in str(errors[0])
    assert (bank.status == 0).all()


SUBPROCESS = textwrap.dedent(
    """
    import signal, sys, time
    import amm
    # A child started from a shell's background job inherits SIGINT ignored, and Python then
    # raises no KeyboardInterrupt: Ctrl-C's default, as a terminal gives it.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    bank = amm.WireBank(amm.WireParams.table_a1(), 200)
    catch = sys.argv[1] == "catch"
    print("started", flush=True)
    try:
        bank.advance(60.0, current=0.3)
    except KeyboardInterrupt:
        if not catch:
            raise
        print("interrupted", flush=True)
        bank.advance(0.01, current=0.3)
        print("next call", float(bank.time[0]), flush=True)
    """
)


def _ctrl_c_in_a_subprocess(mode: str) -> float:
    """Ctrl-C to a child in a long call: caught (and the next call works) or propagated (the child
    ends by SIGINT, not a crash). Returns the time from SIGINT to the child's "interrupted", s."""
    latency = float("nan")
    proc = subprocess.Popen(
        [sys.executable, "-c", SUBPROCESS, mode], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "started"
        time.sleep(0.3)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        if mode == "catch":
            assert proc.stdout.readline().strip() == "interrupted"
            latency = time.monotonic() - sent
            assert proc.stdout.readline().split() == ["next", "call", "0.01"]
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    if mode == "catch":
        assert proc.returncode == 0, err
    else:
        # Python reports an uncaught KeyboardInterrupt by ending with SIGINT itself; a crash would
        # be SIGABRT or SIGSEGV.
        assert proc.returncode == -signal.SIGINT, err
        assert err.rstrip().endswith("KeyboardInterrupt"), err
    return latency


@pytest.mark.parametrize("mode", ["catch", "propagate"])
def test_ctrl_c_in_a_subprocess(mode: str) -> None:
    _ctrl_c_in_a_subprocess(mode)


@pytest.mark.timing
def test_ctrl_c_in_a_subprocess_within_half_a_second() -> None:
    latency = _ctrl_c_in_a_subprocess("catch")
    assert latency < LATENCY_LIMIT + 0.2, f"{latency:.3f} s"  # + reading the pipe
