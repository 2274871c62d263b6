//! The law's evaluation written once over [`Real`]: `f64` for one wire (the methods of
//! [`BrinsonLaw`] call these), or a lane type for one wire of each of `N` systems, so that the
//! bank's lane kernel for the total-form law (`bank::brinson::lanes`) evaluates `N` wires in the
//! instructions one takes and gets, lane by lane, the bits a wire gets alone.
//!
//! The three branches are tried in the scalar law's order (reverse, detwinning, thermal, else
//! frozen); per lane the first that moves is taken ([`pick`]: for `f64` a branch, so one wire
//! computes only the branch it is on; for lanes, only the branches some lane is on). Sines and
//! cosines of the clamped angles come from the branch-free polynomial of the Liang-Rogers
//! kernel ([`sin_band`]), not libm, so that every instruction set gives the same bits.

use super::{Branch, BrinsonLaw, BrinsonState, Mechanism, ModulusRule, Phases, StressEquation};
use crate::num::{lane_default, Real};
use crate::system::{sin_band, sin_quarter};
use std::f64::consts::{FRAC_PI_2, PI};

/// Norms of a branch's anchor below this leave it without a usable anchor (it does not move).
const NORM_FLOOR: f64 = 1e-14;

/// `cos(x)` for `x` in `[0, pi]`: `sin(pi/2 - x)` on `[-pi/2, pi/2]`.
#[inline(always)]
pub(crate) fn cos_band<R: Real>(x: R) -> R {
    sin_quarter(R::splat(FRAC_PI_2) - x)
}

#[inline(always)]
fn clamp_angle<R: Real>(x: R) -> R {
    x.max(R::splat(0.0)).min(R::splat(PI))
}

/// Mechanism codes of [`PhasesOf::mechanism`].
pub(crate) const CODE_NONE: f64 = 0.0;
pub(crate) const CODE_REVERSE: f64 = 1.0;
pub(crate) const CODE_DETWIN: f64 = 2.0;
pub(crate) const CODE_THERMAL: f64 = 3.0;

impl Mechanism {
    /// The mechanism of a code of [`PhasesOf::mechanism`].
    pub(crate) fn of_code(code: f64) -> Mechanism {
        match code as u8 {
            1 => Mechanism::Reverse,
            2 => Mechanism::Detwin,
            3 => Mechanism::Thermal,
            _ => Mechanism::None,
        }
    }
}

/// A law's constants, one law per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LawOf<R> {
    e_a: R,
    e_m: R,
    eps_l: R,
    c_a: R,
    c_m: R,
    m_s: R,
    m_f: R,
    a_s: R,
    s_s: R,
    s_f: R,
    theta: R,
    t_ref: R,
    a_a: R,
    a_m: R,
    band: R,
    /// 1 where the modulus mixes by the Reuss rule, 0 for the linear one.
    reuss: R,
}

impl LawOf<f64> {
    /// The constants of one law.
    pub(crate) fn of(law: &BrinsonLaw) -> Self {
        let p = &law.p;
        LawOf {
            e_a: p.e_a,
            e_m: p.e_m,
            eps_l: p.eps_l,
            c_a: p.c_a,
            c_m: p.c_m,
            m_s: p.m_s,
            m_f: p.m_f,
            a_s: p.a_s,
            s_s: p.detwin_start_stress,
            s_f: p.detwin_finish_stress,
            theta: p.theta,
            t_ref: p.t_ref,
            a_a: law.a_a,
            a_m: law.a_m,
            band: law.band,
            reuss: if p.modulus == ModulusRule::Reuss {
                1.0
            } else {
                0.0
            },
        }
    }
}

impl<R: Real> LawOf<R> {
    /// Lane `l` of `laws(l)`.
    #[inline(always)]
    pub(crate) fn gather(laws: impl Fn(usize) -> LawOf<f64>) -> Self {
        macro_rules! field {
            ($f:ident) => {
                R::from_fn(
                    #[inline(always)]
                    |l| laws(l).$f,
                )
            };
        }
        LawOf {
            e_a: field!(e_a),
            e_m: field!(e_m),
            eps_l: field!(eps_l),
            c_a: field!(c_a),
            c_m: field!(c_m),
            m_s: field!(m_s),
            m_f: field!(m_f),
            a_s: field!(a_s),
            s_s: field!(s_s),
            s_f: field!(s_f),
            theta: field!(theta),
            t_ref: field!(t_ref),
            a_a: field!(a_a),
            a_m: field!(a_m),
            band: field!(band),
            reuss: field!(reuss),
        }
    }

