"""Peer: the kernel a numba expert writes for this model, vectorised across independent systems.

The same state, physics, counters and step logic as amm's RK4 on the paper's SDS (one chain of
one SDS with ``N_WIRES`` single-strand channels against a spring, current drive, cycle-averaged
duty): per wire temperature, martensite fraction, strain, stress, the three energy counters and
the plastic strain; per system the SDS contraction, the chain tension and the step count;
Liang-Rogers branches with their anchor, return-point memory and frontier; the bearing-capacity
term; the closed-form SDS solve; steps shortened to land just past a frontier (at most
``FRONT_SPLITS`` in a row) with the wires behind their frontier held out of transformation in
all its stages, and never beyond the stability limit; after every step the band ends (xi exactly
0 or 1 with the strain, stress and latent heat of the rest, exhausted branches), the frontier and
the peak temperature advanced, wires going slack or taking load again with the elastic
re-equilibration of the SDS, and the band ends that brings wires to.

How it is written (each a choice an expert makes):

- Structure of arrays in flat blocks of ``BLOCK`` systems: every quantity of a block is a row of
  ``N_WIRES * BLOCK`` (per wire) or ``BLOCK`` (per system) doubles, the system index innermost
  with unit stride, so every inner loop runs over independent systems and LLVM vectorises it at
  full width. The sums over the wires of an SDS are element-wise accumulations across systems.
- One flat workspace per thread holds the block being advanced: its constants, state and
  discrete memory (copied in once per call), the RK4 accumulators and the stage temporaries.
  Every access is one base pointer plus a compile-time offset, so LLVM proves all of them
  independent: no run-time alias checks, which with a dozen separate arrays exceed LLVM's
  threshold and leave the loop scalar.
- The whole time loop of a call is compiled; ``prange`` over one contiguous run of blocks per
  thread; nothing is allocated per step.
- An RK4 stage is two vector passes over the wires (state, heating, rates and the two sums of
  the SDS solve; then, after the closed-form solve per system, the derivatives) that accumulate
  ``k1 + 2 k2 + 2 k3 + k4`` as they go (in that order, so the rounding is amm's), and only the
  four variables the rates depend on (T, xi, eps, sigma) get a trial state. One division per
  wire and stage: a taut wire needs ``1/d`` of the coupled solve, a slack one ``lt q / d_slack``,
  and a select on the numerator and denominator gives either from one ``vdivpd``.
- No libm: sine by amm's odd polynomial. Selects on values computed either way (``a if c else
  b`` on two locals), finite checks by summing ``x - x`` (0 for every finite x, NaN otherwise).
- The discrete events (a branch reversal at a step's start, a wire going slack or taking load)
  are detected in the vector passes and handled by a scalar fix-up for the systems where they
  occur: a reversal re-anchors the branch and repeats the first stage for the block.
- No fused multiply-add by default, as amm (which uses none): the peer is bit-identical to amm.
  Contraction cannot be had at 1e-11 K: where wires are identical and unloaded, the sign of a
  stress of rounding size decides which wire stays taut, and at a band end a taut wire takes its
  transformation strain as stress, a slack one as length, so the rounding of one fused
  multiply-add moves temperatures by 1e-6 K (the tests' third case). ``AMM_PEER_BITWISE=0``
  compiles with ``fastmath={"contract"}`` (fused where LLVM finds mul + add; the branch angle
  never, `_angle`), for timing. No reassociation either way (a result does not depend on the
  vector width), ``error_model="numpy"`` (IEEE division without Python's zero check).
- LLVM's 256-bit preference for this class of CPU is kept: a 512-bit build (``NUMBA_CPU_FEATURES``
  set to the host's features plus ``-prefer-256-bit``) gives zmm code but ran at 0.7x the ymm
  build on an AVX-512 Xeon (benches/RESULTS.md).
"""

from __future__ import annotations

import math
import os

import numba
import numpy as np
from numba import njit, prange

N_WIRES = 8
#: Systems per block: a multiple of every vector width.
BLOCK = 16
PI = math.pi
FRONT_SPLITS = 8
K_FLOOR = 1e-9
#: How far (rad) behind its frontier a wire counts as having reached it (amm's `FRONT_GAP`).
FRONT_GAP = 1e-9
#: `h |lambda|` a fixed step may reach (amm's `RK4_STABLE`), and the most sub-steps a step of
#: `dt` is cut into at that limit before the system stops (amm's `MAX_SUBSTEPS`).
RK4_STABLE = 2.0
MAX_SUBSTEPS = 1000.0
#: Compile without FMA contraction (then bit-identical to amm, which uses none); the default.
BITWISE = os.environ.get("AMM_PEER_BITWISE", "1") == "1"

# per-wire constants (rows 0..NC-1 of a block)
(
    C_AREA,
    C_LENGTH,
    C_SURFACE,
    C_LAT_C,
    C_LAT_E,
    C_H0,
    C_H2,
    C_AMB,
    C_AA,
    C_BA,
    C_AM,
    C_BM,
    C_AS,
    C_MF,
    C_EA,
    C_DE,
    C_EPSR,
    C_RM,
    C_RA,
    C_ALM,
    C_ALA,
    C_TREF,
    C_INVB,
    C_TRIP,
    C_FAT,
    C_INVHC,
    C_INVL,
    C_AOL,
    C_HC,
) = range(29)
NC = 29
# per-wire state
T, XI, EPS, SIG, E_EL, E_LOSS, E_LAT, EPS_P = range(8)
NV = 8
# per-wire discrete memory
BRANCH, ANGLE, XI_R, TAUT, PEAK, COEF, FRONT, O_ANGLE, O_XI_R, O_FRONT, O_EXIT = range(11)
ND = 11
# per-system state
S_X, S_F, S_DC, S_K, S_F0, S_SCALE, S_T, S_STATUS, S_STEPS = range(9)
NS = 9

# workspace rows of N_WIRES * BLOCK: what is copied in, then the RK4 scratch
R_C = 0
R_Y = R_C + NC
R_D = R_Y + NV
R_I2F = R_D + ND
R_ACC = R_I2F + 1  # k1 + 2 k2 + 2 k3 + k4 of every state variable
R_KP = R_ACC + NV  # the last stage's derivatives of T, xi, eps, sigma
R_Q, R_LTQ, R_LSE, R_R, R_EM, R_ET, R_EPG = range(R_KP + 4, R_KP + 11)  # stage temporaries
R_YN = R_EPG + 1  # the step's end state
R_HOLD = R_YN + NV  # a held wire's frontier over a step ending at a frontier (NaN: not held)
N_WROWS = R_HOLD + 1
# workspace rows of BLOCK, after the wire rows: the per-system state, then scratch
S_KS, S_BS, S_XD, S_C, S_H, S_TNEW, S_ACX, S_ACF, S_XN, S_FN = range(NS, NS + 10)
S_SPLITS, S_LIVE, S_BAD, S_KEEP, S_BFLIP, S_EV, S_ANYT = range(NS + 10, NS + 17)
S_HOLD, S_ALONE, S_STABLE = range(NS + 17, NS + 20)
N_SROWS = NS + 20
WB = N_WIRES * BLOCK
SYS0 = N_WROWS * WB
WORKSPACE = SYS0 + N_SROWS * BLOCK

