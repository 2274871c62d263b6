//! Total-form constitutive law with two martensites (Brinson 1993), with branch anchors and
//! frontiers so that the phase fractions are continuous, bounded and monotone on each branch
//! (docs/physics.md, "Two martensites").
//!
//! ```text
//! sigma = E(xi) (eps - eps_L xi_S) + Theta (T - T_ref),     xi = xi_S + xi_T
//! ```
//!
//! `eps` is measured from the stress-free austenite length `L_A`. The stress follows from the
//! state, never from a history of rates, so no load transfer can make a wire lose strain.
//!
//! Three transformation mechanisms, each a cosine branch in its own angle:
//!
//! | mechanism | angle | moves while | effect |
//! |---|---|---|---|
//! | [`Mechanism::Reverse`] | `phi = a_A (T - A_s - sigma/C_A)` | `phi` rises past its frontier | `xi_S`, `xi_T` fall in proportion |
//! | [`Mechanism::Detwin`] | `theta = pi (s_f + C_M (T - M_s)+ - sigma) / (s_f - s_s)` | `theta` falls past its frontier | `xi_S` rises, `xi_T` and austenite fall in proportion |
//! | [`Mechanism::Thermal`] | `psi = a_M (T - M_f)` | `psi` falls past its frontier | austenite becomes martensite, split by the stress |
//!
//! Every angle is clamped to `[0, pi]`. A branch anchored at angle `a_r` with fractions `f_r`
//! follows `f = f_r (1 + cos a)/(1 + cos a_r)` (reverse, from the full branch's
//! `xi_0/2 (cos + 1)`) or `1 - f = (1 - f_r)(1 - cos a)/(1 - cos a_r)` (forward), so a branch that
//! starts inside its band starts without a jump and a full branch reproduces Brinson's
//! equations, with the cooling form corrected to `(1 - xi_S0 - xi_T0)/2`.
//!
//! Memory (the same concepts as the Liang-Rogers mode's branch memory): each mechanism keeps its
//! anchor and frontier (the furthest angle it has transformed to). A mechanism transforms only
//! beyond its frontier, so a reversal without transformation and a return do not re-transform
//! ground already covered. When another mechanism changes the fractions, the mechanism is
//! re-anchored at the new state and its present angle (a minor loop starts there, without a
//! jump); while the fractions do not move, its anchor and frontier are kept.
//!
//! Martensite that forms on cooling below `M_s` (from austenite) is detwinned in the share
//! `w(sigma) = (1 - cos(pi u))/2`, `u = (sigma - s_s)/(s_f - s_s)` clamped to `[0, 1]`: twinned
//! below the detwinning band (Brinson's cooling branch), detwinned above it, a continuous blend
//! inside it. Brinson's original branches switch discontinuously there (Chung, Heo and Lee 2007;
//! Popov and Lagoudas 2007); the blend is this module's choice that keeps the fractions
//! continuous in the stress.
//!
//! Allocation-free; the evaluation of the branches is written once over the crate's number type
//! (`kernel`), for one wire or a wire of each system of a lane group.
//!
//! Longer than the house's 600 lines: the three branches, the stress- and strain-driven
//! evaluations and the installation share the private angle helpers and the memory rules, which
//! belong in one place. Tests: `tests/physics_brinson.rs`.

mod kernel;

use crate::error::{Result, SmaError};
pub(crate) use kernel::{LawOf, PhasesOf, StateOf, StressEquationOf};
use std::f64::consts::PI;

/// How the Young's modulus mixes with the martensite fraction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModulusRule {
    /// `E = E_A + xi (E_M - E_A)` (Voigt, as the Liang-Rogers mode).
    Linear,
    /// `1/E = xi/E_M + (1 - xi)/E_A` (Reuss, phases in series along the wire).
    Reuss,
}

/// Which cosine branch moved (or would move).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mechanism {
    /// Nothing transforms.
    None,
    /// Martensite to austenite (heating, unloading).
    Reverse,
    /// Austenite and twinned martensite to detwinned martensite (loading, or cooling under load
    /// above `M_s`).
    Detwin,
    /// Austenite to martensite on cooling below `M_s`.
    Thermal,
}