    /// The stress-free strain of fractions `(xi_S, xi_T)` at `t`, from `L_A`
    /// ([`BrinsonLaw::strain`] at zero stress).
    #[inline(always)]
    pub(crate) fn free_strain(&self, t: R, xi_s: R, xi_t: R) -> R {
        (R::splat(0.0) - self.thermoelastic(t)) / self.modulus(xi_s + xi_t) + self.eps_l * xi_s
    }

    /// The thermoelastic term `Theta (T - T_ref)`, Pa.
    #[inline(always)]
    pub(crate) fn thermoelastic(&self, t: R) -> R {
        self.theta * (t - self.t_ref)
    }

    #[inline(always)]
    fn reuss_mask(&self) -> R::Mask {
        self.reuss.gt(R::splat(0.5))
    }

    /// Young's modulus at martensite fraction `xi`, Pa.
    #[inline(always)]
    pub(crate) fn modulus(&self, xi: R) -> R {
        let one = R::splat(1.0);
        R::choose(
            self.reuss_mask(),
            #[inline(always)]
            || one / (xi / self.e_m + (one - xi) / self.e_a),
            #[inline(always)]
            || self.e_a + xi * (self.e_m - self.e_a),
        )
    }

    /// `dE/dxi`, Pa.
    #[inline(always)]
    pub(crate) fn modulus_slope(&self, xi: R) -> R {
        let one = R::splat(1.0);
        R::choose(
            self.reuss_mask(),
            #[inline(always)]
            || {
                let e = self.modulus(xi);
                -e * e * (one / self.e_m - one / self.e_a)
            },
            #[inline(always)]
            || self.e_m - self.e_a,
        )
    }

    /// Reverse-branch angle `phi` (unclamped); tension only enters the kinetics.
    #[inline(always)]
    pub(crate) fn phi(&self, t: R, sigma: R) -> R {
        self.a_a * (t - self.a_s - sigma.max(R::splat(0.0)) / self.c_a)
    }

    /// Detwinning angle `theta` (unclamped).
    #[inline(always)]
    pub(crate) fn theta_angle(&self, t: R, sigma: R) -> R {
        let zero = R::splat(0.0);
        let shift = self.c_m * (t - self.m_s).max(zero);
        R::splat(PI) * (self.s_f + shift - sigma.max(zero)) / self.band
    }

    /// Thermal-branch angle `psi` (unclamped).
    #[inline(always)]
    pub(crate) fn psi(&self, t: R) -> R {
        self.a_m * (t - self.m_f)
    }

    /// Detwinned share of martensite formed on cooling below `M_s`, and its stress derivative.
    #[inline(always)]
    fn detwinned_share(&self, sigma: R) -> (R, R) {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let u = (sigma - self.s_s) / self.band;
        let inside = R::and(u.gt(zero), u.lt(one));
        let (w, dw) = R::choose2(
            inside,
            #[inline(always)]
            || {
                let a = R::splat(PI) * u;
                (
                    R::splat(0.5) * (one - cos_band(a)),
                    R::splat(0.5 * PI) * sin_band(a) / self.band,
                )
            },
            #[inline(always)]
            || (zero, zero),
        );
        (R::select(u.ge(one), one, w), dw)
    }

    /// Where the thermal branch transforms past its frontier, the share of the austenite it
    /// transforms and its temperature derivative, `(1 - c, -dc/dT)` with
    /// `c = (1 - cos psi)/(1 - cos psi_front)` the austenite kept (meaningful where the mask is
    /// set).
    #[inline(always)]
    pub(crate) fn thermal_beyond(&self, s: &StateOf<R>, t: R) -> (R::Mask, R, R) {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let psi_raw = self.psi(t);
        let psi = clamp_angle(psi_raw);
        let norm = one - cos_band(s.thermal.front);
        let moves = R::and(psi.lt(s.thermal.front), norm.gt(R::splat(NORM_FLOOR)));
        let (gone, dgone) = R::choose2(
            moves,
            #[inline(always)]
            || {
                let inside = R::and(psi_raw.gt(zero), psi_raw.lt(R::splat(PI)));
                let dc = R::select(inside, sin_band(psi) * self.a_m / norm, zero);
                (one - (one - cos_band(psi)) / norm, -dc)
            },
            #[inline(always)]
            || (zero, zero),
        );
        (moves, gone, dgone)
    }

