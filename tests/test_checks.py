"""The single-argument checks (`amm._checks`): what each accepts, and that every refusal is a
`ParameterError` naming the argument, its value and what is allowed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from amm._checks import entries, keys, positive, whole_number
from amm.errors import ParameterError


def test_whole_numbers_are_integers_from_the_least_up() -> None:
    assert whole_number("n", 1) == 1 and type(whole_number("n", np.int64(7))) is int
    assert whole_number("n", 0, least=0) == 0
    for bad in (0, -3, True, 1.0, 2.5, "3", None, np.float64(2.0)):
        with pytest.raises(ParameterError) as e:
            whole_number("n", bad)
        assert (e.value.field, e.value.value, e.value.allowed) == ("n", bad, "an integer >= 1")
        assert str(e.value) == f"invalid `n`: {bad!r} (allowed: an integer >= 1)"
    with pytest.raises(ParameterError) as e:
        whole_number("every", 0, unit="periods")
    assert e.value.allowed == "an integer >= 1 periods"


def test_positive_numbers_are_finite_and_above_zero_or_zero_when_allowed() -> None:
    assert positive("t", 2) == 2.0 and positive("t", 0.0, allow_zero=True) == 0.0
    for bad, allow_zero in ((0.0, False), (-1e-300, True), (math.nan, True), (math.inf, False)):
        with pytest.raises(ParameterError) as e:
            positive("t", bad, allow_zero=allow_zero)
        assert e.value.field == "t" and (e.value.value == bad or math.isnan(bad))
        assert e.value.allowed == ("finite and >= 0 s" if allow_zero else "finite and > 0 s")


def test_entries_and_keys_outside_the_allowed_names_are_refused_by_name() -> None:
    entries("record", ["a", "b"], ("a", "b", "c"))
    keys("rig", {"load": 1}, ("load", "sheath"))
    with pytest.raises(ParameterError) as e:
        entries("record", ["a", "x"], ("a", "b"))
    assert (e.value.field, e.value.value, e.value.allowed) == ("record", "x", "a, b")
    with pytest.raises(ParameterError) as e:
        keys("bounds", {"a_s": (1, 2), "h9": (3, 4)}, ["a_s"], what="the fitted names")
    assert (e.value.field, e.value.value, e.value.allowed) == ("bounds.h9", (3, 4), "a_s")
    assert "allowed: the fitted names a_s" in str(e.value)