/// Parameters of the law (SI units, temperatures in degrees Celsius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrinsonParams {
    /// Young's modulus of austenite, Pa.
    pub e_a: f64,
    /// Young's modulus of martensite, Pa.
    pub e_m: f64,
    /// Maximum transformation (recoverable) strain `eps_L` (the Liang-Rogers `eps_r`).
    pub eps_l: f64,
    /// Stress influence on the austenite temperatures `C_A`, Pa/K.
    pub c_a: f64,
    /// Stress influence on the martensite temperatures `C_M`, Pa/K.
    pub c_m: f64,
    /// Martensite start temperature, C.
    pub m_s: f64,
    /// Martensite finish temperature, C.
    pub m_f: f64,
    /// Austenite start temperature, C.
    pub a_s: f64,
    /// Austenite finish temperature, C.
    pub a_f: f64,
    /// Critical stress where detwinning starts `s_s`, Pa.
    pub detwin_start_stress: f64,
    /// Critical stress where detwinning finishes `s_f`, Pa.
    pub detwin_finish_stress: f64,
    /// Thermoelastic coefficient `Theta`, Pa/K (0: neglected, as the paper).
    pub theta: f64,
    /// Reference temperature of the thermoelastic term, C.
    pub t_ref: f64,
    /// Mixing rule of the modulus.
    pub modulus: ModulusRule,
}

/// Dynalloy's cooling deformation stress, "about 10,000 psi (70 MPa), a good starting point in a
/// design" (Dynalloy, Flexinol actuator wire and spring data): taken as the detwinning start.
pub const FLEXINOL_DETWIN_START: f64 = 70e6;
/// Detwinning finish: 1.7 times the start (the ratio of Brinson's 100/170 MPa), 120 MPa, so that
/// the vendor's rated 172 MPa fully detwins a cold wire (its strain-temperature curves at
/// 172 MPa recover the full stroke). A choice, to be fitted to a cold tensile test.
pub const FLEXINOL_DETWIN_FINISH: f64 = 120e6;

impl BrinsonParams {
    /// The paper's Table A1 (Jia et al.: `E_A` 83 GPa, `E_M` 28 GPa, `eps_L` 5 %, `C_A`
    /// 12 MPa/C, `C_M` 10 MPa/C, `M_f/M_s/A_s/A_f` 41.4/54.5/71.5/79.7 C) with the Flexinol
    /// detwinning stresses [`FLEXINOL_DETWIN_START`] and [`FLEXINOL_DETWIN_FINISH`], linear
    /// modulus rule, no thermoelastic term.
    pub fn table_a1() -> Self {
        BrinsonParams {
            e_a: 83e9,
            e_m: 28e9,
            eps_l: 0.05,
            c_a: 12e6,
            c_m: 10e6,
            m_s: 54.5,
            m_f: 41.4,
            a_s: 71.5,
            a_f: 79.7,
            detwin_start_stress: FLEXINOL_DETWIN_START,
            detwin_finish_stress: FLEXINOL_DETWIN_FINISH,
            theta: 0.0,
            t_ref: 25.0,
            modulus: ModulusRule::Linear,
        }
    }
}

/// Per-mechanism branch memory: anchor angle and fractions, frontier, and the fractions when
/// the memory was last brought up to date (to detect a move by another mechanism).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Branch {
    /// Angle where the branch was anchored, rad in [0, pi].
    pub angle: f64,
    /// `xi_S` at the anchor.
    pub xi_s: f64,
    /// `xi_T` at the anchor.
    pub xi_t: f64,
    /// Furthest angle transformed to since the anchor.
    pub front: f64,
}

/// Phase state of one wire: fractions and the memory of the three branches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrinsonState {
    /// Detwinned (stress-induced) martensite fraction.
    pub xi_s: f64,
    /// Twinned (temperature-induced) martensite fraction.
    pub xi_t: f64,
    /// Memory of [`Mechanism::Reverse`].
    pub reverse: Branch,
    /// Memory of [`Mechanism::Detwin`].
    pub detwin: Branch,
    /// Memory of [`Mechanism::Thermal`].
    pub thermal: Branch,
}