    /// The phase fractions a state would have at `(T, sigma)` ([`BrinsonLaw::phases`]).
    #[inline(always)]
    pub(crate) fn phases(&self, s: &StateOf<R>, t: R, sigma: R) -> PhasesOf<R> {
        let (zero, one, pi) = (R::splat(0.0), R::splat(1.0), R::splat(PI));
        let floor = R::splat(NORM_FLOOR);
        let xi_now = s.xi_s + s.xi_t;
        let positive_stress = sigma.gt(zero);
        // Reverse: phi beyond its frontier, with martensite to recover.
        let phi_raw = self.phi(t, sigma);
        let phi = clamp_angle(phi_raw);
        let b = &s.reverse;
        let norm_r = one + cos_band(b.angle);
        let reverse = R::and(
            R::and(phi.gt(b.front), xi_now.gt(zero)),
            R::and((b.xi_s + b.xi_t).gt(zero), norm_r.gt(floor)),
        );
        pick(
            reverse,
            #[inline(always)]
            || {
                let g = (one + cos_band(phi)) / norm_r; // xi / xi_r
                let inside = R::and(phi_raw.gt(zero), phi_raw.lt(pi));
                let dg = R::select(inside, -sin_band(phi) / norm_r, zero);
                let dphi_dt = self.a_a;
                let dphi_ds = R::select(positive_stress, -self.a_a / self.c_a, zero);
                PhasesOf {
                    xi_s: (b.xi_s * g).min(s.xi_s),
                    xi_t: (b.xi_t * g).min(s.xi_t),
                    mechanism: R::splat(CODE_REVERSE),
                    dxi_s_dsigma: b.xi_s * dg * dphi_ds,
                    dxi_t_dsigma: b.xi_t * dg * dphi_ds,
                    dxi_s_dt: b.xi_s * dg * dphi_dt,
                    dxi_t_dt: b.xi_t * dg * dphi_dt,
                }
            },
            #[inline(always)]
            || self.forward_phases(s, t, sigma),
        )
    }

    /// [`LawOf::phases`] where the reverse branch does not move: detwinning, else the thermal
    /// branch, else frozen.
    #[inline(always)]
    fn forward_phases(&self, s: &StateOf<R>, t: R, sigma: R) -> PhasesOf<R> {
        let (zero, one, pi) = (R::splat(0.0), R::splat(1.0), R::splat(PI));
        let floor = R::splat(NORM_FLOOR);
        let positive_stress = sigma.gt(zero);
        // Detwinning (and stress-induced martensite from austenite): theta below its frontier.
        let th_raw = self.theta_angle(t, sigma);
        let th = clamp_angle(th_raw);
        let b = &s.detwin;
        let norm_d = one - cos_band(b.angle);
        let detwin = R::and(
            R::and(th.lt(b.front), s.xi_s.lt(one)),
            R::and(norm_d.gt(floor), b.xi_s.lt(one)),
        );
        pick(
            detwin,
            #[inline(always)]
            || {
                let h = (one - cos_band(th)) / norm_d; // (1 - xi_S)/(1 - xi_Sr)
                let xi_s = (one - (one - b.xi_s) * h).max(s.xi_s);
                let t_share = b.xi_t / (one - b.xi_s);
                let inside = R::and(th_raw.gt(zero), th_raw.lt(pi));
                let dh = R::select(inside, sin_band(th) / norm_d, zero);
                let dth_ds = R::select(positive_stress, -pi / self.band, zero);
                let dth_dt = R::select(t.gt(self.m_s), pi * self.c_m / self.band, zero);
                let dxs = -(one - b.xi_s) * dh; // d xi_S / d theta
                let detwinned = PhasesOf {
                    xi_s,
                    xi_t: (t_share * (one - xi_s)).min(s.xi_t),
                    mechanism: R::splat(CODE_DETWIN),
                    dxi_s_dsigma: dxs * dth_ds,
                    dxi_t_dsigma: -t_share * dxs * dth_ds,
                    dxi_s_dt: dxs * dth_dt,
                    dxi_t_dt: -t_share * dxs * dth_dt,
                };
                self.with_thermal_after_detwin(s, detwinned, t, sigma)
            },
            #[inline(always)]
            || self.thermal_phases(s, t, sigma),
        )
    }

