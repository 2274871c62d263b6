"""The wires' constitutive law and installed state, as the matrix and the ankle build their banks.

`liang_rogers` is the paper's rate form (docs/model.md); `brinson` the total form with two
martensites (docs/physics.md, "Two martensites in the bank"), whose installed state matters: only
detwinned martensite recovers strain on heating, and only twinned martensite can be stretched by
the antagonist.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .._core import WireParams
from ..errors import ParameterError

#: The laws the core offers.
CONSTITUTIVE = ("liang_rogers", "brinson")
#: Step of the `brinson` law's own implicit (trapezoidal) step for the paper's protocols, s, while
#: the wires are driven and while they cool: on the cast SDS's 14 V / 300 ms pulse and 6 s of
#: cooling these agree with 1e-4 s throughout to 2e-6 K in the peak wire temperature and 0.2 um
#: in the contraction after the cooling (ours, measured).
BRINSON_DT = 2e-4
BRINSON_COOLING_DT = 1e-3
#: The installed phases of a `brinson` wire.
INITIAL_MARTENSITE = ("detwinned", "twinned", "austenite")


def half_detwinning_pre_strain(params: WireParams) -> float:
    """The pre-stretch (strain from the austenite length) that leaves a twinned wire half
    detwinned: `eps_L / 2` of transformation strain plus the elastic strain at the middle of the
    detwinning band, where the cosine kinetics give `xi_S = 1/2`:
    `eps_L / 2 + (s_s + s_f) / (2 E_M)` (0.0284 for Table A1 with 70/120 MPa)."""
    s_mid = 0.5 * (params.detwin_start_stress + params.detwin_finish_stress)
    return 0.5 * params.eps_r + s_mid / params.e_m


@dataclass(frozen=True)
class WireLaw:
    """The wires' law (`constitutive`) and, for `brinson`, how they are installed:
    `initial_martensite` ("detwinned", "twinned" or "austenite") and `pre_strain` (strain from
    the austenite length the wire is stretched to and unloaded from before it is installed;
    None: none). `liang_rogers` has no installed state to choose (its martensite is the
    stretched one)."""

    constitutive: str = "liang_rogers"
    initial_martensite: str = "detwinned"
    pre_strain: float | None = None

    def __post_init__(self) -> None:
        if self.constitutive not in CONSTITUTIVE:
            raise ParameterError(
                f"invalid `constitutive`: {self.constitutive!r} (allowed: {', '.join(CONSTITUTIVE)})",
                field="constitutive",
                value=self.constitutive,
                allowed=", ".join(CONSTITUTIVE),
            )
        if self.initial_martensite not in INITIAL_MARTENSITE:
            raise ParameterError(
                f"invalid `initial_martensite`: {self.initial_martensite!r} "
                f"(allowed: {', '.join(INITIAL_MARTENSITE)})",
                field="initial_martensite",
                value=self.initial_martensite,
                allowed=", ".join(INITIAL_MARTENSITE),
            )
        if self.pre_strain is not None and not (
            math.isfinite(self.pre_strain) and 0 <= self.pre_strain < 0.2
        ):
            raise ParameterError(
                f"invalid `pre_strain`: {self.pre_strain!r} (allowed: None or a strain in [0, 0.2))",
                field="pre_strain",
                value=self.pre_strain,
                allowed="None or [0, 0.2)",
            )
        if self.constitutive == "liang_rogers" and (
            self.initial_martensite != "detwinned" or self.pre_strain is not None
        ):
            raise ParameterError(
                f"invalid installed state for liang_rogers: initial_martensite={self.initial_martensite!r}, "
                f"pre_strain={self.pre_strain!r} (allowed: the defaults, 'detwinned' and None; the rate "
                "form's martensite is always the stretched one)",
                field="initial_martensite",
                value=self.initial_martensite,
                allowed="detwinned",
            )

    @classmethod
    def antagonist(cls, params: WireParams) -> WireLaw:
        """`brinson` wires installed for an antagonistic pair: twinned and pre-stretched half way
        through the detwinning band (`half_detwinning_pre_strain`), so that each side can recover
        half its transformation strain on heating and be stretched by as much by the other side.
        A choice: the paper does not state how its wires were installed."""
        return cls("brinson", "twinned", half_detwinning_pre_strain(params))

    @property
    def detwins(self) -> bool:
        """Whether a cold wire can be stretched by detwinning (the `brinson` law)."""
        return self.constitutive == "brinson"

    def bank_kwargs(self) -> dict[str, Any]:
        """The `WireBank` keywords of this law (none for `liang_rogers`: the default path)."""
        if self.constitutive == "liang_rogers":
            return {}
        out: dict[str, Any] = {
            "constitutive": self.constitutive,
            "initial_martensite": self.initial_martensite,
        }
        if self.pre_strain is not None:
            out["pre_strain"] = self.pre_strain
        return out

    def solver(self, rtol: float = 1e-6, atol: float = 1e-8, *, cooling: bool = False) -> dict[str, Any]:
        """`WireBank.advance` keywords for the paper's protocols: the adaptive Dormand-Prince
        solver (`rtol`, `atol`) for `liang_rogers`; for `brinson`, its implicit step of
        `BRINSON_DT` (`BRINSON_COOLING_DT` when `cooling`, no drive), the core having no
        error-controlled step for it."""
        if self.constitutive == "liang_rogers":
            return {"method": "adaptive", "rtol": rtol, "atol": atol}
        return {"method": "rk4", "dt": BRINSON_COOLING_DT if cooling else BRINSON_DT}

    def describe(self) -> str:
        """One phrase for reports."""
        if self.constitutive == "liang_rogers":
            return "liang_rogers (the paper's rate form, eq. 4-8)"
        pre = "" if self.pre_strain is None else f", pre-stretched to {self.pre_strain * 100:.2f} %"
        return f"brinson (total form, two martensites), installed {self.initial_martensite}{pre}"