# Taylor coefficients of sin, as amm's `sin_quarter`.
S3, S5, S7, S9 = -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0
S11, S13, S15 = -1.0 / 39916800.0, 1.0 / 6227020800.0, -1.0 / 1307674368000.0
S17, S19, S21 = 1.0 / 355687428096000.0, -1.0 / 121645100408832000.0, 1.0 / 51090942171709440000.0

# (no cache for the contracted build: numba's cache index does not tell the two apart)
_JIT = {"fastmath": set() if BITWISE else {"contract"}, "error_model": "numpy", "cache": BITWISE}


@njit(inline="always", **_JIT)
def _w(row, w, b):
    """Workspace index of wire `w` of system `b` in a per-wire row."""
    return (row * N_WIRES + w) * BLOCK + b


@njit(inline="always", **_JIT)
def _s(row, b):
    """Workspace index of system `b` in a per-system row."""
    return SYS0 + row * BLOCK + b


@njit(inline="always", **_JIT)
def _c(wk, row, w, b):
    return wk[(row * N_WIRES + w) * BLOCK + b]


@njit(inline="always", **_JIT)
def _sin_quarter(r):
    """amm's `sin_quarter`: the inner polynomial by Estrin's scheme, in its order."""
    z = r * r
    z2 = z * z
    z4 = z2 * z2
    z8 = z4 * z4
    a0 = S3 + S5 * z
    a1 = S7 + S9 * z
    a2 = S11 + S13 * z
    a3 = S15 + S17 * z
    a4 = S19 + S21 * z
    b0 = a0 + a1 * z2
    b1 = a2 + a3 * z2
    p = (b0 + b1 * z4) + a4 * z8
    return r + r * z * p


@njit(fastmath=False, error_model="numpy", cache=BITWISE)
def _angle(a, t, origin, b, sig):
    """A branch's angle ``a (T - origin) + b sigma``, never contracted to a fused multiply-add:
    the rate compares it with the frontier, which is this angle of a step's end, and both must
    round alike (a wire a hair behind its frontier does not transform)."""
    return a * (t - origin) + b * sig


@njit(inline="always", **_JIT)
def _anchor_coef(cooling, angle, xi_r):
    half = 0.5 * angle if cooling else 0.5 * (PI - angle)
    weight = 1.0 - xi_r if cooling else xi_r
    s = _sin_quarter(half)
    norm = 2.0 * s * s
    return -weight / norm if norm > 1e-12 else 0.0


