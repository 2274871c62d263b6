"""Heat paths of a driven strand, bare or cast in silicone, as the controller's models see them.

Two things the hold needs from the wire's heat balance, from design values only (never the
simulated state):

* **the steady state** (`thermal_resistance`, `steady_power`): at steady state the strand's
  Joule power leaves through resistances in series. Bare (docs/model.md, heat balance):
  `R = 1 / (h S)` with `h = h0 + h2 T^2` and `S = pi d L`. Cast in silicone (docs/physics.md,
  "Silicone sheath"): the contact, the cylindrical shell from the wire's radius `r_w` to the
  cell's `r_c`, and the sheet's free surface,

      R = 1 / (G_c 2 pi r_w L) + ln(r_c / r_w) / (2 pi k L) + 1 / (h_out S_out),
      S_out = outer_area_ratio * 2 pi r_c L,

  which is also exactly the steady state of the core's shell discretisation (its faces are
  joined by the exact cylindrical resistance). Closed form; no shell count enters.
* **the transient of the cast** (`CastThermalModel`): the cast's heat capacity near the wire is
  several times the wire's, and the sheet's time constant `C_cell R` is minutes, so during a
  10 s hold the silicone is far from its steady state: the bare wire's lumped balance, fed the
  same power, is hundreds of kelvin off within seconds, and no single `h` fits both the first
  second and the minutes after it. The model is the same radial conduction as the core, in fewer
  geometric shells (`OBSERVER_SHELLS`), linear, and discretised exactly for a zero-order-hold
  input over one control period (`x <- Phi x + Gamma u`, `Phi = expm(A T)`): one small matrix
  product per period and channel, unconditionally stable, and with the same steady state as the
  closed form above.

Why a reduced model and not the core's bank as the observer's model: the observer runs on the
controller (the paper's STM32) from measured signals; a copy of the plant's bank (16 shells,
the phase kinetics and the mechanics of every wire, on the core's scalar path) would double the
cost of every hold and make the observer's error vanish by construction (the plant as its own
model), which hides what a real observer gets wrong. The reduced model's error against the core
is measured instead (tests/test_control_cast_thermal.py, docs/physics.md "Holding on the cast").
"""

from __future__ import annotations

import copy

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import positive, whole_number
from .._core import Sheath, WireParams
from .._extras import require
from ..errors import ParameterError

#: Shells of the observer's model of the cast. With 6 geometric shells the wire's rise after a
#: power step is within 3 % of the core's converged cell at 10 ms and within 1 % from 0.1 s on
#: (docs/physics.md, "Silicone sheath", shell table: the error falls as the square of the shell
#: width); the observer's other errors (the power and latent heat read from the sampling
#: voltage) are larger.
OBSERVER_SHELLS = 6


def wire_surface(params: WireParams) -> float:
    """The strand's lateral surface `pi d L`, m^2."""
    return float(np.pi * params.diameter * params.length)


def wire_heat_capacity(params: WireParams) -> float:
    """The strand's heat capacity `rho c pi d^2 L / 4`, J/K."""
    return float(params.density * params.specific_heat * np.pi * params.diameter**2 / 4 * params.length)


def thermal_resistance(
    params: WireParams, sheath: Sheath | None = None, temperature: float | None = None
) -> float:
    """Steady thermal resistance from one strand to the ambient, K/W (module docstring): bare,
    `1 / ((h0 + h2 T^2) pi d L)` at `temperature` (C; needed only when `h2` is not 0); cast,
    the series contact + shell + free surface of `sheath`."""
    if sheath is None:
        t = params.ambient_temperature if temperature is None else float(temperature)
        return float(1.0 / ((params.h0 + params.h2 * t**2) * wire_surface(params)))
    r_w = params.diameter / 2
    r_c = sheath.cell_radius
    if r_c < r_w:
        raise ParameterError(
            f"invalid `cell_radius`: {r_c} m (allowed: at least the wire's radius {r_w} m)",
            field="cell_radius",
            value=r_c,
            allowed=f">= {r_w} m",
        )
    length = params.length
    contact = 1.0 / (sheath.contact_conductance * 2 * np.pi * r_w * length)
    shell = np.log(r_c / r_w) / (2 * np.pi * sheath.conductivity * length)
    outer = 1.0 / (sheath.outer_h * sheath.outer_area_ratio * 2 * np.pi * r_c * length)
    return float(contact + shell + outer)