/// The installed state of a wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialMartensite {
    /// Fully detwinned martensite (a stretched wire, `xi_S = 1`).
    Detwinned,
    /// Fully twinned martensite (a wire cooled without load, `xi_T = 1`).
    Twinned,
    /// Austenite.
    Austenite,
}

/// Phase fractions at a trial `(T, sigma)` and their one-sided derivatives along the branch
/// that moves there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phases {
    /// Detwinned martensite fraction.
    pub xi_s: f64,
    /// Twinned martensite fraction.
    pub xi_t: f64,
    /// The branch that moved ([`Mechanism::None`]: frozen).
    pub mechanism: Mechanism,
    /// `d xi_S / d sigma`, 1/Pa.
    pub dxi_s_dsigma: f64,
    /// `d xi_T / d sigma`, 1/Pa.
    pub dxi_t_dsigma: f64,
    /// `d xi_S / d T`, 1/K.
    pub dxi_s_dt: f64,
    /// `d xi_T / d T`, 1/K.
    pub dxi_t_dt: f64,
}

impl Phases {
    /// Total martensite fraction.
    pub fn xi(&self) -> f64 {
        self.xi_s + self.xi_t
    }
}

/// The strain-driven response: stress, phases and the consistent tangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainResponse {
    /// Stress, Pa (0 when slack).
    pub sigma: f64,
    /// Phases at that stress.
    pub phases: Phases,
    /// Whether the wire is slack (it would need compression to reach the strain).
    pub slack: bool,
    /// `d sigma / d eps` at fixed T along the active branch, Pa.
    pub dsigma_deps: f64,
    /// `d sigma / d T` at fixed strain along the active branch, Pa/K.
    pub dsigma_dt: f64,
    /// Residual `f` of the stress equation at the solution, Pa: the estimated stress error
    /// `|f / f'|` is below [`STRESS_TOLERANCE`] unless the branches overlap (see
    /// [`BrinsonLaw::solve_strain`]).
    pub residual: f64,
    /// Newton/bisection iterations used.
    pub iterations: u32,
}

/// The stress equation at a trial `(T, sigma)` ([`BrinsonLaw::stress_equation`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressEquation {
    /// Phases at the trial point.
    pub phases: Phases,
    /// `r = sigma - E(xi) (eps - eps_tr) - Theta (T - T_ref)`, Pa.
    pub residual: f64,
    /// `dr/d sigma` along the branch (>= 1 in tension), 1.
    pub dr_dsigma: f64,
    /// `dr/dT` along the branch, Pa/K.
    pub dr_dt: f64,
    /// `E(xi)` at the trial's phases (`dr/d eps = -E`), Pa.
    pub modulus: f64,
}

/// Tolerance of the strain-driven stress solve on the estimated stress error `|f/f'|`, Pa (1e-9
/// of a 1 MPa stress; `f' >= 1` in tension).
pub const STRESS_TOLERANCE: f64 = 1e-3;
const MAX_ITER: u32 = 200;

/// Stress changes up to this, Pa, are the noise of the roots that give a wire its stress (the
/// bank's SDS roots leave up to about 0.1 Pa), not a reversal of the detwinning: re-anchored
/// within it behind its frontier, the detwinning branch keeps its frontier ([`BrinsonLaw::commit`]).
const FRONT_NOISE_STRESS: f64 = 0.1;

/// A validated law with its derived constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrinsonLaw {
    p: BrinsonParams,
    a_a: f64,
    a_m: f64,
    band: f64,
    /// The same constants for the evaluation written over [`crate::num::Real`] (`kernel`).
    k: kernel::LawOf<f64>,
}

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SmaError::arg(name, v, "a finite value > 0"))
    }
}