@njit(inline="always", **_JIT)
def _stage(wk, first, weight):
    """One RK4 stage of the block: the derivatives at ``Y + c KP`` (``c`` per system in row
    S_C; at ``Y`` when `first`), added to ACC with `weight` (ACC set when `first`), kept in KP.
    When `first`, S_BFLIP marks the systems with a wire whose heating rate contradicts its
    branch."""
    for b in range(BLOCK):
        wk[_s(S_KS, b)] = 0.0
        wk[_s(S_BS, b)] = 0.0
        wk[_s(S_BFLIP, b)] = 0.0
        wk[_s(S_STABLE, b)] = 0.0  # when `first`: the largest thermal rate of a wire
    # pass 1: trial state, heating, Liang-Rogers rate, the SDS's two sums
    for w in range(N_WIRES):
        for b in range(BLOCK):
            t = wk[_w(R_Y + T, w, b)]
            xi = wk[_w(R_Y + XI, w, b)]
            eps = wk[_w(R_Y + EPS, w, b)]
            sig = wk[_w(R_Y + SIG, w, b)]
            if not first:
                c = wk[_s(S_C, b)]
                t = t + c * wk[_w(R_KP + T, w, b)]
                xi = xi + c * wk[_w(R_KP + XI, w, b)]
                eps = eps + c * wk[_w(R_KP + EPS, w, b)]
                sig = sig + c * wk[_w(R_KP + SIG, w, b)]
            dtr = t - _c(wk, C_TREF, w, b)
            stretch = 1.0 + eps - _c(wk, C_EPSR, w, b)
            r = (
                (
                    xi * _c(wk, C_RM, w, b) * (1.0 + _c(wk, C_ALM, w, b) * dtr)
                    + (1.0 - xi) * _c(wk, C_RA, w, b) * (1.0 + _c(wk, C_ALA, w, b) * dtr)
                )
                * stretch
                * stretch
            )
            power = r * wk[_w(R_I2F, w, b)]
            h = _c(wk, C_H0, w, b) + _c(wk, C_H2, w, b) * t * t
            loss = h * _c(wk, C_SURFACE, w, b) * (t - _c(wk, C_AMB, w, b))
            q = (power - loss) * _c(wk, C_INVHC, w, b)
            cooling = wk[_w(R_D + BRANCH, w, b)] > 0.5
            a_m, a_a = _c(wk, C_AM, w, b), _c(wk, C_AA, w, b)
            b_m, b_a = _c(wk, C_BM, w, b), _c(wk, C_BA, w, b)
            m_f, a_s = _c(wk, C_MF, w, b), _c(wk, C_AS, w, b)
            # both branches' angles, then selects on values: a select between two loads would be
            # folded into a load from a selected address, which does not vectorise
            psi = _angle(a_m, t, m_f, b_m, sig)
            phi = _angle(a_a, t, a_s, b_a, sig)
            a = a_m if cooling else a_a
            bb = b_m if cooling else b_a
            sign = -1.0 if cooling else 1.0
            ang = psi if cooling else phi
            beyond = sign * (ang - wk[_w(R_D + FRONT, w, b)]) >= 0.0
            active = (sign * q > 0.0) & beyond & (ang > 0.0) & (ang < PI)
            sn = _sin_quarter(min(ang, PI - ang))
            coef_sn = wk[_w(R_D + COEF, w, b)] * sn
            dxi = coef_sn if active else 0.0
            lt = a * dxi
            ls = bb * dxi
            over = max(sig * _c(wk, C_INVB, w, b) - 1.0, 0.0)
            g = min(_c(wk, C_FAT, w, b) + _c(wk, C_TRIP, w, b) * over, 1.0)
            g = 0.0 if cooling else g
            e_mod = _c(wk, C_EA, w, b) + xi * _c(wk, C_DE, w, b)
            e_tr = _c(wk, C_EPSR, w, b) * (1.0 - g)
            taut = wk[_w(R_D + TAUT, w, b)] > 0.5
            ltq = lt * q
            base = 1.0 - lt * _c(wk, C_LAT_C, w, b)
            coupled = base + ls * e_mod * e_tr
            # taut: 1 / d of the coupled solve; slack: the free rate lt q / d_slack
            ratio = (1.0 if taut else ltq) / (coupled if taut else base)
            ks = _c(wk, C_AOL, w, b) * e_mod * (1.0 - e_tr * e_mod * ls * ratio)
            bs = _c(wk, C_AREA, w, b) * e_tr * e_mod * lt * q * ratio
            wk[_s(S_KS, b)] += ks if taut else 0.0
            wk[_s(S_BS, b)] += bs if taut else 0.0
            wk[_w(R_Q, w, b)] = q
            wk[_w(R_LTQ, w, b)] = ltq
            wk[_w(R_LSE, w, b)] = ls * e_mod
            wk[_w(R_R, w, b)] = ratio
            wk[_w(R_EM, w, b)] = e_mod
            wk[_w(R_ET, w, b)] = e_tr
            wk[_w(R_EPG, w, b)] = _c(wk, C_EPSR, w, b) * g
            if first:
                wk[_w(R_ACC + E_EL, w, b)] = power
                wk[_w(R_ACC + E_LOSS, w, b)] = loss
                wrong = (cooling & (q > 0.0)) | ((not cooling) & (q < 0.0))
                wk[_s(S_BFLIP, b)] += 1.0 if wrong else 0.0
                # amm's `stable_step`: |d q / d T| from convection and the resistance's change
                h2 = _c(wk, C_H2, w, b)
                conv = _c(wk, C_SURFACE, w, b) * (
                    _c(wk, C_H0, w, b) + h2 * t * t + 2.0 * h2 * t * (t - _c(wk, C_AMB, w, b))
                )
                r_m = xi * _c(wk, C_RM, w, b)
                r_a = (1.0 - xi) * _c(wk, C_RA, w, b)
                alm, ala = _c(wk, C_ALM, w, b), _c(wk, C_ALA, w, b)
                r0 = r_m * (1.0 + alm * dtr) + r_a * (1.0 + ala * dtr)
                joule = power * (r_m * alm + r_a * ala) / r0
                joule = joule if r0 > 0.0 else 0.0
                joule = max(joule, 0.0 - joule)
                conv = max(conv, 0.0 - conv)
                rate = wk[_s(S_STABLE, b)]
                wk[_s(S_STABLE, b)] = max(rate, (conv + joule) * _c(wk, C_INVHC, w, b))
            else:
                wk[_w(R_ACC + E_EL, w, b)] += weight * power
                wk[_w(R_ACC + E_LOSS, w, b)] += weight * loss
    # the closed-form SDS solve against the spring, per system
    for b in range(BLOCK):
        ks = wk[_s(S_KS, b)]
        bs = wk[_s(S_BS, b)]
        ik = 1.0 / max(ks, K_FLOOR)
        s_sum = 0.0 + ik
        c_sum = 0.0 + bs * ik
        kk = wk[_s(S_K, b)] * wk[_s(S_SCALE, b)]
        fdot = -kk * c_sum / (1.0 + kk * s_sum)
        fdot = fdot if wk[_s(S_DC, b)] > 0.5 else 0.0
        xd = -(fdot + bs) * ik
        wk[_s(S_XD, b)] = xd
        if first:
            wk[_s(S_ACX, b)] = xd
            wk[_s(S_ACF, b)] = fdot
        else:
            wk[_s(S_ACX, b)] += weight * xd
            wk[_s(S_ACF, b)] += weight * fdot
    # pass 2: the wires' derivatives given the SDS's contraction rate
    for w in range(N_WIRES):
        for b in range(BLOCK):
            xd = wk[_s(S_XD, b)]
            q = wk[_w(R_Q, w, b)]
            ratio = wk[_w(R_R, w, b)]
            e = wk[_w(R_EM, w, b)]
            et = wk[_w(R_ET, w, b)]
            lat_c = _c(wk, C_LAT_C, w, b)
            eps_taut = -xd * _c(wk, C_INVL, w, b)
            xi_taut = (wk[_w(R_LTQ, w, b)] + wk[_w(R_LSE, w, b)] * eps_taut) * ratio
            taut = wk[_w(R_D + TAUT, w, b)] > 0.5
            xidot = xi_taut if taut else ratio
            epsdot = eps_taut if taut else et * ratio
            sigdot = e * (eps_taut - et * xi_taut) if taut else 0.0
            d_t = q + lat_c * xidot
            d_lat = -_c(wk, C_LAT_E, w, b) * xidot
            d_p = wk[_w(R_EPG, w, b)] * max(-xidot, 0.0)
            wk[_w(R_KP + T, w, b)] = d_t
            wk[_w(R_KP + XI, w, b)] = xidot
            wk[_w(R_KP + EPS, w, b)] = epsdot
            wk[_w(R_KP + SIG, w, b)] = sigdot
            if first:
                wk[_w(R_ACC + T, w, b)] = d_t
                wk[_w(R_ACC + XI, w, b)] = xidot
                wk[_w(R_ACC + EPS, w, b)] = epsdot
                wk[_w(R_ACC + SIG, w, b)] = sigdot
                wk[_w(R_ACC + E_LAT, w, b)] = d_lat
                wk[_w(R_ACC + EPS_P, w, b)] = d_p
            else:
                wk[_w(R_ACC + T, w, b)] += weight * d_t
                wk[_w(R_ACC + XI, w, b)] += weight * xidot
                wk[_w(R_ACC + EPS, w, b)] += weight * epsdot
                wk[_w(R_ACC + SIG, w, b)] += weight * sigdot
                wk[_w(R_ACC + E_LAT, w, b)] += weight * d_lat
                wk[_w(R_ACC + EPS_P, w, b)] += weight * d_p