def steady_power(params: WireParams, sheath: Sheath | None, temperature: float) -> float:
    """Joule power that holds one strand at `temperature` (C) at steady state, W: bare
    `(h0 + h2 T^2) S (T - T0)`, cast `(T - T0) / R` with the series resistance."""
    rise = float(temperature) - params.ambient_temperature
    if sheath is None:
        # the lumped balance as written (docs/model.md), not rise / R: same value, same bits as before
        return float((params.h0 + params.h2 * temperature**2) * wire_surface(params) * rise)
    return rise / thermal_resistance(params, sheath)


def _cast_network(
    params: WireParams, sheath: Sheath, shells: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """The radial conduction of `CastThermalModel` (its docstring) as `dx/dt = A x + e0 P / C_0`
    for the rises `x` over the ambient: the system matrix `A`, the node heat capacities (J/K)
    and the conductance from the wire to the first shell's centre (W/K). `shells` is checked
    here, for every model built on the network."""
    n = whole_number("shells", shells)
    r_w, r_c, length = params.diameter / 2, sheath.cell_radius, params.length
    thermal_resistance(params, sheath)  # validates the cell against the wire
    two_pi_kl = 2 * np.pi * sheath.conductivity * length
    half = 0.5 * np.log(r_c / r_w) / n / two_pi_kl
    contact = 1.0 / (sheath.contact_conductance * 2 * np.pi * r_w * length)
    faces = r_w * (r_c / r_w) ** (np.arange(n + 1) / n)
    cap = np.concatenate(
        [
            [wire_heat_capacity(params)],
            sheath.density * sheath.specific_heat * np.pi * np.diff(faces**2) * length,
        ]
    )
    links = np.concatenate([[1.0 / (contact + half)], np.full(n - 1, 1.0 / (2 * half))])
    outer = 1.0 / (half + 1.0 / (sheath.outer_h * sheath.outer_area_ratio * 2 * np.pi * r_c * length))
    k = np.zeros((n + 1, n + 1))
    for j, g in enumerate(links):
        k[j, j] += g
        k[j + 1, j + 1] += g
        k[j, j + 1] -= g
        k[j + 1, j] -= g
    k[n, n] += outer
    return -k / cap[:, None], cap, float(links[0])


class CastThermalModel:
    """Reduced-order radial conduction of a strand cast in `sheath` (module docstring),
    vectorised over arrays of strands of any `shape`, advanced one control `period` at a time.

    Nodes: the wire (0) and `shells` geometric shells of silicone (faces
    `r_j = r_w (r_c/r_w)^(j/N)`, one temperature at each log-centre), joined by the exact
    cylindrical resistances, the first through the contact conductance, the last to the ambient
    through half a shell and the free surface; the same discretisation as the core's cell with
    fewer shells. `advance(power)` applies a Joule power per strand (W, held over the period) at
    the wire node; `wire` is the wire's temperature (C)."""

    def __init__(
        self,
        params: WireParams,
        sheath: Sheath,
        period: float,
        shape: tuple[int, ...],
        shells: int = OBSERVER_SHELLS,
    ) -> None:
        positive("period", period)
        a, cap, first_link = _cast_network(params, sheath, shells)
        require("the cast thermal model", "identify", "scipy")
        from scipy.linalg import expm  # an optional dependency: only a cast AMM needs it

        self.transition = expm(a * period)
        # zero-order hold of a power at node 0: Gamma = A^-1 (Phi - I) e0 / C0
        self.input = np.linalg.solve(a, (self.transition - np.eye(cap.size))[:, 0] / cap[0])
        self.capacity = cap
        self.first_link = first_link
        self.period = float(period)
        self.ambient = params.ambient_temperature
        self.rise = np.zeros((*shape, cap.size))

    @property
    def wire(self) -> NDArray[np.float64]:
        """The wire's temperature, C."""
        return self.ambient + self.rise[..., 0]

    def advance(self, power: ArrayLike) -> None:
        """One period with `power` (W per strand, broadcast to the shape) at the wire."""
        u = np.asarray(power, dtype=float)
        self.rise = self.rise @ self.transition.T + u[..., None] * self.input

    def holding_power(self, temperature: ArrayLike | None = None) -> NDArray[np.float64]:
        """Power that holds the wire at `temperature` (C; default where the model has it) with
        the cast as it is now, W per strand: the heat the wire passes to the first shell,
        `G_01 (T - T_1)` (the wire's own heat capacity then needs nothing). It falls, as the cast
        warms, to the steady `steady_power`."""
        t = self.wire if temperature is None else np.asarray(temperature, dtype=float)
        return self.first_link * (t - self.ambient - self.rise[..., 1])


class JouleHeatModel:
    """A strand's temperature from its Joule power alone, bare or cast in `sheath`, vectorised over
    strands of any `shape`: the watchdog's heat model of its on-time check (`Watchdog`,
    `overheat_temperature`).

    Bare: the lumped wire, `C dT/dt = P - h0 S (T - T0)` (time constant `C / (h0 S)`, 2.0 s for
    Table A1 in still air; the `h2 T^2` part of the loss is left out, which only raises the
    model's temperature). Cast: the radial conduction of `CastThermalModel` (`shells` geometric
    shells, the same network). No latent heat: the transformation only absorbs heat, so for a
    wire fed the model's power the model is at least as hot as the wire. `step(power, seconds)`
    holds `power` (W per strand) over `seconds` and is exact for that (`x <- Phi x + Gamma P`,
    `Phi = expm(A t)`; the matrices of each step length are kept); `wire` is the wire's
    temperature (C)."""

    def __init__(
        self,
        params: WireParams,
        sheath: Sheath | None,
        shape: tuple[int, ...],
        shells: int = OBSERVER_SHELLS,
    ) -> None:
        if sheath is None:
            cap = np.array([wire_heat_capacity(params)])
            self._a = np.array([[-params.h0 * wire_surface(params) / cap[0]]])
        else:
            self._a, cap, _link = _cast_network(params, sheath, shells)
        self.capacity = cap
        self.ambient = params.ambient_temperature
        self.rise = np.zeros((*shape, cap.size))
        self._steps: dict[float, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}

    @property
    def wire(self) -> NDArray[np.float64]:
        """The wire's temperature, C."""
        return self.ambient + self.rise[..., 0]

    def _matrices(self, seconds: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """`Phi` and `Gamma` of a step of `seconds`."""
        got = self._steps.get(seconds)
        if got is None:
            a = self._a
            if a.shape == (1, 1):
                phi = np.exp(a * seconds)  # bare: no scipy needed
            else:
                require("the cast heat model", "identify", "scipy")
                from scipy.linalg import expm

                phi = expm(a * seconds)
            gamma = np.linalg.solve(a, (phi - np.eye(a.shape[0]))[:, 0] / self.capacity[0])
            got = self._steps[seconds] = (phi, gamma)
        return got

    def step(self, power: ArrayLike, seconds: float) -> None:
        """`seconds` with `power` (W per strand, broadcast to the shape; 0: cooling) at the wire."""
        if positive("seconds", seconds, allow_zero=True) == 0:
            return
        phi, gamma = self._matrices(float(seconds))
        u = np.asarray(power, dtype=float)
        self.rise = self.rise @ phi.T + u[..., None] * gamma

    def time_to(self, temperature: float, power: float, limit_s: float = 600.0) -> float:
        """Seconds a strand at the ambient takes to reach `temperature` (C) at a constant `power`
        (W), to 1 ms (inf if not within `limit_s`): how long a stuck-on drive runs before the
        on-time check cuts it."""
        model = copy.copy(self)  # shares the step matrices, not the state
        model.rise = np.zeros(self.capacity.size)
        dt, t = 1e-3, 0.0
        # coarse steps, then back one and fine ones: the rise is monotone at constant power
        for big in (1.0, 0.05, dt):
            while t < limit_s:
                before = model.rise.copy()
                model.step(power, big)
                if model.wire >= temperature:
                    model.rise = before
                    break
                t += big
            else:
                return float("inf")
        return t + dt