    /// [`LawOf::phases`] where neither the reverse branch nor detwinning moves: thermal
    /// martensite from austenite below `M_s`, else frozen.
    #[inline(always)]
    fn thermal_phases(&self, s: &StateOf<R>, t: R, sigma: R) -> PhasesOf<R> {
        let (zero, one, pi) = (R::splat(0.0), R::splat(1.0), R::splat(PI));
        let psi_raw = self.psi(t);
        let psi = clamp_angle(psi_raw);
        let b = &s.thermal;
        let aus_now = one - (s.xi_s + s.xi_t);
        let aus_r = one - b.xi_s - b.xi_t;
        let norm = one - cos_band(b.angle);
        let thermal = R::and(
            R::and(psi.lt(b.front), aus_now.gt(zero)),
            R::and(aus_r.gt(zero), norm.gt(R::splat(NORM_FLOOR))),
        );
        pick(
            thermal,
            #[inline(always)]
            || {
                let aus = (aus_r * (one - cos_band(psi)) / norm).min(aus_now);
                let formed = aus_now - aus;
                let inside = R::and(psi_raw.gt(zero), psi_raw.lt(pi));
                let dformed_dt = R::select(inside, -aus_r * sin_band(psi) / norm * self.a_m, zero);
                let (w, dw) = self.detwinned_share(sigma.max(zero));
                let dw = R::select(sigma.gt(zero), dw, zero);
                PhasesOf {
                    xi_s: s.xi_s + formed * w,
                    xi_t: s.xi_t + formed * (one - w),
                    mechanism: R::splat(CODE_THERMAL),
                    dxi_s_dsigma: formed * dw,
                    dxi_t_dsigma: -formed * dw,
                    dxi_s_dt: dformed_dt * w,
                    dxi_t_dt: dformed_dt * (one - w),
                }
            },
            #[inline(always)]
            || PhasesOf::frozen(s),
        )
    }

    /// Detwinning below `M_s` with the thermal branch past its frontier too (see
    /// [`BrinsonLaw::phases`]): the thermal branch transforms its share of the austenite the
    /// detwinning left.
    #[inline(always)]
    fn with_thermal_after_detwin(
        &self,
        s: &StateOf<R>,
        ph: PhasesOf<R>,
        t: R,
        sigma: R,
    ) -> PhasesOf<R> {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let (beyond, gone, dgone_dt) = self.thermal_beyond(s, t);
        let aus = (one - ph.xi_s - ph.xi_t).max(zero);
        pick(
            R::and(beyond, aus.gt(zero)),
            #[inline(always)]
            || {
                let formed = aus * gone;
                let (w, dw) = self.detwinned_share(sigma.max(zero));
                let dw = R::select(sigma.gt(zero), dw, zero);
                let daus_ds = -(ph.dxi_s_dsigma + ph.dxi_t_dsigma);
                let daus_dt = -(ph.dxi_s_dt + ph.dxi_t_dt);
                let dformed_ds = gone * daus_ds;
                let dformed_dt = gone * daus_dt + aus * dgone_dt;
                PhasesOf {
                    xi_s: ph.xi_s + formed * w,
                    xi_t: ph.xi_t + formed * (one - w),
                    mechanism: R::splat(CODE_DETWIN),
                    dxi_s_dsigma: ph.dxi_s_dsigma + dformed_ds * w + formed * dw,
                    dxi_t_dsigma: ph.dxi_t_dsigma + dformed_ds * (one - w) - formed * dw,
                    dxi_s_dt: ph.dxi_s_dt + dformed_dt * w,
                    dxi_t_dt: ph.dxi_t_dt + dformed_dt * (one - w),
                }
            },
            #[inline(always)]
            || ph,
        )
    }

    /// The strain the phases `ph` hold beside the elastic strain, from a state `s` with the
    /// unrecoverable share `g`, and the factor of `eps_L d xi_S` in its rate
    /// ([`BrinsonLaw::solve_strain_with`]).
    #[inline(always)]
    fn transformation_strain(&self, s: &StateOf<R>, ph: &PhasesOf<R>, g: R) -> (R, R) {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let recovered = (s.xi_s - ph.xi_s).max(zero);
        let kept = R::select(recovered.gt(zero), one - g, one);
        (self.eps_l * ph.xi_s + self.eps_l * g * recovered, kept)
    }