@njit(**_JIT)
def _switch_branches(wk, b):
    """Put the wires of system `b` on the branch their heating rate selects (amm's
    `update_wire_branch` / `switch_branch`: resume the saved anchor if xi has not moved)."""
    for w in range(N_WIRES):
        cooling = wk[_w(R_D + BRANCH, w, b)] > 0.5
        q = wk[_w(R_Q, w, b)]
        if (cooling and q > 0.0) or ((not cooling) and q < 0.0):
            to_cooling = not cooling
            t, sig, xi = wk[_w(R_Y + T, w, b)], wk[_w(R_Y + SIG, w, b)], wk[_w(R_Y + XI, w, b)]
            if to_cooling:
                angle = _angle(_c(wk, C_AM, w, b), t, _c(wk, C_MF, w, b), _c(wk, C_BM, w, b), sig)
            else:
                angle = _angle(_c(wk, C_AA, w, b), t, _c(wk, C_AS, w, b), _c(wk, C_BA, w, b), sig)
            angle = min(max(angle, 0.0), PI)
            la, lx, lf = wk[_w(R_D + ANGLE, w, b)], wk[_w(R_D + XI_R, w, b)], wk[_w(R_D + FRONT, w, b)]
            if abs(wk[_w(R_D + O_EXIT, w, b)] - xi) <= 1e-9:
                wk[_w(R_D + ANGLE, w, b)] = wk[_w(R_D + O_ANGLE, w, b)]
                wk[_w(R_D + XI_R, w, b)] = wk[_w(R_D + O_XI_R, w, b)]
                wk[_w(R_D + FRONT, w, b)] = wk[_w(R_D + O_FRONT, w, b)]
            else:
                wk[_w(R_D + ANGLE, w, b)] = angle
                wk[_w(R_D + XI_R, w, b)] = xi
                wk[_w(R_D + FRONT, w, b)] = angle
            coef = _anchor_coef(to_cooling, wk[_w(R_D + ANGLE, w, b)], wk[_w(R_D + XI_R, w, b)])
            wk[_w(R_D + COEF, w, b)] = coef
            wk[_w(R_D + BRANCH, w, b)] = 1.0 if to_cooling else 0.0
            wk[_w(R_D + O_ANGLE, w, b)] = la
            wk[_w(R_D + O_XI_R, w, b)] = lx
            wk[_w(R_D + O_FRONT, w, b)] = lf
            wk[_w(R_D + O_EXIT, w, b)] = xi


@njit(**_JIT)
def _settle_band_end(wk, w, b):
    """amm's `settle_band_end` for wire `w` of system `b`: a wire that reached the end of its
    band from inside it, or whose xi left [0, 1], ends exactly there, the difference transformed
    at once (latent heat, unrecoverable strain, and the transformation strain as stress if taut,
    as length if slack); an exhausted branch's frontier goes to the band's end. Whether xi moved."""
    ixi = _w(R_Y + XI, w, b)
    xi = wk[ixi]
    cooling = wk[_w(R_D + BRANCH, w, b)] > 0.5
    front = wk[_w(R_D + FRONT, w, b)]
    t, sig = wk[_w(R_Y + T, w, b)], wk[_w(R_Y + SIG, w, b)]
    reached = False
    if wk[_w(R_D + COEF, w, b)] != 0.0:
        if cooling:
            psi = _angle(_c(wk, C_AM, w, b), t, _c(wk, C_MF, w, b), _c(wk, C_BM, w, b), sig)
            reached = front > 0.0 and psi <= 0.0
        else:
            phi = _angle(_c(wk, C_AA, w, b), t, _c(wk, C_AS, w, b), _c(wk, C_BA, w, b), sig)
            reached = front < PI and phi >= PI
    exhausted = reached or (cooling and xi > 1.0) or ((not cooling) and xi < 0.0)
    target = (1.0 if cooling else 0.0) if exhausted else min(max(xi, 0.0), 1.0)
    moved = target != xi
    if moved:
        dxi = target - xi
        g = 0.0
        if not cooling:
            over = max(sig * _c(wk, C_INVB, w, b) - 1.0, 0.0)
            g = min(_c(wk, C_FAT, w, b) + _c(wk, C_TRIP, w, b) * over, 1.0)
        e_tr = _c(wk, C_EPSR, w, b) * (1.0 - g)
        xi_mid = xi + 0.5 * dxi
        wk[ixi] = xi + dxi
        wk[_w(R_Y + T, w, b)] = t + _c(wk, C_LAT_C, w, b) * dxi
        wk[_w(R_Y + E_LAT, w, b)] -= _c(wk, C_LAT_E, w, b) * dxi
        ip = _w(R_Y + EPS_P, w, b)
        wk[ip] = max(wk[ip] - _c(wk, C_EPSR, w, b) * g * dxi, 0.0)
        if wk[_w(R_D + TAUT, w, b)] > 0.5:
            wk[_w(R_Y + SIG, w, b)] = sig - (_c(wk, C_EA, w, b) + xi_mid * _c(wk, C_DE, w, b)) * e_tr * dxi
        else:
            wk[_w(R_Y + EPS, w, b)] += e_tr * dxi
    if exhausted:
        wk[_w(R_D + FRONT, w, b)] = 0.0 if cooling else PI
    return moved


@njit(**_JIT)
def _restore_equilibrium(wk, b):
    """amm's `restore_equilibrium`: shift the SDS's contraction elastically until its taut wires
    carry the chain's tension again."""
    k, scale = wk[_s(S_K, b)], wk[_s(S_SCALE, b)]
    tension, stiffness = 0.0, 0.0
    for w in range(N_WIRES):
        if wk[_w(R_D + TAUT, w, b)] > 0.5:
            e_mod = _c(wk, C_EA, w, b) + wk[_w(R_Y + XI, w, b)] * _c(wk, C_DE, w, b)
            tension += _c(wk, C_AREA, w, b) * wk[_w(R_Y + SIG, w, b)]
            stiffness += _c(wk, C_AREA, w, b) * e_mod / _c(wk, C_LENGTH, w, b)
    if stiffness > 0.0:
        load_k = k * scale
        delta = tension / stiffness
        if wk[_s(S_DC, b)] >= 0.5:
            rest = 1.0 / (1.0 / load_k + 0.0) if load_k > 0.0 else 0.0
            delta = (tension - wk[_s(S_F, b)]) / (stiffness + rest)
            wk[_s(S_F, b)] += rest * delta
        wk[_s(S_X, b)] += delta
        for w in range(N_WIRES):
            if wk[_w(R_D + TAUT, w, b)] > 0.5:
                e_mod = _c(wk, C_EA, w, b) + wk[_w(R_Y + XI, w, b)] * _c(wk, C_DE, w, b)
                wk[_w(R_Y + EPS, w, b)] -= delta / _c(wk, C_LENGTH, w, b)
                wk[_w(R_Y + SIG, w, b)] -= e_mod * delta / _c(wk, C_LENGTH, w, b)


