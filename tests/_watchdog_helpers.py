"""Watchdogs with only the checks under test, shared by the watchdog tests."""

from __future__ import annotations

from typing import Any

from amm.control import Watchdog

#: Every check of the default `Watchdog` but the on-time check, switched off (a test of one check
#: switches it on again; the on-time check is `max_on_time`, or the heat model's
#: `overheat_temperature`).
ALL_BUT_ON_TIME_OFF: dict[str, Any] = {
    "resistance_rise": None,
    "current_limit": None,
    "missing_limit": None,
    "range_margin": None,
    "noise_limit": None,
    "implausible_margin": None,
}


def with_only(**checks: Any) -> Watchdog:
    """A watchdog with every check off (the on-time check too) but `checks`."""
    return Watchdog(**{"max_on_time": None, **ALL_BUT_ON_TIME_OFF, **checks})