    /// The stress equation `r = sigma - E(xi) (eps - eps_tr(xi)) - th` at the phases `ph` of a
    /// trial stress `sigma` (`th`: the thermoelastic term) and its slopes `(r, dr/d sigma,
    /// dr/dT)` along the branch of `ph`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn residual(
        &self,
        s: &StateOf<R>,
        ph: &PhasesOf<R>,
        eps: R,
        sigma: R,
        th: R,
        g: R,
    ) -> (R, R, R) {
        let one = R::splat(1.0);
        let xi = ph.xi();
        let e = self.modulus(xi);
        let (strain, kept) = self.transformation_strain(s, ph, g);
        let e_el = eps - strain;
        let ep = self.modulus_slope(xi);
        let dxi = ph.dxi_s_dsigma + ph.dxi_t_dsigma;
        let r = sigma - e * e_el - th;
        let dr = one - ep * e_el * dxi + e * self.eps_l * kept * ph.dxi_s_dsigma;
        let dr_dt = -(ep * e_el * (ph.dxi_s_dt + ph.dxi_t_dt)
            - e * self.eps_l * kept * ph.dxi_s_dt
            + self.theta);
        (r, dr, dr_dt)
    }

    /// The stress equation at a trial `(T, sigma)` ([`BrinsonLaw::stress_equation`]).
    #[inline(always)]
    pub(crate) fn stress_equation(
        &self,
        s: &StateOf<R>,
        eps: R,
        t: R,
        sigma: R,
        unrecoverable: R,
    ) -> StressEquationOf<R> {
        let phases = self.phases(s, t, sigma);
        let th = self.thermoelastic(t);
        let (residual, dr_dsigma, dr_dt) = self.residual(s, &phases, eps, sigma, th, unrecoverable);
        StressEquationOf {
            phases,
            residual,
            dr_dsigma,
            dr_dt,
            modulus: self.modulus(phases.xi()),
        }
    }
}

/// `a()` where `m`, `b()` elsewhere, field by field (for `f64` a branch).
#[inline(always)]
fn pick<R: Real>(
    m: R::Mask,
    a: impl FnOnce() -> PhasesOf<R>,
    b: impl FnOnce() -> PhasesOf<R>,
) -> PhasesOf<R> {
    if !R::any(m) {
        b()
    } else if R::all(m) {
        a()
    } else {
        let (a, b) = (a(), b());
        PhasesOf {
            xi_s: R::select(m, a.xi_s, b.xi_s),
            xi_t: R::select(m, a.xi_t, b.xi_t),
            mechanism: R::select(m, a.mechanism, b.mechanism),
            dxi_s_dsigma: R::select(m, a.dxi_s_dsigma, b.dxi_s_dsigma),
            dxi_t_dsigma: R::select(m, a.dxi_t_dsigma, b.dxi_t_dsigma),
            dxi_s_dt: R::select(m, a.dxi_s_dt, b.dxi_s_dt),
            dxi_t_dt: R::select(m, a.dxi_t_dt, b.dxi_t_dt),
        }
    }
}

/// A branch's memory ([`Branch`]), one wire per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BranchOf<R> {
    pub angle: R,
    pub xi_s: R,
    pub xi_t: R,
    pub front: R,
}

impl<R: Real> BranchOf<R> {
    /// Lane `l` of `branches(l)`.
    #[inline(always)]
    fn gather(branches: impl Fn(usize) -> BranchOf<f64>) -> Self {
        BranchOf {
            angle: R::from_fn(
                #[inline(always)]
                |l| branches(l).angle,
            ),
            xi_s: R::from_fn(
                #[inline(always)]
                |l| branches(l).xi_s,
            ),
            xi_t: R::from_fn(
                #[inline(always)]
                |l| branches(l).xi_t,
            ),
            front: R::from_fn(
                #[inline(always)]
                |l| branches(l).front,
            ),
        }
    }
}

/// A wire's phase state ([`BrinsonState`]), one wire per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StateOf<R> {
    pub xi_s: R,
    pub xi_t: R,
    pub reverse: BranchOf<R>,
    pub detwin: BranchOf<R>,
    pub thermal: BranchOf<R>,
}

impl StateOf<f64> {
    /// One wire's state.
    #[inline(always)]
    pub(crate) fn of(s: &BrinsonState) -> Self {
        let b = |b: &Branch| BranchOf {
            angle: b.angle,
            xi_s: b.xi_s,
            xi_t: b.xi_t,
            front: b.front,
        };
        StateOf {
            xi_s: s.xi_s,
            xi_t: s.xi_t,
            reverse: b(&s.reverse),
            detwin: b(&s.detwin),
            thermal: b(&s.thermal),
        }
    }
}