@njit(**_JIT)
def _project_events(wk, b):
    """amm's `project` for system `b` when a wire or the chain goes slack or takes load again,
    or a wire is at its band end."""
    if wk[_s(S_F, b)] < 0.0:
        wk[_s(S_F, b)] = 0.0
        wk[_s(S_DC, b)] = 0.0
    x_s = wk[_s(S_X, b)]
    any_taut = False
    changed = False
    for w in range(N_WIRES):
        it, ixi, ieps, isig = _w(R_Y + T, w, b), _w(R_Y + XI, w, b), _w(R_Y + EPS, w, b), _w(R_Y + SIG, w, b)
        itaut = _w(R_D + TAUT, w, b)
        if _settle_band_end(wk, w, b) and wk[itaut] > 0.5:
            changed = True  # a taut wire's stress moved: the SDS is re-equilibrated below
        t, sig, front = wk[it], wk[isig], wk[_w(R_D + FRONT, w, b)]
        psi = min(max(_angle(_c(wk, C_AM, w, b), t, _c(wk, C_MF, w, b), _c(wk, C_BM, w, b), sig), 0.0), PI)
        phi = min(max(_angle(_c(wk, C_AA, w, b), t, _c(wk, C_AS, w, b), _c(wk, C_BA, w, b), sig), 0.0), PI)
        if wk[_w(R_D + BRANCH, w, b)] > 0.5:
            wk[_w(R_D + FRONT, w, b)] = psi if psi < front else front
        else:
            wk[_w(R_D + FRONT, w, b)] = phi if phi > front else front
        wk[_w(R_D + PEAK, w, b)] = max(wk[_w(R_D + PEAK, w, b)], t)
        e_mod = _c(wk, C_EA, w, b) + wk[ixi] * _c(wk, C_DE, w, b)
        if wk[itaut] > 0.5:
            if wk[isig] < 0.0:
                wk[ieps] -= wk[isig] / e_mod
                wk[isig] = 0.0
                wk[itaut] = 0.0
                changed = True
        else:
            eps_geo = _c(wk, C_EPSR, w, b) - x_s / _c(wk, C_LENGTH, w, b)
            if wk[ieps] <= eps_geo:
                wk[isig] = 0.0
                wk[ieps] = eps_geo
                wk[itaut] = 1.0
                changed = True
        any_taut |= wk[itaut] > 0.5
    if not any_taut:
        pulled_open = wk[_s(S_F, b)] > 0.0
        best, x_free = 0, (np.inf if pulled_open else -np.inf)
        for w in range(N_WIRES):
            xf = _c(wk, C_LENGTH, w, b) * (_c(wk, C_EPSR, w, b) - wk[_w(R_Y + EPS, w, b)])
            if (pulled_open and xf < x_free) or ((not pulled_open) and xf > x_free):
                x_free = xf
                best = w
        wk[_s(S_X, b)] = x_free
        wk[_w(R_D + TAUT, best, b)] = 1.0
        changed = True
    # A re-equilibration shifts every taut wire's stress, which can carry a heated wire past
    # its band end after its check: settle and re-equilibrate again until none is left.
    while changed:
        _restore_equilibrium(wk, b)
        changed = False
        for w in range(N_WIRES):
            if _settle_band_end(wk, w, b) and wk[_w(R_D + TAUT, w, b)] > 0.5:
                changed = True
    k, scale = wk[_s(S_K, b)], wk[_s(S_SCALE, b)]
    f = (wk[_s(S_F0, b)] + k * wk[_s(S_X, b)]) * scale
    if f >= 0.0:
        if wk[_s(S_DC, b)] < 0.5:
            wk[_s(S_F, b)] = f
        wk[_s(S_DC, b)] = 1.0
    else:
        wk[_s(S_F, b)] = 0.0
        wk[_s(S_DC, b)] = 0.0


@njit(inline="always", **_JIT)
def _step_sizes(wk, t_end, dt):
    """Each system's step after the first stage: an even partition of what is left of the call,
    or a step ending just past the first frontier a wire reaches (amm's `time_to_band_entry`
    and `past_front`). A system whose step ends at a frontier, or whose stability limit
    (`stable_step`) is below its step, leaves amm's lock-step and goes on alone for the rest of
    the call (S_ALONE), its steps then at most the stability limit; it stops (amm's
    `StepTooSmall`) when that limit is below `dt / MAX_SUBSTEPS`."""
    for b in range(BLOCK):
        wk[_s(S_H, b)] = math.inf
    for w in range(N_WIRES):
        for b in range(BLOCK):
            front = wk[_w(R_D + FRONT, w, b)]
            cooling = wk[_w(R_D + BRANCH, w, b)] > 0.5
            fresh = (front >= PI) if cooling else (0.0 >= front)
            exhausted = (0.0 >= front) if cooling else (front >= PI)
            tt, sig = wk[_w(R_Y + T, w, b)], wk[_w(R_Y + SIG, w, b)]
            tr, sr = wk[_w(R_KP + T, w, b)], wk[_w(R_KP + SIG, w, b)]
            a_m, b_m = _c(wk, C_AM, w, b), _c(wk, C_BM, w, b)
            a_a, b_a = _c(wk, C_AA, w, b), _c(wk, C_BA, w, b)
            psi = _angle(a_m, tt, _c(wk, C_MF, w, b), b_m, sig)
            phi = _angle(a_a, tt, _c(wk, C_AS, w, b), b_a, sig)
            gap = psi - min(front, PI) if cooling else max(front, 0.0) - phi
            rate_m = -(a_m * tr + b_m * sr)
            rate_a = a_a * tr + b_a * sr
            rate = rate_m if cooling else rate_a
            hit = (not (fresh | exhausted)) & (gap > FRONT_GAP) & (rate > 0.0)
            cand = gap / rate
            h = wk[_s(S_H, b)]
            wk[_s(S_H, b)] = min(h, cand) if hit else h
    for b in range(BLOCK):
        t = wk[_s(S_T, b)]
        left = t_end - t
        n_dt = max(math.ceil((left / dt) * (1.0 - 1e-12)), 1.0)
        h_dt = left / n_dt
        h_front = wk[_s(S_H, b)] * (1.0 + 1e-6) + 1e-12 * max(abs(t), 1e-3)
        rate = wk[_s(S_STABLE, b)]
        stable = RK4_STABLE / rate if rate > 0.0 else math.inf
        live = wk[_s(S_LIVE, b)] > 0.5
        alone = (wk[_s(S_ALONE, b)] > 0.5) | (h_front < h_dt) | (stable < h_dt)
        h_max = min(dt, stable)
        n_alone = max(math.ceil((left / h_max) * (1.0 - 1e-12)), 1.0)
        n = n_alone if alone else n_dt
        h_even = left / n
        fail = live & alone & (dt > MAX_SUBSTEPS * stable)
        splits = wk[_s(S_SPLITS, b)]
        split = (h_front < h_even) & (splits < FRONT_SPLITS)
        wk[_s(S_ALONE, b)] = 1.0 if alone & live else wk[_s(S_ALONE, b)]
        wk[_s(S_SPLITS, b)] = splits + 1.0 if split & live else 0.0
        wk[_s(S_TNEW, b)] = t + h_front if split else (t_end if n == 1.0 else t + h_even)
        h = h_front if split else h_even
        wk[_s(S_STATUS, b)] = 2.0 if fail else wk[_s(S_STATUS, b)]
        live = live & (not fail)
        wk[_s(S_LIVE, b)] = 1.0 if live else 0.0
        wk[_s(S_H, b)] = h if live else 0.0


