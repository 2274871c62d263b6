"""Independent scalar reference of the total-form law with two martensites.

Written from the specification (``docs/physics.md``: "Two martensites", its law, kinetics,
memory and installation; "Two martensites in the bank" for the installed length, slack wires
and the readouts; ``docs/model.md``, "Default parameters" for the values), not from the
``amm`` source, so that it can check ``amm`` from outside. Plain ``math`` scalars, one wire at a
time, and ``scipy.optimize.brentq`` for every root.

Law, per wire, with ``eps`` the strain from the stress-free austenite length ``L_A``:

    sigma = E(xi) (eps - eps_L xi_S),   xi = xi_S + xi_T
    E(xi) = E_A + xi (E_M - E_A)   (linear)   or   1/E = xi/E_M + (1 - xi)/E_A   (Reuss)

Three cosine branches, each with an anchor (angle, fractions) and a frontier (the furthest angle
it has moved to); every angle clamped to [0, pi]:

    reverse     phi   = a_A (T - A_s - sigma/C_A)                  moves while phi > frontier
                xi = xi_r (1 + cos phi)/(1 + cos phi_r), xi_S : xi_T held at the anchor's ratio
    detwinning  theta = pi (s_f + C_M (T - M_s)+ - sigma)/(s_f - s_s)   moves while theta < frontier
                1 - xi_S = (1 - xi_Sr)(1 - cos theta)/(1 - cos theta_r),
                xi_T = xi_Tr (1 - xi_S)/(1 - xi_Sr)
    thermal     psi   = a_M (T - M_f)                              moves while psi < frontier
                A = A_r (1 - cos psi)/(1 - cos psi_r) (A = 1 - xi), the new martensite detwinned
                in the share w = (1 - cos(pi u))/2, u = clamp((sigma - s_s)/(s_f - s_s), 0, 1)

The branch that moves gets its frontier at its angle; when the fractions move, every idle branch
is re-anchored at the new fractions and at its present angle, which is also its new frontier (a
minor loop starts where it is). The reverse branch takes priority. The detwinning and thermal
branches can both be past their frontiers at once (cooling below M_s under a stress inside the
detwinning band, after stress-induced martensite formed above M_s put the detwinning frontier at
that stress): then the detwinning moves first and the thermal branch transforms its share of the
austenite left, ``A (1 - cos psi)/(1 - cos psi_front)`` (the same as the anchored form while no
other branch moved), so the fractions stay continuous in sigma; both are then anchored anew at
the state they reached. A wire whose strain is below its stress-free strain is slack (sigma = 0, phases
at zero stress).

Installation: a wire built in one phase at ``(T, sigma_0)`` has ``eps_install = sigma_0/E +
eps_L xi_S`` and ``L_A = L0/(1 + eps_install)``; its contraction is ``L0 - L``.

An SDS of parallel wires (one contraction ``x``) carries ``F(x)``: ``sum A_j sigma_j(x) = F(x)``,
solved by bisection in ``x`` (the stresses fall as ``x`` grows). The state is advanced by small
steps of the drive (temperature, prescribed contraction); the law being rate independent, the
steps only place the branch switches.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

from scipy.optimize import brentq

#: docs/model.md, "Default parameters" (paper Table A1) and the detwinning stresses.
DEFAULTS: dict[str, float] = {
    "d": 0.15e-3,
    "L0": 0.080,
    "E_A": 83e9,
    "E_M": 28e9,
    "eps_L": 0.05,
    "C_A": 12e6,
    "C_M": 10e6,
    "A_s": 71.5,
    "A_f": 79.7,
    "M_s": 54.5,
    "M_f": 41.4,
    "s_s": 70e6,
    "s_f": 120e6,
}

REVERSE, DETWIN, THERMAL = "reverse", "detwin", "thermal"
_TINY = 1e-14
#: A branch moves only once its angle is this far past its frontier (rad): the stress roots carry
#: about 1e-11 rad of noise, which must not count as a move of the detwinning branch (it would
#: re-anchor the thermal branch and skip that step's transformation).
_PAST = 1e-9


@dataclass
class Anchor:
    angle: float
    xi_s: float
    xi_t: float
    front: float


@dataclass
class State:
    xi_s: float
    xi_t: float
    anchors: dict[str, Anchor] = field(default_factory=dict)


class Wire:
    def __init__(self, params: Mapping[str, float] | None = None, rule: str = "linear") -> None:
        p = {**DEFAULTS, **(params or {})}
        unknown = set(p) - set(DEFAULTS)
        if unknown:
            raise ValueError(f"unknown parameters {sorted(unknown)}")
        self.p = p
        self.rule = rule
        self.area = math.pi * p["d"] ** 2 / 4.0
        self.a_A = math.pi / (p["A_f"] - p["A_s"])
        self.a_M = math.pi / (p["M_s"] - p["M_f"])

    # --- the law -----------------------------------------------------------------------
    def modulus(self, xi: float) -> float:
        e_a, e_m = self.p["E_A"], self.p["E_M"]
        if self.rule == "reuss":
            return 1.0 / (xi / e_m + (1.0 - xi) / e_a)
        return e_a + xi * (e_m - e_a)

    def angles(self, T: float, sigma: float) -> dict[str, float]:
        p = self.p

        def clip(a: float) -> float:
            return min(max(a, 0.0), math.pi)

        return {
            REVERSE: clip(self.a_A * (T - p["A_s"] - sigma / p["C_A"])),
            DETWIN: clip(
                math.pi * (p["s_f"] + p["C_M"] * max(T - p["M_s"], 0.0) - sigma) / (p["s_f"] - p["s_s"])
            ),
            THERMAL: clip(self.a_M * (T - p["M_f"])),
        }

    def share(self, sigma: float) -> float:
        u = min(max((sigma - self.p["s_s"]) / (self.p["s_f"] - self.p["s_s"]), 0.0), 1.0)
        return 0.5 * (1.0 - math.cos(math.pi * u))

    def anchored(self, xi_s: float, xi_t: float, T: float, sigma: float) -> State:
        ang = self.angles(T, sigma)
        return State(xi_s, xi_t, {k: Anchor(a, xi_s, xi_t, a) for k, a in ang.items()})

    def phases(
        self, st: State, T: float, sigma: float
    ) -> tuple[float, float, tuple[str, ...], dict[str, float]]:
        """(xi_S, xi_T, the branches that move, the angles) at (T, sigma) from ``st``."""
        ang = self.angles(T, sigma)
        r = st.anchors[REVERSE]
        xi_r = r.xi_s + r.xi_t
        if ang[REVERSE] > r.front + _PAST and xi_r > _TINY and 1.0 + math.cos(r.angle) > _TINY:
            scale = (1.0 + math.cos(ang[REVERSE])) / (1.0 + math.cos(r.angle))
            return r.xi_s * scale, r.xi_t * scale, (REVERSE,), ang
        xi_s, xi_t, moved = st.xi_s, st.xi_t, ()
        d = st.anchors[DETWIN]
        if ang[DETWIN] < d.front - _PAST and d.xi_s < 1.0 - _TINY and 1.0 - math.cos(d.angle) > _TINY:
            rest = (1.0 - d.xi_s) * (1.0 - math.cos(ang[DETWIN])) / (1.0 - math.cos(d.angle))
            xi_s, xi_t, moved = 1.0 - rest, d.xi_t * rest / (1.0 - d.xi_s), (DETWIN,)
        t = st.anchors[THERMAL]
        aus = 1.0 - xi_s - xi_t
        if ang[THERMAL] < t.front - _PAST and aus > _TINY and 1.0 - math.cos(t.front) > _TINY:
            # From the frontier: equal to A_r (1 - cos psi)/(1 - cos psi_r) while no other
            # branch moved, and the austenite the detwinning left when it did.
            formed = aus * (1.0 - (1.0 - math.cos(ang[THERMAL])) / (1.0 - math.cos(t.front)))
            w = self.share(sigma)
            xi_s, xi_t, moved = xi_s + w * formed, xi_t + (1.0 - w) * formed, (*moved, THERMAL)
        return xi_s, xi_t, moved, ang

    def commit(self, st: State, T: float, sigma: float) -> State:
        xi_s, xi_t, moved, ang = self.phases(st, T, sigma)
        if not moved:
            return st
        anchors = {}
        for k, a in st.anchors.items():
            if k in moved and len(moved) == 1:
                anchors[k] = replace(a, front=ang[k])
            else:  # idle, or both forward branches moved: anchored anew where they are
                anchors[k] = Anchor(ang[k], xi_s, xi_t, ang[k])
        return State(xi_s, xi_t, anchors)

    def free_strain(self, st: State, T: float) -> float:
        return self.p["eps_L"] * self.phases(st, T, 0.0)[0]

    def stress(self, st: State, eps: float, T: float) -> float:
        """The stress at strain ``eps`` (from L_A) on the branches of ``st``; 0 when slack."""
        p = self.p

        def f(s: float) -> float:
            xi_s, xi_t, _, _ = self.phases(st, T, s)
            return s - self.modulus(xi_s + xi_t) * (eps - p["eps_L"] * xi_s)

        if f(0.0) >= 0.0:
            return 0.0
        hi = max(p["E_A"], p["E_M"]) * eps + 1.0
        return brentq(f, 0.0, hi, xtol=1e-7, rtol=1e-15, maxiter=500)

    def install(self, kind: str, T: float, sigma: float) -> tuple[State, float]:
        """The installed state and L_A (docs/physics.md, "Parameters and installation")."""
        xi_s, xi_t = {"detwinned": (1.0, 0.0), "twinned": (0.0, 1.0), "austenite": (0.0, 0.0)}[kind]
        st = self.anchored(xi_s, xi_t, T, sigma)
        eps = sigma / self.modulus(xi_s + xi_t) + self.p["eps_L"] * xi_s
        return st, self.p["L0"] / (1.0 + eps)


@dataclass
class Sample:
    t: float
    x: float
    T: list[float]
    sigma: list[float]
    xi_s: list[float]
    xi_t: list[float]
    length: list[float]
    taut: list[bool]


class SDS:
    """Parallel wires sharing one contraction ``x`` (from the installed length L0)."""

    def __init__(
        self,
        params: Sequence[Mapping[str, float]],
        kind: str,
        T0: Sequence[float],
        install_stress: float,
        rule: str = "linear",
    ) -> None:
        self.wires = [Wire(p, rule) for p in params]
        self.T = list(T0)
        inst = [w.install(kind, T, install_stress) for w, T in zip(self.wires, self.T, strict=True)]
        self.states = [s for s, _ in inst]
        self.la = [la for _, la in inst]
        self.x = 0.0
        self.t = 0.0

    def _strain(self, j: int, x: float) -> float:
        return (self.wires[j].p["L0"] - x) / self.la[j] - 1.0

    def tension(self, x: float) -> float:
        return sum(
            w.area * w.stress(st, self._strain(j, x), self.T[j])
            for j, (w, st) in enumerate(zip(self.wires, self.states, strict=True))
        )

    def _commit_at(self, x: float) -> None:
        self.x = x
        for j, w in enumerate(self.wires):
            eps = self._strain(j, x)
            sigma = w.stress(self.states[j], eps, self.T[j])
            self.states[j] = w.commit(self.states[j], self.T[j], sigma)

    def settle(self, force: Callable[[float], float] | None = None, x_fixed: float | None = None) -> None:
        """Equilibrium with the load ``force(x)`` or at the contraction ``x_fixed``; a slack SDS
        under a prescribed contraction takes its longest wire's free length."""
        if x_fixed is not None:
            x = x_fixed
            if self.tension(x) <= 0.0:  # every wire slack: the SDS closes until its shortest is straight
                x = max(self._free_contraction(j) for j in range(len(self.wires)))
            self._commit_at(x)
            return
        assert force is not None
        g = lambda x: self.tension(x) - force(x)  # noqa: E731
        lo, hi = self.x - 1e-4, self.x + 1e-4
        while g(lo) < 0.0:
            lo -= 2.0 * (hi - lo)
        while g(hi) > 0.0:
            hi += 2.0 * (hi - lo)
        self._commit_at(brentq(g, lo, hi, xtol=1e-16, rtol=1e-15, maxiter=500))

    def _free_contraction(self, j: int) -> float:
        w = self.wires[j]
        return w.p["L0"] - self.la[j] * (1.0 + w.free_strain(self.states[j], self.T[j]))

    def sample(self) -> Sample:
        sig, length, taut = [], [], []
        for j, w in enumerate(self.wires):
            eps = self._strain(j, self.x)
            s = w.stress(self.states[j], eps, self.T[j])
            sig.append(s)
            taut.append(s > 0.0)
            free = w.free_strain(self.states[j], self.T[j])
            length.append(self.la[j] * (1.0 + (eps if s > 0.0 else free)))
        return Sample(
            self.t,
            self.x,
            list(self.T),
            sig,
            [s.xi_s for s in self.states],
            [s.xi_t for s in self.states],
            length,
            taut,
        )

    def ramp(
        self,
        duration: float,
        T_end: Sequence[float] | float,
        steps: int,
        force: Callable[[float], float] | None = None,
        x_of_t: Callable[[float], float] | None = None,
    ) -> list[Sample]:
        """Temperatures linear from the present ones to ``T_end`` over ``duration``, in ``steps``
        steps, with the load ``force(x)`` or the contraction ``x_of_t(t)``."""
        ends = [float(T_end)] * len(self.T) if isinstance(T_end, (int, float)) else list(T_end)
        starts = list(self.T)
        t0 = self.t
        out = []
        for m in range(1, steps + 1):
            f = m / steps
            self.T = [a + f * (b - a) for a, b in zip(starts, ends, strict=True)]
            self.t = t0 + f * duration
            if x_of_t is not None:
                self.settle(x_fixed=x_of_t(self.t))
            else:
                self.settle(force=force)
            out.append(self.sample())
        return out