impl<R: Real> StateOf<R> {
    /// Lane `l` of `states(l)`.
    #[inline(always)]
    pub(crate) fn gather(states: impl Fn(usize) -> StateOf<f64>) -> Self {
        StateOf {
            xi_s: R::from_fn(
                #[inline(always)]
                |l| states(l).xi_s,
            ),
            xi_t: R::from_fn(
                #[inline(always)]
                |l| states(l).xi_t,
            ),
            reverse: BranchOf::gather(
                #[inline(always)]
                |l| states(l).reverse,
            ),
            detwin: BranchOf::gather(
                #[inline(always)]
                |l| states(l).detwin,
            ),
            thermal: BranchOf::gather(
                #[inline(always)]
                |l| states(l).thermal,
            ),
        }
    }
}

/// Phase fractions and their derivatives ([`Phases`]), one wire per lane; the mechanism as a
/// code (`CODE_*`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PhasesOf<R> {
    pub xi_s: R,
    pub xi_t: R,
    pub mechanism: R,
    pub dxi_s_dsigma: R,
    pub dxi_t_dsigma: R,
    pub dxi_s_dt: R,
    pub dxi_t_dt: R,
}

impl PhasesOf<f64> {
    /// One wire's phases.
    #[inline(always)]
    pub(crate) fn of(ph: &Phases) -> Self {
        PhasesOf {
            xi_s: ph.xi_s,
            xi_t: ph.xi_t,
            mechanism: match ph.mechanism {
                Mechanism::None => CODE_NONE,
                Mechanism::Reverse => CODE_REVERSE,
                Mechanism::Detwin => CODE_DETWIN,
                Mechanism::Thermal => CODE_THERMAL,
            },
            dxi_s_dsigma: ph.dxi_s_dsigma,
            dxi_t_dsigma: ph.dxi_t_dsigma,
            dxi_s_dt: ph.dxi_s_dt,
            dxi_t_dt: ph.dxi_t_dt,
        }
    }
}

impl<R: Real> PhasesOf<R> {
    /// Nothing moves: the state's fractions.
    #[inline(always)]
    pub(crate) fn frozen(s: &StateOf<R>) -> Self {
        let zero = R::splat(0.0);
        PhasesOf {
            xi_s: s.xi_s,
            xi_t: s.xi_t,
            mechanism: R::splat(CODE_NONE),
            dxi_s_dsigma: zero,
            dxi_t_dsigma: zero,
            dxi_s_dt: zero,
            dxi_t_dt: zero,
        }
    }

    /// Total martensite fraction.
    #[inline(always)]
    pub(crate) fn xi(&self) -> R {
        self.xi_s + self.xi_t
    }

    /// Lane `l`.
    #[inline(always)]
    pub(crate) fn lane(&self, l: usize) -> Phases {
        Phases {
            xi_s: self.xi_s.lane(l),
            xi_t: self.xi_t.lane(l),
            mechanism: Mechanism::of_code(self.mechanism.lane(l)),
            dxi_s_dsigma: self.dxi_s_dsigma.lane(l),
            dxi_t_dsigma: self.dxi_t_dsigma.lane(l),
            dxi_s_dt: self.dxi_s_dt.lane(l),
            dxi_t_dt: self.dxi_t_dt.lane(l),
        }
    }
}

/// The stress equation at a trial point ([`StressEquation`]), one wire per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StressEquationOf<R> {
    pub phases: PhasesOf<R>,
    pub residual: R,
    pub dr_dsigma: R,
    pub dr_dt: R,
    pub modulus: R,
}

impl<R: Real> StressEquationOf<R> {
    /// Lane `l`.
    #[inline(always)]
    pub(crate) fn lane(&self, l: usize) -> StressEquation {
        StressEquation {
            phases: self.phases.lane(l),
            residual: self.residual.lane(l),
            dr_dsigma: self.dr_dsigma.lane(l),
            dr_dt: self.dr_dt.lane(l),
            modulus: self.modulus.lane(l),
        }
    }
}

lane_default!(LawOf {
    e_a,
    e_m,
    eps_l,
    c_a,
    c_m,
    m_s,
    m_f,
    a_s,
    s_s,
    s_f,
    theta,
    t_ref,
    a_a,
    a_m,
    band,
    reuss
});
lane_default!(BranchOf {
    angle,
    xi_s,
    xi_t,
    front
});
lane_default!(StateOf {
    xi_s,
    xi_t,
    reverse,
    detwin,
    thermal
});
lane_default!(PhasesOf {
    xi_s,
    xi_t,
    mechanism,
    dxi_s_dsigma,
    dxi_t_dsigma,
    dxi_s_dt,
    dxi_t_dt
});
lane_default!(StressEquationOf {
    phases,
    residual,
    dr_dsigma,
    dr_dt,
    modulus
});