@njit(**_JIT)
def _hold_behind_frontier(wk, b):
    """amm's `hold_behind_frontier` for system `b`, whose step ends at a frontier: every wire
    behind its branch's frontier is held out of transformation in all stages (its frontier moved
    out of reach, the frontier it had kept in R_HOLD)."""
    for w in range(N_WIRES):
        front = wk[_w(R_D + FRONT, w, b)]
        cooling = wk[_w(R_D + BRANCH, w, b)] > 0.5
        t, sig = wk[_w(R_Y + T, w, b)], wk[_w(R_Y + SIG, w, b)]
        if cooling:
            behind = _angle(_c(wk, C_AM, w, b), t, _c(wk, C_MF, w, b), _c(wk, C_BM, w, b), sig) - front > 0.0
        else:
            behind = front - _angle(_c(wk, C_AA, w, b), t, _c(wk, C_AS, w, b), _c(wk, C_BA, w, b), sig) > 0.0
        wk[_w(R_HOLD, w, b)] = front if behind else math.nan
        if behind:
            wk[_w(R_D + FRONT, w, b)] = -math.inf if cooling else math.inf
    wk[_s(S_HOLD, b)] = 1.0


@njit(**_JIT)
def _meet_frontier(wk, b):
    """After the projection of a step that ended at a frontier: a held wire that landed within
    FRONT_GAP of its frontier is on it (amm's `meet_frontier`)."""
    for w in range(N_WIRES):
        if math.isnan(wk[_w(R_HOLD, w, b)]):
            continue
        front = wk[_w(R_D + FRONT, w, b)]
        t, sig = wk[_w(R_Y + T, w, b)], wk[_w(R_Y + SIG, w, b)]
        if wk[_w(R_D + BRANCH, w, b)] > 0.5:
            psi = _angle(_c(wk, C_AM, w, b), t, _c(wk, C_MF, w, b), _c(wk, C_BM, w, b), sig)
            if psi > front and psi - front <= FRONT_GAP:
                wk[_w(R_D + FRONT, w, b)] = psi
        else:
            phi = _angle(_c(wk, C_AA, w, b), t, _c(wk, C_AS, w, b), _c(wk, C_BA, w, b), sig)
            if phi < front and front - phi <= FRONT_GAP:
                wk[_w(R_D + FRONT, w, b)] = phi