impl BrinsonLaw {
    /// Validate the parameters: moduli and `C_A`, `C_M` positive, `0 < eps_L <= 0.1`,
    /// `M_f < M_s <= A_s < A_f` (the heating and cooling bands must not overlap at zero stress,
    /// which keeps the stress solve monotone), `0 <= s_s < s_f`, finite `Theta` and `T_ref`.
    pub fn new(p: BrinsonParams) -> Result<Self> {
        positive("e_a", p.e_a)?;
        positive("e_m", p.e_m)?;
        positive("c_a", p.c_a)?;
        positive("c_m", p.c_m)?;
        if !(p.eps_l.is_finite() && p.eps_l > 0.0 && p.eps_l <= 0.1) {
            return Err(SmaError::arg("eps_l", p.eps_l, "0 < eps_l <= 0.1"));
        }
        for (name, v) in [
            ("m_f", p.m_f),
            ("m_s", p.m_s),
            ("a_s", p.a_s),
            ("a_f", p.a_f),
            ("theta", p.theta),
            ("t_ref", p.t_ref),
        ] {
            if !v.is_finite() {
                return Err(SmaError::arg(name, v, "a finite value"));
            }
        }
        if p.m_s <= p.m_f {
            return Err(SmaError::arg("m_s", p.m_s, format!("> m_f = {}", p.m_f)));
        }
        if p.a_s < p.m_s {
            return Err(SmaError::arg("a_s", p.a_s, format!(">= m_s = {}", p.m_s)));
        }
        if p.a_f <= p.a_s {
            return Err(SmaError::arg("a_f", p.a_f, format!("> a_s = {}", p.a_s)));
        }
        let (ss, sf) = (p.detwin_start_stress, p.detwin_finish_stress);
        if !(ss.is_finite() && ss >= 0.0) {
            return Err(SmaError::arg(
                "detwin_start_stress",
                ss,
                "a finite value >= 0",
            ));
        }
        if !(sf.is_finite() && sf > ss) {
            return Err(SmaError::arg(
                "detwin_finish_stress",
                sf,
                format!("finite and > detwin_start_stress = {ss}"),
            ));
        }
        let mut law = BrinsonLaw {
            p,
            a_a: PI / (p.a_f - p.a_s),
            a_m: PI / (p.m_s - p.m_f),
            band: sf - ss,
            k: Default::default(),
        };
        law.k = kernel::LawOf::of(&law);
        Ok(law)
    }

    /// The parameters.
    pub fn params(&self) -> &BrinsonParams {
        &self.p
    }

    /// The constants of the evaluation written over the crate's number type.
    pub(crate) fn kernel(&self) -> &LawOf<f64> {
        &self.k
    }

    /// Young's modulus at martensite fraction `xi`, Pa.
    #[inline]
    pub fn modulus(&self, xi: f64) -> f64 {
        self.k.modulus(xi)
    }

    /// `dE/dxi`, Pa.
    #[inline]
    pub fn modulus_slope(&self, xi: f64) -> f64 {
        self.k.modulus_slope(xi)
    }

    /// Stress of a state, Pa: `E(xi) (eps - eps_L xi_S) + Theta (T - T_ref)`.
    #[inline]
    pub fn stress(&self, eps: f64, t: f64, xi_s: f64, xi_t: f64) -> f64 {
        self.modulus(xi_s + xi_t) * (eps - self.p.eps_l * xi_s) + self.p.theta * (t - self.p.t_ref)
    }

    /// Strain of a state (the inverse of [`BrinsonLaw::stress`]), measured from `L_A`.
    #[inline]
    pub fn strain(&self, sigma: f64, t: f64, xi_s: f64, xi_t: f64) -> f64 {
        (sigma - self.p.theta * (t - self.p.t_ref)) / self.modulus(xi_s + xi_t)
            + self.p.eps_l * xi_s
    }

    #[inline]
    fn phi(&self, t: f64, sigma: f64) -> f64 {
        self.k.phi(t, sigma)
    }

    #[inline]
    fn theta_angle(&self, t: f64, sigma: f64) -> f64 {
        self.k.theta_angle(t, sigma)
    }

    #[inline]
    fn psi(&self, t: f64) -> f64 {
        self.k.psi(t)
    }

