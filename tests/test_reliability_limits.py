"""Calls that cannot end or mean nothing: refused up front with a `ParameterError` naming the
limit and how to lift it; stresses no wire can carry flagged with a status of their own; long
load tables looked up by binary search; Ctrl-C reaches every kind of long call.

The interrupt latency itself depends on the machine's load: its bound is asserted only under the
`timing` marker (`pytest -m timing`); the default run asserts that the interrupt arrives.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import amm
import numpy as np
import pytest

P = amm.WireParams.table_a1()


def test_a_call_of_more_rk4_steps_than_the_limit_is_refused_and_the_limit_can_be_lifted() -> None:
    bank = amm.WireBank(P, 1)
    with pytest.raises(amm.errors.ParameterError) as err:
        bank.advance(1e-3, dt=1e-15)  # 1e12 steps
    assert err.value.field == "dt" and "max_steps" in str(err.value.allowed)
    with pytest.raises(amm.errors.ParameterError, match="max_steps"):
        bank.advance(1e-3, dt=1e-6, max_steps=100)
    bank.advance(1e-3, dt=1e-6, max_steps=2000, current=0.2)
    assert int(bank.steps[0]) == 1000 and float(bank.time[0]) == pytest.approx(1e-3)


def test_an_adaptive_call_whose_h_max_cannot_finish_within_its_budget_is_refused() -> None:
    bank = amm.WireBank(P, 1)
    with pytest.raises(amm.errors.ParameterError) as err:
        bank.advance(1e-3, method="adaptive", h_max=1e-12)
    assert err.value.field == "h_max" and "max_steps" in str(err.value.allowed)
    bank.advance(1e-3, method="adaptive", h_max=1e-6, current=0.2)  # 1000 steps: within 1e6
    assert int(bank.status[0]) == 0 and int(bank.steps[0]) >= 1000


@pytest.mark.parametrize("period", [1e-3, -1.0, 0.0, float("nan")])
def test_a_pwm_period_with_averaged_pwm_is_refused(period: float) -> None:
    with pytest.raises(amm.errors.ParameterError) as err:
        amm.WireBank(P, 1).advance(1e-3, pwm_period=period)
    assert err.value.field == "pwm_period" and "resolved" in str(err.value.allowed)


def test_a_negative_resolved_pwm_period_is_refused() -> None:
    with pytest.raises(amm.errors.ParameterError) as err:
        amm.WireBank(P, 1).advance(1e-3, pwm="resolved", pwm_period=-1.0)
    assert err.value.field == "pwm_period"


@pytest.mark.parametrize("force", [1e300, 1e6])
def test_a_stress_no_wire_carries_is_a_status_not_a_result(force: float) -> None:
    bank = amm.WireBank(P, 1, load=amm.Load.constant(force))
    assert float(bank.stress[0, 0]) > 1e10
    assert int(bank.status[0]) == 5
    assert amm.WireBank.status_names()[5].startswith("stress out of range")
    bank.advance(1e-3, current=0.2)
    assert int(bank.status[0]) == 5  # frozen, as every failed system


def test_a_heavy_but_possible_load_is_ok() -> None:
    bank = amm.WireBank(P, 1, load=amm.Load.constant(2.0))  # about 110 MPa
    bank.advance(0.05, current=0.2)
    assert int(bank.status[0]) == 0


def test_a_prescribed_table_of_100k_points_gives_the_two_point_result() -> None:
    """The same straight line as 2 points and as 100,001: every lookup lands on the right piece
    (each breakpoint ends a step, so the long table takes one step per point it crosses)."""
    t_long = np.linspace(0.0, 1.0, 100_001)
    short = amm.WireBank(P, 1, load=amm.Load.prescribed([0.0, 1.0], [0.0, -1e-4]))
    long = amm.WireBank(P, 1, load=amm.Load.prescribed(t_long, -1e-4 * t_long))
    for bank in (short, long):
        bank.advance(0.1, current=0.2, dt=1e-4)
    assert int(long.steps[0]) >= 10_000
    np.testing.assert_allclose(long.displacement, short.displacement, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(long.stress, short.stress, rtol=1e-7)


CHILD = textwrap.dedent(
    """
    import json, os, signal, sys, threading, time
    import numpy as np
    import amm

    # SIGINT's default, as a terminal gives it (a background job's child inherits it ignored).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    P = amm.WireParams.table_a1()
    t = np.linspace(0.0, 100.0, 2_000_001)
    calls = {
        "adaptive, tiny h_max": (amm.WireBank(P, 1), dict(method="adaptive", h_max=1e-8, max_steps=10**10)),
        "rk4, tiny dt": (amm.WireBank(P, 1), dict(dt=1e-9, max_steps=10**11)),
        "rk4, long table": (amm.WireBank(P, 1, load=amm.Load.prescribed(t, 1e-4 * np.sin(t))), dict(dt=1e-5)),
        "temperature ramp": (amm.WireBank(P, 1), dict(temperature=90.0, dt=1e-9, max_steps=10**11)),
    }
    bank, kw = calls[sys.argv[1]]
    sent = []
    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(0.3, fire).start()
    try:
        bank.advance(50.0, current=0.2, **kw) if "temperature" not in kw else bank.advance(50.0, **kw)
        print(json.dumps(["finished", 0.0]))
    except KeyboardInterrupt:
        print(json.dumps(["interrupted", time.monotonic() - sent[0]]))
    """
)

KINDS = ["adaptive, tiny h_max", "rk4, tiny dt", "rk4, long table", "temperature ramp"]


def _interrupt(kind: str) -> tuple[str, float]:
    done = subprocess.run([sys.executable, "-c", CHILD, kind], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    what, latency = json.loads(done.stdout.splitlines()[-1])
    return str(what), float(latency)


@pytest.mark.parametrize("kind", KINDS)
def test_ctrl_c_reaches_every_kind_of_long_call(kind: str) -> None:
    assert _interrupt(kind)[0] == "interrupted"


@pytest.mark.timing
@pytest.mark.parametrize("kind", KINDS)
def test_ctrl_c_arrives_within_two_seconds(kind: str) -> None:
    what, latency = _interrupt(kind)
    assert what == "interrupted" and latency < 2.0