@njit(inline="always", **_JIT)
def _finish_step(wk):
    """The step's end state, checked finite and committed; the step-end projection (the
    scalar one for systems with an event or a step that ended at a frontier, frontier and peak
    for the others)."""
    for b in range(BLOCK):
        cst = wk[_s(S_H, b)] / 6.0
        xn = wk[_s(S_X, b)] + cst * wk[_s(S_ACX, b)]
        fn = wk[_s(S_F, b)] + cst * wk[_s(S_ACF, b)]
        wk[_s(S_XN, b)] = xn
        wk[_s(S_FN, b)] = fn
        wk[_s(S_BAD, b)] = (xn - xn) + (fn - fn)  # 0 when finite, NaN otherwise
        wk[_s(S_C, b)] = cst
    # (the variable innermost: a loop body large enough that LLVM vectorises the loop over the
    # systems instead of unrolling it fully into scalar code)
    for w in range(N_WIRES):
        for b in range(BLOCK):
            cst = wk[_s(S_C, b)]
            check = 0.0
            for v in range(NV):
                val = wk[_w(R_Y + v, w, b)] + cst * wk[_w(R_ACC + v, w, b)]
                wk[_w(R_YN + v, w, b)] = val
                check += val - val
            wk[_s(S_BAD, b)] += check
    for b in range(BLOCK):
        live = wk[_s(S_LIVE, b)] > 0.5
        bad = not (wk[_s(S_BAD, b)] == 0.0)
        status = wk[_s(S_STATUS, b)]
        wk[_s(S_STATUS, b)] = 3.0 if live & bad else status  # non-finite (amm: 3), the last finite state kept
        keep = live & (not bad)
        wk[_s(S_KEEP, b)] = 1.0 if keep else 0.0
        x, f, t = wk[_s(S_X, b)], wk[_s(S_F, b)], wk[_s(S_T, b)]
        wk[_s(S_X, b)] = wk[_s(S_XN, b)] if keep else x
        wk[_s(S_F, b)] = wk[_s(S_FN, b)] if keep else f
        wk[_s(S_T, b)] = wk[_s(S_TNEW, b)] if keep else t
        wk[_s(S_STEPS, b)] += 1.0 if keep else 0.0
    # events: the chain or a wire going slack or taking load. A slack wire's geometric strain
    # is compared with a margin (x / L0 as x * (1 / L0)): a system flagged by the margin only
    # takes the exact scalar projection, which then changes nothing.
    for b in range(BLOCK):
        x = wk[_s(S_X, b)]
        f = (wk[_s(S_F0, b)] + wk[_s(S_K, b)] * x) * wk[_s(S_SCALE, b)]
        ev = (wk[_s(S_F, b)] < 0.0) | (wk[_s(S_DC, b)] <= 0.5) | (not (f >= 0.0))
        ev = ev | (wk[_s(S_HOLD, b)] > 0.5)  # a step that ended at a frontier: the scalar path
        wk[_s(S_EV, b)] = 1.0 if ev else 0.0
        wk[_s(S_ANYT, b)] = 0.0
    for w in range(N_WIRES):
        for b in range(BLOCK):
            keep = wk[_s(S_KEEP, b)] > 0.5
            for v in range(NV):
                y = wk[_w(R_Y + v, w, b)]
                wk[_w(R_Y + v, w, b)] = wk[_w(R_YN + v, w, b)] if keep else y
            taut = wk[_w(R_D + TAUT, w, b)] > 0.5
            eps_geo = _c(wk, C_EPSR, w, b) - wk[_s(S_X, b)] * _c(wk, C_INVL, w, b)
            slack_ev = eps_geo + 1e-15 >= wk[_w(R_Y + EPS, w, b)]
            ev = (wk[_w(R_Y + SIG, w, b)] < 0.0) if taut else slack_ev
            # a band end: xi past 0 or 1, or a wire that reached the end of its band from
            # inside it without ending exactly there (amm's `band_target`)
            t_w, xi, sig = wk[_w(R_Y + T, w, b)], wk[_w(R_Y + XI, w, b)], wk[_w(R_Y + SIG, w, b)]
            cooling = wk[_w(R_D + BRANCH, w, b)] > 0.5
            front = wk[_w(R_D + FRONT, w, b)]
            psi = _angle(_c(wk, C_AM, w, b), t_w, _c(wk, C_MF, w, b), _c(wk, C_BM, w, b), sig)
            phi = _angle(_c(wk, C_AA, w, b), t_w, _c(wk, C_AS, w, b), _c(wk, C_BA, w, b), sig)
            end_m = (front > 0.0) & (0.0 >= psi)
            end_a = (PI > front) & (phi >= PI)
            reached = (wk[_w(R_D + COEF, w, b)] < 0.0) & (end_m if cooling else end_a)
            end = 1.0 if cooling else 0.0
            ev = ev | (xi < 0.0) | (xi > 1.0) | (reached & ((xi > end) | (xi < end)))
            wk[_s(S_EV, b)] += 1.0 if ev else 0.0
            wk[_s(S_ANYT, b)] += 1.0 if taut else 0.0
    for b in range(BLOCK):
        ev = (wk[_s(S_EV, b)] > 0.0) | (wk[_s(S_ANYT, b)] == 0.0)
        quiet = (wk[_s(S_KEEP, b)] > 0.5) & (not ev)
        wk[_s(S_EV, b)] = 0.0 if quiet else (1.0 if ev else 0.0)
        wk[_s(S_KEEP, b)] = 1.0 if quiet else 0.0  # reused: takes the vector projection
    for b in range(BLOCK):
        if wk[_s(S_EV, b)] > 0.5 and wk[_s(S_LIVE, b)] > 0.5 and wk[_s(S_BAD, b)] == 0.0:
            _project_events(wk, b)
            if wk[_s(S_HOLD, b)] > 0.5:
                _meet_frontier(wk, b)
        wk[_s(S_HOLD, b)] = 0.0
    for w in range(N_WIRES):
        for b in range(BLOCK):
            quiet = wk[_s(S_KEEP, b)] > 0.5
            t_w, sig, front = wk[_w(R_Y + T, w, b)], wk[_w(R_Y + SIG, w, b)], wk[_w(R_D + FRONT, w, b)]
            psi = _angle(_c(wk, C_AM, w, b), t_w, _c(wk, C_MF, w, b), _c(wk, C_BM, w, b), sig)
            psi = min(max(psi, 0.0), PI)
            phi = _angle(_c(wk, C_AA, w, b), t_w, _c(wk, C_AS, w, b), _c(wk, C_BA, w, b), sig)
            phi = min(max(phi, 0.0), PI)
            cooling = wk[_w(R_D + BRANCH, w, b)] > 0.5
            moved = min(psi, front) if cooling else max(phi, front)
            wk[_w(R_D + FRONT, w, b)] = moved if quiet else front
            peak = wk[_w(R_D + PEAK, w, b)]
            wk[_w(R_D + PEAK, w, b)] = max(peak, t_w) if quiet else peak


@njit(**_JIT)
def _advance_block(wk, t_end, dt):
    """Advance the block in the workspace `wk` from its systems' times to `t_end`."""
    for b in range(BLOCK):
        wk[_s(S_SPLITS, b)] = 0.0
        wk[_s(S_STEPS, b)] = 0.0  # the steps of this call, as amm counts them
        wk[_s(S_ALONE, b)] = 0.0
        wk[_s(S_HOLD, b)] = 0.0
    while True:
        n_live = 0
        for b in range(BLOCK):
            live = (t_end - wk[_s(S_T, b)] > 1e-12 * max(abs(t_end), 1e-3)) & (wk[_s(S_STATUS, b)] == 0.0)
            wk[_s(S_LIVE, b)] = 1.0 if live else 0.0
            n_live += live
        if n_live == 0:
            return
        # stage 1 at the step's start; a branch reversal re-anchors and repeats it
        _stage(wk, True, 1.0)
        flipped = False
        for b in range(BLOCK):
            if wk[_s(S_BFLIP, b)] > 0.0 and wk[_s(S_LIVE, b)] > 0.5:
                _switch_branches(wk, b)
                flipped = True
        if flipped:
            _stage(wk, True, 1.0)
        _step_sizes(wk, t_end, dt)
        held = False
        for b in range(BLOCK):
            wk[_s(S_C, b)] = 0.5 * wk[_s(S_H, b)]
            if wk[_s(S_SPLITS, b)] > 0.5 and wk[_s(S_LIVE, b)] > 0.5:
                _hold_behind_frontier(wk, b)
                held = True
        _stage(wk, False, 2.0)
        _stage(wk, False, 2.0)
        for b in range(BLOCK):
            wk[_s(S_C, b)] = wk[_s(S_H, b)]
        _stage(wk, False, 1.0)
        if held:  # the held wires' frontiers back
            for b in range(BLOCK):
                if wk[_s(S_HOLD, b)] > 0.5:
                    for w in range(N_WIRES):
                        front = wk[_w(R_HOLD, w, b)]
                        if not math.isnan(front):
                            wk[_w(R_D + FRONT, w, b)] = front
        _finish_step(wk)


