"""Issue 7 on `amm.simulate`: a failed run reports its status, bad arguments raise errors naming
them."""

from __future__ import annotations

from typing import Any

import amm
import numpy as np
import pytest

P = amm.WireParams.table_a1()


def test_a_good_run_records_finite_values_and_status_ok() -> None:
    trace = amm.simulate(P, schedule=[(0.05, {"current": 0.4}), (0.05, {})], record_every=1e-2)
    assert trace.status == 0
    assert len(trace.time) == 11
    for name in trace.fields():
        assert np.isfinite(getattr(trace, name)).all(), name


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"duration": -1.0}, "duration"),
    ({"duration": float("nan")}, "duration"),
    ({"duration": 0.01, "record_every": 0.0}, "record_every"),
    ({"duration": 0.01, "record_every": float("inf")}, "record_every"),
    ({"duration": 0.01, "current": float("nan")}, "current"),
    ({"duration": 0.01, "voltage": "14"}, "voltage"),
    ({"schedule": [(-0.1, {})]}, "schedule"),
    ({"duration": 0.01, "schedule": [(0.1, {})]}, "schedule"),
    ({}, "duration"),
])
def test_bad_arguments_name_themselves(kwargs: dict[str, Any], name: str) -> None:
    with pytest.raises((TypeError, ValueError), match=name):
        amm.simulate(P, **kwargs)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"schedule": [(0.1, None)]}, "schedule"),  # TypeError: argument of type 'NoneType' is not iterable
    ({"schedule": [0.1]}, "schedule"),  # TypeError: 'float' object is not subscriptable
    ({"schedule": [("0.1", {})]}, "schedule"),  # TypeError from np.isfinite
    ({"duration": 0.01, "record_every": "1e-3"}, "record_every"),  # TypeError from np.isfinite
    ({"duration": 0.01, "wires": 0}, "wires"),  # names channels_per_sds
    ({"duration": 10.0, "record_every": 1e-6}, "record_every"),  # 1e7 samples: refused up front
])
def test_malformed_arguments_name_themselves(kwargs: dict[str, Any], name: str) -> None:
    with pytest.raises((TypeError, ValueError), match=name):
        amm.simulate(P, **kwargs)