    /// A state with the given fractions, every branch anchored at `(T, sigma)`.
    pub fn state(&self, xi_s: f64, xi_t: f64, t: f64, sigma: f64) -> Result<BrinsonState> {
        for (name, v) in [("xi_s", xi_s), ("xi_t", xi_t)] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(SmaError::arg(name, v, "in [0, 1]"));
            }
        }
        if xi_s + xi_t > 1.0 + 1e-12 {
            return Err(SmaError::arg("xi_s + xi_t", xi_s + xi_t, "<= 1"));
        }
        if !t.is_finite() {
            return Err(SmaError::arg("temperature", t, "a finite value"));
        }
        if !sigma.is_finite() {
            return Err(SmaError::arg("stress", sigma, "a finite value"));
        }
        let mut s = BrinsonState {
            xi_s,
            xi_t: xi_t.min(1.0 - xi_s),
            reverse: Branch::default(),
            detwin: Branch::default(),
            thermal: Branch::default(),
        };
        self.reanchor(&mut s, t, sigma, Mechanism::None);
        Ok(s)
    }

    /// An initial state of the given kind at `(T, sigma)`, brought onto the law's branches: a
    /// twinned wire under a tension above `s_s` detwins; a wire above `A_s` recovers.
    pub fn initial_state(
        &self,
        kind: InitialMartensite,
        t: f64,
        sigma: f64,
    ) -> Result<BrinsonState> {
        let (xs, xt) = match kind {
            InitialMartensite::Detwinned => (1.0, 0.0),
            InitialMartensite::Twinned => (0.0, 1.0),
            InitialMartensite::Austenite => (0.0, 0.0),
        };
        // Full branches (nothing transformed yet on any of them), then onto the law at
        // (t, sigma): a martensite above A_s recovers, a twinned wire above s_s detwins, an
        // austenite below M_s transforms.
        let mut s = self.state(xs, xt, t, 0.0)?;
        let full = |angle| Branch {
            angle,
            xi_s: xs,
            xi_t: xt,
            front: angle,
        };
        s.reverse = full(0.0);
        s.detwin = full(PI);
        s.thermal = full(PI);
        // One branch moves per evaluation: repeat until the state rests (at most one pass per
        // branch).
        for _ in 0..3 {
            if self.update_stress(&mut s, t, sigma).mechanism == Mechanism::None {
                break;
            }
        }
        Ok(s)
    }

    fn reanchor(&self, s: &mut BrinsonState, t: f64, sigma: f64, keep: Mechanism) {
        let (xs, xt) = (s.xi_s, s.xi_t);
        let phi = self.phi(t, sigma).clamp(0.0, PI);
        let th = self.theta_angle(t, sigma).clamp(0.0, PI);
        // Below M_s theta does not depend on the temperature: under a steady load the
        // detwinning sits on its frontier while the thermal branch moves and re-anchors it at
        // every step, and anchored at the present angle its frontier followed the stress noise
        // (every rise of it detwinned a little more: xi_S ended 1.8e-8 high after 10^4 steps
        // cooled through the band under 95 MPa, 3e-7 after 4 10^4). A hair behind it, it stays.
        let hair = PI / self.band * FRONT_NOISE_STRESS;
        let th = if th > s.detwin.front && th - s.detwin.front <= hair {
            s.detwin.front
        } else {
            th
        };
        let psi = self.psi(t).clamp(0.0, PI);
        let mk = |angle| Branch {
            angle,
            xi_s: xs,
            xi_t: xt,
            front: angle,
        };
        if keep != Mechanism::Reverse {
            s.reverse = mk(phi);
        }
        if keep != Mechanism::Detwin {
            s.detwin = mk(th);
        }
        if keep != Mechanism::Thermal {
            s.thermal = mk(psi);
        }
    }

    /// The phase fractions a state would have at `(T, sigma)` (the stress-driven evaluation),
    /// without changing the state. The fractions are continuous in `(T, sigma)` and monotone in
    /// `sigma` at fixed `T` (non-decreasing `xi_S` and `xi`).
    ///
    /// The first branch that moves is taken: reverse (`phi` beyond its frontier, with martensite
    /// to recover), else detwinning and stress-induced martensite (`theta` below its frontier;
    /// below `M_s` with the thermal branch past its frontier too, the thermal branch then
    /// transforms its share of the austenite the detwinning left, measured from its frontier, so
    /// that the fractions stay continuous in the stress and reach 1 below `M_f`), else thermal
    /// martensite from austenite below `M_s`, else frozen. Evaluated by `kernel`, the code the
    /// bank's lanes run.
    pub fn phases(&self, s: &BrinsonState, t: f64, sigma: f64) -> Phases {
        self.k.phases(&kernel::StateOf::of(s), t, sigma).lane(0)
    }

    /// How far `(T, sigma)` lies beyond the frontier of `mechanism`'s branch in `s`, rad, in
    /// the branch's own angle (unclamped): positive where the branch would transform (given
    /// something to transform), negative before its frontier. Linear in `T` and `sigma` within
    /// a regime, so that a step can find where a transformation starts.
    pub fn beyond_front(&self, s: &BrinsonState, mechanism: Mechanism, t: f64, sigma: f64) -> f64 {
        match mechanism {
            Mechanism::Reverse => self.phi(t, sigma) - s.reverse.front,
            Mechanism::Detwin => s.detwin.front - self.theta_angle(t, sigma),
            Mechanism::Thermal => s.thermal.front - self.psi(t),
            Mechanism::None => f64::NEG_INFINITY,
        }
    }

    /// Commit `(T, sigma)` to the state: its fractions move to [`BrinsonLaw::phases`], the moved
    /// branch advances its frontier, and the other branches are re-anchored at the new state if
    /// it changed. Returns the phases committed.
    pub fn update_stress(&self, s: &mut BrinsonState, t: f64, sigma: f64) -> Phases {
        let ph = self.phases(s, t, sigma);
        self.commit(s, &ph, t, sigma);
        ph
    }

    /// Commit phases computed by [`BrinsonLaw::phases`] (or [`BrinsonLaw::solve_strain`]) at
    /// `(T, sigma)` for this same state.
    pub fn commit(&self, s: &mut BrinsonState, ph: &Phases, t: f64, sigma: f64) {
        let moved = ph.xi_s != s.xi_s || ph.xi_t != s.xi_t;
        let both_forward = ph.mechanism == Mechanism::Detwin
            && s.xi_s + s.xi_t < 1.0
            && self.k.thermal_beyond(&kernel::StateOf::of(s), t).0;
        s.xi_s = ph.xi_s.clamp(0.0, 1.0);
        s.xi_t = ph.xi_t.clamp(0.0, 1.0 - s.xi_s);
        if !moved {
            return;
        }
        match ph.mechanism {
            Mechanism::Reverse => s.reverse.front = self.phi(t, sigma).clamp(0.0, PI),
            Mechanism::Detwin if both_forward => {
                // Both forward branches moved: both anchored anew where they are.
                self.reanchor(s, t, sigma, Mechanism::None);
                return;
            }
            Mechanism::Detwin => s.detwin.front = self.theta_angle(t, sigma).clamp(0.0, PI),
            Mechanism::Thermal => {
                // The thermal branch's anchor fractions carry the austenite only: keep its
                // anchor austenite, update the frontier.
                s.thermal.front = self.psi(t).clamp(0.0, PI)
            }
            Mechanism::None => {}
        }
        self.reanchor(s, t, sigma, ph.mechanism);
    }

    /// The strain-driven evaluation: the stress `sigma >= 0` with
    /// `sigma = E(xi(sigma)) (eps - eps_L xi_S(sigma)) + Theta (T - T_ref)` for the state's
    /// memory, by a Newton iteration safeguarded by bisection on a bracket (the residual is
    /// continuous and increasing in sigma for tension), to [`STRESS_TOLERANCE`]. A strain below
    /// the stress-free strain gives a slack wire (sigma 0). Does not change the state: commit
    /// the returned phases with [`BrinsonLaw::commit`].
    ///
    /// Where the forward and reverse bands overlap (stresses above `s_s + C_M (T - M_s)` and
    /// below `C_A (T - A_s)` at once, above about 200 C for Table A1 at GPa stresses) the residual
    /// can jump over zero; the bracket then closes on the jump and `residual` says so.
    pub fn solve_strain(&self, s: &BrinsonState, eps: f64, t: f64) -> Result<StrainResponse> {
        self.solve_strain_with(s, eps, t, 0.0)
    }

    /// [`BrinsonLaw::solve_strain`] where a share `unrecoverable` (in [0, 1]) of the
    /// transformation strain that detwinned martensite gives back below the state's `xi_S`
    /// stays in the wire as unrecoverable strain (the bearing-capacity and fatigue model of the
    /// rate form, docs/model.md):
    /// `sigma = E(xi) (eps - eps_L xi_S - eps_L g (xi_S,state - xi_S)+) + Theta (T - T_ref)`.
    /// The new unrecoverable strain is `eps_L g (xi_S,state - xi_S)+` of the returned phases.
    pub fn solve_strain_with(
        &self,
        s: &BrinsonState,
        eps: f64,
        t: f64,
        unrecoverable: f64,
    ) -> Result<StrainResponse> {
        self.solve_strain_from(s, eps, t, unrecoverable, f64::NAN)
    }

    /// [`BrinsonLaw::solve_strain_with`] with the stress iteration started at `guess`, Pa (a
    /// nearby solution's stress carried along its tangent saves iterations; NaN: the elastic
    /// predictor of the state's fractions). The solution is the same to [`STRESS_TOLERANCE`].
    pub fn solve_strain_from(
        &self,
        s: &BrinsonState,
        eps: f64,
        t: f64,
        unrecoverable: f64,
        guess: f64,
    ) -> Result<StrainResponse> {
        let g = unrecoverable;
        if !(g.is_finite() && (0.0..=1.0).contains(&g)) {
            return Err(SmaError::arg("unrecoverable", g, "in [0, 1]"));
        }
        if !eps.is_finite() {
            return Err(SmaError::arg("strain", eps, "a finite value"));
        }
        if !t.is_finite() {
            return Err(SmaError::arg("temperature", t, "a finite value"));
        }
        let th = self.p.theta * (t - self.p.t_ref);
        let f = |ph: &Phases, sigma: f64| -> (f64, f64) {
            let (r, dr, _) = self.residual(s, ph, eps, sigma, th, g);
            (r, dr)
        };
        let ph0 = self.phases(s, t, 0.0);
        let (r0, _) = f(&ph0, 0.0);
        if r0 >= 0.0 {
            return Ok(self.response(s, g, ph0, 0.0, eps, th, true, r0, 0));
        }
        let (mut lo, mut hi) = (
            0.0,
            self.p.e_a.max(self.p.e_m) * eps.max(0.0) + th.max(0.0) + 1.0,
        );
        // Start from the guess, or the elastic predictor of the present phases.
        let start = if guess.is_finite() {
            guess
        } else {
            self.stress(eps, t, s.xi_s, s.xi_t)
        };
        let mut sigma = start.clamp(lo, hi);
        let mut iterations = 0;
        let (mut ph, mut r) = (ph0, r0);
        while iterations < MAX_ITER {
            iterations += 1;
            ph = self.phases(s, t, sigma);
            let dr;
            (r, dr) = f(&ph, sigma);
            if r.abs() <= STRESS_TOLERANCE * dr.max(1.0) {
                break;
            }
            if r < 0.0 {
                lo = sigma;
            } else {
                hi = sigma;
            }
            if hi - lo <= STRESS_TOLERANCE {
                break;
            }
            let newton = sigma - r / dr;
            sigma = if dr > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
        }
        Ok(self.response(s, g, ph, sigma, eps, th, false, r, iterations))
    }

    /// The stress equation `r = sigma - E(xi) (eps - eps_tr(xi)) - Theta (T - T_ref)` at phases
    /// `ph` of a trial stress `sigma` (`th`: the thermoelastic term), and its slopes
    /// `(r, dr/d sigma, dr/dT)` along the branch of `ph`.
    #[inline]
    fn residual(
        &self,
        s: &BrinsonState,
        ph: &Phases,
        eps: f64,
        sigma: f64,
        th: f64,
        g: f64,
    ) -> (f64, f64, f64) {
        let ph = kernel::PhasesOf::of(ph);
        self.k
            .residual(&kernel::StateOf::of(s), &ph, eps, sigma, th, g)
    }

    /// The stress equation of [`BrinsonLaw::solve_strain_with`] evaluated at a trial
    /// `(T, sigma)` (tension, `sigma >= 0`) instead of solved: the phases there, the residual and
    /// its slopes, for a caller that solves it together with other equations (`dr/d eps` is
    /// `-modulus`). The wire is slack at `(eps, T)` where the residual at `sigma = 0` is `>= 0`.
    pub fn stress_equation(
        &self,
        s: &BrinsonState,
        eps: f64,
        t: f64,
        sigma: f64,
        unrecoverable: f64,
    ) -> StressEquation {
        self.k
            .stress_equation(&kernel::StateOf::of(s), eps, t, sigma, unrecoverable)
            .lane(0)
    }

    #[allow(clippy::too_many_arguments)]
    fn response(
        &self,
        s: &BrinsonState,
        g: f64,
        ph: Phases,
        sigma: f64,
        eps: f64,
        th: f64,
        slack: bool,
        residual: f64,
        iterations: u32,
    ) -> StrainResponse {
        let (dsigma_deps, dsigma_dt) = if slack {
            (0.0, 0.0)
        } else {
            // Along the branch, `dr = dr/d sigma d sigma + dr/d eps d eps + dr/dT dT = 0`.
            let (_, dr, dr_dt) = self.residual(s, &ph, eps, sigma, th, g);
            (self.modulus(ph.xi()) / dr, -dr_dt / dr)
        };
        StrainResponse {
            sigma,
            phases: ph,
            slack,
            dsigma_deps,
            dsigma_dt,
            residual: if slack { 0.0 } else { residual },
            iterations,
        }
    }

    /// Installation of a wire between plates `length` apart: the state of the given kind under
    /// the installed stress at `t` (optionally after a pre-stretch to `pre_strain`, measured from
    /// the stress-free austenite length, then unloading to the installed stress), its
    /// installed strain and the stress-free austenite length `L_A = L0 / (1 + eps_install)`.
    pub fn install(
        &self,
        kind: InitialMartensite,
        length: f64,
        stress: f64,
        t: f64,
        pre_strain: Option<f64>,
    ) -> Result<Installed> {
        positive("length", length)?;
        if !(stress.is_finite() && stress >= 0.0) {
            return Err(SmaError::arg("stress", stress, "a finite tension >= 0"));
        }
        let mut s = self.initial_state(kind, t, 0.0)?;
        if let Some(pre) = pre_strain {
            if !(pre.is_finite() && (0.0..=0.2).contains(&pre)) {
                return Err(SmaError::arg("pre_strain", pre, "in [0, 0.2]"));
            }
            // Stretch in small strain steps so the branches are followed.
            let start = self.strain(0.0, t, s.xi_s, s.xi_t);
            let n = 200;
            for k in 1..=n {
                let e = start + (pre - start) * k as f64 / n as f64;
                let r = self.solve_strain(&s, e, t)?;
                self.commit(&mut s, &r.phases, t, r.sigma);
            }
            // Unload (or load) to the installed stress.
            let now = self.stress(pre, t, s.xi_s, s.xi_t).max(0.0);
            for k in 1..=n {
                let sg = now + (stress - now) * k as f64 / n as f64;
                self.update_stress(&mut s, t, sg);
            }
        } else {
            let n = 200;
            for k in 1..=n {
                self.update_stress(&mut s, t, stress * k as f64 / n as f64);
            }
        }
        let strain = self.strain(stress, t, s.xi_s, s.xi_t);
        Ok(Installed {
            state: s,
            strain,
            austenite_length: length / (1.0 + strain),
        })
    }
}

/// A wire as installed: its phase state, strain (from `L_A`) and stress-free austenite length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Installed {
    /// Phase state after installation.
    pub state: BrinsonState,
    /// Installed strain, measured from the stress-free austenite length.
    pub strain: f64,
    /// Stress-free austenite length `L_A = L0 / (1 + eps_install)`, m.
    pub austenite_length: f64,
}