@njit(parallel=True, **_JIT)
def _advance(C, Y, D, SY, i2f, duration, dt, threads):
    n_blocks = Y.shape[0]
    n_chunks = max(min(threads, n_blocks), 1)
    for c in prange(n_chunks):  # one contiguous run of blocks and one workspace per thread
        wk = np.empty(WORKSPACE)
        for blk in range(c * n_blocks // n_chunks, (c + 1) * n_blocks // n_chunks):
            _advance_one(C, Y, D, SY, i2f, duration, dt, wk, blk)


@njit(**_JIT)
def _advance_one(C, Y, D, SY, i2f, duration, dt, wk, blk):
    cb, yb, db, sb, ib = C[blk].ravel(), Y[blk].ravel(), D[blk].ravel(), SY[blk].ravel(), i2f[blk].ravel()
    for i in range(NC * WB):
        wk[R_C * WB + i] = cb[i]
    for i in range(NV * WB):
        wk[R_Y * WB + i] = yb[i]
    for i in range(ND * WB):
        wk[R_D * WB + i] = db[i]
    for i in range(WB):
        wk[R_I2F * WB + i] = ib[i]
    for i in range(NS * BLOCK):
        wk[SYS0 + i] = sb[i]
    _advance_block(wk, wk[_s(S_T, 0)] + duration, dt)
    for b in range(BLOCK):  # a wire above its melting point: out of range (amm's status 4)
        for w in range(N_WIRES):
            if wk[_s(S_STATUS, b)] == 0.0 and wk[_w(R_Y + T, w, b)] > 1310.0:
                wk[_s(S_STATUS, b)] = 4.0
    for i in range(NV * WB):
        yb[i] = wk[R_Y * WB + i]
    for i in range(ND * WB):
        db[i] = wk[R_D * WB + i]
    for i in range(NS * BLOCK):
        sb[i] = wk[SYS0 + i]


class Bank:
    """`n_systems` SDSs of `N_WIRES` identical wires against a spring, in blocks of `BLOCK`."""

    def __init__(
        self,
        n_systems: int,
        params: dict[str, float],
        *,
        stiffness: float = 500.0,
        preload: float = 0.0,
    ) -> None:
        self.n = n_systems
        nb = -(-n_systems // BLOCK)
        self.shape = (nb, BLOCK)
        p = params
        d, l0 = p["diameter"], p["length"]
        area = PI * d * d / 4.0
        volume = area * l0
        a_a = PI / (p["a_f"] - p["a_s"])
        a_m = PI / (p["m_s"] - p["m_f"])
        r_m = p["resistance_per_length"] * l0
        hc = p["density"] * p["specific_heat"] * volume
        # in the order of the C_* rows above
        consts = np.array(
            [
                area,
                l0,
                PI * d * l0,
                p["latent_heat"] / p["specific_heat"],
                p["density"] * volume * p["latent_heat"],
                p["h0"],
                p["h2"],
                p["ambient_temperature"],
                a_a,
                -a_a / p["c_a"],
                a_m,
                -a_m / p["c_m"],
                p["a_s"],
                p["m_f"],
                p["e_a"],
                p["e_m"] - p["e_a"],
                p["eps_r"],
                r_m,
                r_m * p["austenite_resistivity_ratio"],
                p["alpha_m"],
                p["alpha_a"],
                p["resistivity_reference_temperature"],
                1.0 / p["bearing_stress"],
                p["trip_coefficient"],
                p["fatigue_coefficient"],
                1.0 / hc,
                1.0 / l0,
                area / l0,
                hc,
            ]
        )
        assert consts.shape == (NC,)
        self.C = np.ascontiguousarray(np.broadcast_to(consts[None, :, None, None], (nb, NC, N_WIRES, BLOCK)))
        force = max(preload, 0.0)
        self.SY = np.zeros((nb, NS, BLOCK))
        self.SY[:, S_K] = stiffness
        self.SY[:, S_F0] = preload
        self.SY[:, S_SCALE] = 1.0
        self.SY[:, S_F] = force
        self.SY[:, S_DC] = 1.0 if preload >= 0.0 else 0.0
        t0 = p["ambient_temperature"]
        self.Y = np.zeros((nb, NV, N_WIRES, BLOCK))
        self.Y[:, T] = t0
        self.Y[:, XI] = 1.0
        self.Y[:, EPS] = p["eps_r"]
        area_sds = 0.0
        for _ in range(N_WIRES):  # summed as amm sums it
            area_sds += area
        self.Y[:, SIG] = force / area_sds
        self.D = np.zeros((nb, ND, N_WIRES, BLOCK))
        self.D[:, XI_R] = 1.0
        self.D[:, TAUT] = 1.0
        self.D[:, PEAK] = t0
        s = _sin_quarter(0.5 * PI)
        self.D[:, COEF] = -1.0 / (2.0 * s * s)
        self.D[:, O_ANGLE] = PI
        self.D[:, O_XI_R] = 1.0
        self.D[:, O_FRONT] = PI
        self.D[:, O_EXIT] = np.nan

    def advance(
        self, duration: float, current: float, duty: float, dt: float, threads: int | None = None
    ) -> None:
        """RK4 over `duration` at step `dt` with `current` (A) per wire at cycle-averaged `duty`."""
        if threads is not None:
            numba.set_num_threads(threads)
        i2f = np.full((self.shape[0], N_WIRES, BLOCK), current * current * duty)
        _advance(self.C, self.Y, self.D, self.SY, i2f, float(duration), float(dt), numba.get_num_threads())

    def _systems(self, a: np.ndarray) -> np.ndarray:
        """(blocks, wires, block) -> (systems, wires)."""
        return a.transpose(0, 2, 1).reshape(-1, a.shape[1])[: self.n]

    @property
    def temperature(self) -> np.ndarray:
        return self._systems(self.Y[:, T])

    @property
    def martensite_fraction(self) -> np.ndarray:
        return self._systems(self.Y[:, XI])

    @property
    def displacement(self) -> np.ndarray:
        return self.SY[:, S_X].reshape(-1)[: self.n]

    @property
    def steps(self) -> np.ndarray:
        return self.SY[:, S_STEPS].reshape(-1)[: self.n].astype(np.int64)

    @property
    def status(self) -> np.ndarray:
        return self.SY[:, S_STATUS].reshape(-1)[: self.n].astype(np.int64)

    @property
    def energy(self) -> dict[str, np.ndarray]:
        return {
            "electrical": self._systems(self.Y[:, E_EL]),
            "lost": self._systems(self.Y[:, E_LOSS]),
            "latent": self._systems(self.Y[:, E_LAT]),
        }


def run(
    n_groups: int,
    duration: float,
    dt: float,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    threads: int | None = None,
    params: dict[str, float] | None = None,
) -> dict:
    """The benches' workload: `current` at `duty` until `cool_after` (or `duration`), then off."""
    if params is None:
        import amm

        params = amm.WireParams.table_a1().to_dict()
    bank = Bank(n_groups, params)
    on = duration if cool_after is None else cool_after
    bank.advance(on, current, duty, dt, threads)
    if on < duration:
        bank.advance(duration - on, 0.0, 0.0, dt, threads)
    return {"T": bank.temperature, "xi": bank.martensite_fraction, "x": bank.displacement, "bank": bank}


def warmup() -> None:
    """Compile (or load from cache) the kernel."""
    run(2, 2e-4, 1e-4)
