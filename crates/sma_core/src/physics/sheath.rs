//! Radial conduction in the silicone cell cast around each wire (docs/physics.md, "Silicone
//! sheath").
//!
//! ```text
//! rho_s c_s dT/dt = (1/r) d/dr (k_s r dT/dr)                 r_w < r < r_c
//! C_w dT_w/dt     = P - G_c S (T_w - T(r_w+))                 the wire (uniform temperature)
//! -k_s dT/dr|r_c  = h_out (T - T_0) S_out / (2 pi r_c L)      the sheet's free surface per wire
//! ```
//!
//! Finite volumes: `N` shells with faces `r_j = r_w (r_c/r_w)^(j/N)` (geometric spacing, finest at
//! the wire, equal conduction resistance per shell), each with one temperature at its
//! log-centre `sqrt(r_j r_(j+1))`. The conductance between neighbours is the exact cylindrical
//! resistance `ln(r_b/r_a) / (2 pi k L)`, so the steady state equals the series resistances
//! exactly. The wire is node 0, in series with the contact conductance `G_c` (infinite allowed).
//! `r_c = r_w` leaves no shell: the wire alone with its own surface, the bare wire.
//!
//! Time stepping: TR-BDF2 (a trapezoidal stage to `gamma dt`, `gamma = 2 - sqrt 2`, then BDF2),
//! L-stable and second order, two tridiagonal (Thomas) solves of `N + 1` unknowns per step,
//! allocation-free, stable at any shell count and step. The heat to the surroundings and from
//! the wire into the silicone are accumulated with the scheme's own stage weights, so the
//! energy balance closes to rounding.

use crate::error::{Result, SmaError};
use crate::num::{LaneVec, Real};
use std::f64::consts::PI;

/// Most shells a cell may have.
pub const MAX_SHELLS: usize = 256;
/// Accuracy target of the automatic shell count: the wire's temperature rise within this
/// fraction of a converged (256-shell) solution.
pub const SHELL_TARGET: f64 = 0.005;
/// Shell counts tried by the automatic choice, in order.
pub const SHELL_CANDIDATES: [usize; 12] = [2, 4, 6, 8, 10, 12, 16, 20, 24, 32, 48, 64];
/// Times (s) after a power step at which the automatic choice compares the wire's temperature
/// rise.
pub const SHELL_CHECK_TIMES: [f64; 6] = [0.01, 0.03, 0.1, 0.3, 1.0, 3.0];

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
/// TR-BDF2's BDF2 weights: `T_1 = alpha T_g - beta T_n + delta dt T_1'`.
const ALPHA: f64 = 1.0 / (GAMMA * (2.0 - GAMMA));
const BETA: f64 = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
const DELTA: f64 = (1.0 - GAMMA) / (2.0 - GAMMA);

/// Ecoflex 00-30 (Smooth-On): specific gravity 1.07 (Smooth-On technical bulletin).
pub const ECOFLEX_DENSITY: f64 = 1070.0;
/// Thermal conductivity of unfilled silicone elastomers, about 0.2 W/(m K) (Bartlett et al.
/// 2017, PNAS 114:2143, for the unfilled elastomer of their composites).
pub const ECOFLEX_CONDUCTIVITY: f64 = 0.2;
/// Specific heat, J/(kg K): the value typical of unfilled PDMS silicones (1.46-1.5 kJ/(kg K));
/// no measurement of the 00-30 grade itself was found (docs/physics.md says where we looked).
pub const ECOFLEX_SPECIFIC_HEAT: f64 = 1500.0;
/// Coefficient of the sheet's faces in still air, W/(m^2 K): natural convection of the
/// vertical 95 mm sheet at 10-30 K above ambient (Churchill-Chu, about 4-5) plus the radiation
/// of a rubber surface of emissivity about 0.9 (about 6). A choice; see
/// [`crate::physics::convection`] to compute it instead.
pub const ECOFLEX_OUTER_H: f64 = 10.0;

/// The silicone cell around each wire: material, geometry and boundary conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sheath {
    /// Outer radius of the cell `r_c`, m (`r_c = r_w`: bare wire).
    pub cell_radius: f64,
    /// Conductivity `k_s`, W/(m K).
    pub conductivity: f64,
    /// Density `rho_s`, kg/m^3.
    pub density: f64,
    /// Specific heat `c_s`, J/(kg K).
    pub specific_heat: f64,
    /// Coefficient of the free surface `h_out`, W/(m^2 K) (the default of the step; the step
    /// takes a value per call, so a correlation can supply it).
    pub outer_h: f64,
    /// Free surface per wire over the cell's lateral surface, `S_out / (2 pi r_c L)`.
    pub outer_area_ratio: f64,
    /// Number of shells (`None`: the smallest count of [`SHELL_CANDIDATES`] that meets
    /// [`SHELL_TARGET`]).
    pub shells: Option<usize>,
    /// Contact conductance wire-silicone over the wire's surface, W/(m^2 K) (infinite:
    /// perfect contact).
    pub contact_conductance: f64,
}

fn check(name: &str, v: f64, ok: bool, allowed: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(SmaError::arg(name, v, allowed))
    }
}

impl Sheath {
    /// A validated sheath.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        cell_radius: f64,
        conductivity: f64,
        density: f64,
        specific_heat: f64,
        outer_h: f64,
        outer_area_ratio: f64,
        shells: Option<usize>,
        contact_conductance: f64,
    ) -> Result<Self> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        check(
            "cell_radius",
            cell_radius,
            pos(cell_radius),
            "a finite value > 0",
        )?;
        check(
            "conductivity",
            conductivity,
            pos(conductivity),
            "a finite value > 0",
        )?;
        check("density", density, pos(density), "a finite value > 0")?;
        check(
            "specific_heat",
            specific_heat,
            pos(specific_heat),
            "a finite value > 0",
        )?;
        check(
            "outer_h",
            outer_h,
            outer_h.is_finite() && outer_h >= 0.0,
            "a finite value >= 0",
        )?;
        check(
            "outer_area_ratio",
            outer_area_ratio,
            pos(outer_area_ratio),
            "a finite value > 0",
        )?;
        check(
            "contact_conductance",
            contact_conductance,
            contact_conductance > 0.0 && !contact_conductance.is_nan(),
            "> 0 (infinite allowed: perfect contact)",
        )?;
        if let Some(n) = shells {
            if n == 0 || n > MAX_SHELLS {
                return Err(SmaError::arg(
                    "shells",
                    n,
                    format!("1..={MAX_SHELLS}, or None for the automatic count"),
                ));
            }
        }
        Ok(Sheath {
            cell_radius,
            conductivity,
            density,
            specific_heat,
            outer_h,
            outer_area_ratio,
            shells,
            contact_conductance,
        })
    }

    /// The paper's SDS (Jia et al.): a sheet of Ecoflex 00-30 `height` thick and `width` wide
    /// (2.4 mm x 25 mm) with `strands` wires across it (8) of `wire_diameter` (0.15 mm). Each
    /// wire owns `height * width / strands` of the cross-section, so
    /// `r_c = sqrt(height width / (pi strands) + r_w^2)` (1.547 mm), and the sheet's two faces
    /// over the wire, `2 (width/strands) L`, are its free surface (`outer_area_ratio` 0.643);
    /// edges and the sheet beyond the plates are neglected. Materials: [`ECOFLEX_DENSITY`],
    /// [`ECOFLEX_CONDUCTIVITY`], [`ECOFLEX_SPECIFIC_HEAT`], [`ECOFLEX_OUTER_H`], perfect contact.
    pub fn ecoflex_00_30(
        height: f64,
        width: f64,
        strands: usize,
        wire_diameter: f64,
        shells: Option<usize>,
    ) -> Result<Self> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        check("height", height, pos(height), "a finite value > 0")?;
        check("width", width, pos(width), "a finite value > 0")?;
        check(
            "wire_diameter",
            wire_diameter,
            pos(wire_diameter),
            "a finite value > 0",
        )?;
        if strands == 0 {
            return Err(SmaError::arg("strands", strands, ">= 1"));
        }
        let rw = 0.5 * wire_diameter;
        let rc = (height * width / (PI * strands as f64) + rw * rw).sqrt();
        let ratio = 2.0 * (width / strands as f64) / (2.0 * PI * rc);
        Sheath::new(
            rc,
            ECOFLEX_CONDUCTIVITY,
            ECOFLEX_DENSITY,
            ECOFLEX_SPECIFIC_HEAT,
            ECOFLEX_OUTER_H,
            ratio,
            shells,
            f64::INFINITY,
        )
    }

    /// The discretised cell around one wire of radius `wire_radius`, volumetric heat capacity
    /// `wire_rho_c` (J/(m^3 K)) and length `length`. With `shells = None` the count is chosen
    /// by [`Sheath::auto_shells`]. `cell_radius` must be at least the wire radius; equal gives
    /// the bare wire (no shell).
    pub fn cell(&self, wire_radius: f64, wire_rho_c: f64, length: f64) -> Result<SheathCell> {
        let n = match self.shells {
            _ if self.cell_radius == wire_radius => 0,
            Some(n) => n,
            None => self.auto_shells(wire_radius, wire_rho_c, length)?.0,
        };
        self.cell_with(n, wire_radius, wire_rho_c, length)
    }

    /// The cell with exactly `n` shells (0 only for a bare wire).
    pub fn cell_with(
        &self,
        n: usize,
        wire_radius: f64,
        wire_rho_c: f64,
        length: f64,
    ) -> Result<SheathCell> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        check(
            "wire_radius",
            wire_radius,
            pos(wire_radius),
            "a finite value > 0",
        )?;
        check(
            "wire_rho_c",
            wire_rho_c,
            pos(wire_rho_c),
            "a finite value > 0",
        )?;
        check("length", length, pos(length), "a finite value > 0")?;
        let rw = wire_radius;
        let rc = self.cell_radius;
        if rc < rw {
            return Err(SmaError::arg(
                "cell_radius",
                rc,
                format!(">= the wire radius {rw} m"),
            ));
        }
        if n > MAX_SHELLS || (n == 0 && rc > rw) {
            return Err(SmaError::arg(
                "shells",
                n,
                format!("1..={MAX_SHELLS} (0 only when cell_radius equals the wire radius)"),
            ));
        }
        let two_pi_kl = 2.0 * PI * self.conductivity * length;
        let wire_surface = 2.0 * PI * rw * length;
        let contact = 1.0 / (self.contact_conductance * wire_surface);
        let mut capacity = Vec::with_capacity(n + 1);
        let mut conductance = Vec::with_capacity(n);
        capacity.push(wire_rho_c * PI * rw * rw * length);
        let (outer_area, face_resistance) = if n == 0 {
            (wire_surface * self.outer_area_ratio, 0.0)
        } else {
            let log_ratio = (rc / rw).ln() / n as f64;
            let half = 0.5 * log_ratio / two_pi_kl;
            let rho_c = self.density * self.specific_heat;
            let mut r_in = rw;
            for j in 0..n {
                let r_out = if j + 1 == n {
                    rc
                } else {
                    rw * (log_ratio * (j + 1) as f64).exp()
                };
                capacity.push(rho_c * PI * (r_out * r_out - r_in * r_in) * length);
                let g = if j == 0 {
                    1.0 / (contact + half)
                } else {
                    1.0 / (2.0 * half)
                };
                conductance.push(g);
                r_in = r_out;
            }
            (2.0 * PI * rc * length * self.outer_area_ratio, half)
        };
        Ok(SheathCell {
            capacity,
            conductance,
            outer_area,
            face_resistance,
            series_resistance: if n == 0 {
                0.0
            } else {
                contact + (rc / rw).ln() / two_pi_kl
            },
        })
    }

    /// The smallest shell count of [`SHELL_CANDIDATES`] whose wire temperature rise after a
    /// power step stays within [`SHELL_TARGET`] of a 256-shell solution at every time of
    /// [`SHELL_CHECK_TIMES`], with that worst relative error. The problem is linear, so the
    /// relative error does not depend on the power. Falls back to the largest candidate with
    /// its error if none meets the target.
    pub fn auto_shells(
        &self,
        wire_radius: f64,
        wire_rho_c: f64,
        length: f64,
    ) -> Result<(usize, f64)> {
        if self.cell_radius == wire_radius {
            return Ok((0, 0.0));
        }
        let reference = self
            .cell_with(MAX_SHELLS, wire_radius, wire_rho_c, length)?
            .step_response(1.0, self.outer_h, &SHELL_CHECK_TIMES)?;
        let mut last = (0, f64::INFINITY);
        for &n in &SHELL_CANDIDATES {
            let rise = self
                .cell_with(n, wire_radius, wire_rho_c, length)?
                .step_response(1.0, self.outer_h, &SHELL_CHECK_TIMES)?;
            let err = rise
                .iter()
                .zip(&reference)
                .map(|(a, b)| ((a - b) / b).abs())
                .fold(0.0, f64::max);
            last = (n, err);
            if err <= SHELL_TARGET {
                return Ok(last);
            }
        }
        Ok(last)
    }
}

/// Heat exchanged during one step, J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SheathStepHeatOf<R> {
    /// Heat given to the surroundings through the free surface.
    pub to_ambient: R,
    /// Heat passed from the wire into the silicone (through the contact).
    pub wire_to_sheath: R,
}

/// [`SheathStepHeatOf`] of one wire.
pub type SheathStepHeat = SheathStepHeatOf<f64>;

/// The discretised cell of one wire (`R = f64`, [`SheathCell`]): node 0 the wire, nodes 1..=N
/// the shells; or of one wire of each system of a lane group, one per lane (every lane with
/// the same shell count), so that the step runs on vector registers with the bits of each
/// cell alone.
#[derive(Debug, Clone, PartialEq)]
pub struct SheathCellOf<R> {
    capacity: Vec<R>,
    conductance: Vec<R>,
    outer_area: R,
    face_resistance: R,
    series_resistance: R,
}

/// The discretised cell of one wire.
pub type SheathCell = SheathCellOf<f64>;

impl SheathCell {
    /// Heat capacities, J/K: the wire first, then the shells.
    pub fn capacities(&self) -> &[f64] {
        &self.capacity
    }

    /// Conductances between neighbouring nodes, W/K (the first one includes the contact).
    pub fn conductances(&self) -> &[f64] {
        &self.conductance
    }

    /// Free surface of the cell, m^2.
    pub fn outer_area(&self) -> f64 {
        self.outer_area
    }

    /// Steady wire temperature rise for a power `power` (W) and surface coefficient `h`: the
    /// series thermal resistances `1/(G_c S) + ln(r_c/r_w)/(2 pi k L) + 1/(h S_out)`, K.
    pub fn steady_rise(&self, power: f64, h: f64) -> f64 {
        power * (self.series_resistance + 1.0 / (h * self.outer_area))
    }

    /// Heat stored in the shells relative to `reference` (C), J, for the cell's temperatures
    /// `temps` (the wire first; the wire's own heat is the wire's counter).
    pub fn stored_heat(&self, temps: &[f64], reference: f64) -> f64 {
        self.capacity
            .iter()
            .zip(temps)
            .skip(1)
            .map(|(c, &t)| c * (t - reference))
            .sum()
    }

    /// The cells of one wire of each of `N` systems, one per lane (the same shell count).
    #[inline(always)]
    pub(crate) fn lanes<const N: usize, L: LaneVec<N>>(cells: [&SheathCell; N]) -> SheathCellOf<L> {
        let m = cells[0].nodes();
        debug_assert!(cells.iter().all(|c| c.nodes() == m));
        let mut capacity = Vec::with_capacity(m);
        let mut conductance = Vec::with_capacity(m - 1);
        for i in 0..m {
            capacity.push(L::from_fn(|l| cells[l].capacity[i]));
            if i + 1 < m {
                conductance.push(L::from_fn(|l| cells[l].conductance[i]));
            }
        }
        SheathCellOf {
            capacity,
            conductance,
            outer_area: L::from_fn(|l| cells[l].outer_area),
            face_resistance: L::from_fn(|l| cells[l].face_resistance),
            series_resistance: L::from_fn(|l| cells[l].series_resistance),
        }
    }

    /// One TR-BDF2 step of `dt` seconds of the wire and its shells: `temps[0]` is the wire,
    /// `temps[1..]` the shells (C, updated in place), `wire_power` a constant heat source in the
    /// wire over the step (W; 0 for the conduction part of an operator split), `ambient` the
    /// surroundings' temperature and `outer_h` the surface coefficient over the step. Returns
    /// the heat given to the surroundings and passed into the silicone. Errors if `temps` has
    /// not [`SheathCellOf::nodes`] values or `dt` is not a finite value >= 0.
    pub fn step(
        &self,
        temps: &mut [f64],
        wire_power: f64,
        ambient: f64,
        outer_h: f64,
        dt: f64,
    ) -> Result<SheathStepHeat> {
        self.checked_step(temps, wire_power, ambient, outer_h, dt, false)
    }

    /// One TR-BDF2 step of the shells alone, with the wire held at `temps[0]` over the step (a
    /// fixed temperature at the contact): the conduction part of the bank's coupling, whose
    /// result is affine in `temps[0]` (the bank superposes a unit response). `wire_to_sheath`
    /// is the heat the held wire gives the silicone; without shells it is 0 and `to_ambient`
    /// is the wire's own loss. Same errors as [`SheathCell::step`].
    pub fn step_with_wire_held(
        &self,
        temps: &mut [f64],
        ambient: f64,
        outer_h: f64,
        dt: f64,
    ) -> Result<SheathStepHeat> {
        self.checked_step(temps, 0.0, ambient, outer_h, dt, true)
    }

    fn checked_step(
        &self,
        temps: &mut [f64],
        wire_power: f64,
        ambient: f64,
        outer_h: f64,
        dt: f64,
        wire_held: bool,
    ) -> Result<SheathStepHeat> {
        let m = self.nodes();
        if temps.len() != m {
            return Err(SmaError::arg(
                "temperatures",
                temps.len(),
                format!("{m} values (the wire and its shells)"),
            ));
        }
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(SmaError::arg("dt", dt, "a finite value >= 0"));
        }
        let mut tr = TrBdf2::new();
        tr.factorise(self, outer_h, dt, wire_held);
        Ok(tr.step(self, temps, wire_power, ambient))
    }

    /// The wire's temperature rise at each of `times` (s, increasing) after a step of `power`
    /// (W) from a uniform cell at ambient, surface coefficient `h`: TR-BDF2 on a geometric time
    /// grid (first step 1e-7 s, growing by 1 % per step, landing on every time).
    pub fn step_response(&self, power: f64, h: f64, times: &[f64]) -> Result<Vec<f64>> {
        let mut temps = vec![0.0; self.nodes()];
        let mut out = Vec::with_capacity(times.len());
        let (mut t, mut dt) = (0.0, 1e-7);
        for &target in times {
            while t < target {
                let step = dt.min(target - t);
                self.step(&mut temps, power, 0.0, h, step)?;
                t = if step == target - t { target } else { t + step };
                dt *= 1.01;
            }
            out.push(temps[0]);
        }
        Ok(out)
    }
}

impl<R> SheathCellOf<R> {
    /// Number of shells.
    pub fn shells(&self) -> usize {
        self.conductance.len()
    }

    /// Number of temperatures of the cell (wire and shells).
    pub fn nodes(&self) -> usize {
        self.capacity.len()
    }
}

impl<R: Real> SheathCellOf<R> {
    /// Conductance from the outermost node to the surroundings for a surface coefficient
    /// `h` (W/(m^2 K)), W/K.
    #[inline(always)]
    fn outer_conductance(&self, h: R) -> R {
        let a = h * self.outer_area;
        a / (R::splat(1.0) + a * self.face_resistance)
    }
}

/// TR-BDF2 on one cell: the two stage matrices `(C + c A)` (`c = gamma dt / 2` for the
/// trapezoid to `gamma dt`, `delta dt` for the BDF2 stage) factorised for one step size and
/// surface coefficient, and the stage temperatures. The factors are a function of the cell,
/// `dt` and `outer_h` alone, so several states step with one factorisation (the bank's held
/// wire and its unit response) and give the bits of a step of each alone. Allocation-free
/// once sized.
#[derive(Debug, Clone)]
pub(crate) struct TrBdf2<R> {
    dt: f64,
    g_out: R,
    wire_held: bool,
    /// Per stage and node: the sub-diagonal, the pivot and the super-diagonal over the pivot
    /// (the Thomas algorithm's factors; the matrix is symmetric, positive definite and
    /// diagonally dominant, so no pivoting is needed).
    lower: [Vec<R>; 2],
    pivot: [Vec<R>; 2],
    upper: [Vec<R>; 2],
    t_n: Vec<R>,
    t_g: Vec<R>,
    rhs: Vec<R>,
}

impl<R: Real> TrBdf2<R> {
    /// Unsized work arrays (sized by [`TrBdf2::factorise`]).
    #[inline(always)]
    pub(crate) fn new() -> Self {
        TrBdf2 {
            dt: 0.0,
            g_out: R::splat(0.0),
            wire_held: false,
            lower: [Vec::new(), Vec::new()],
            pivot: [Vec::new(), Vec::new()],
            upper: [Vec::new(), Vec::new()],
            t_n: Vec::new(),
            t_g: Vec::new(),
            rhs: Vec::new(),
        }
    }

    /// Factorise both stages of a step of `dt` seconds of `cell` with surface coefficient
    /// `outer_h`. `wire_held`: row 0 is the wire held at its temperature (`x_0 = T_0`).
    #[inline(always)]
    pub(crate) fn factorise(
        &mut self,
        cell: &SheathCellOf<R>,
        outer_h: R,
        dt: f64,
        wire_held: bool,
    ) {
        let s = R::splat;
        let m = cell.nodes();
        let g_out = cell.outer_conductance(outer_h);
        (self.dt, self.g_out, self.wire_held) = (dt, g_out, wire_held);
        for v in [&mut self.t_n, &mut self.t_g, &mut self.rhs] {
            v.resize(m, R::default());
        }
        for (k, c) in [(0, 0.5 * GAMMA * dt), (1, DELTA * dt)] {
            let (lower, pivot, upper) =
                (&mut self.lower[k], &mut self.pivot[k], &mut self.upper[k]);
            for v in [&mut *lower, &mut *pivot, &mut *upper] {
                v.resize(m, R::default());
            }
            let mut prev_upper = s(0.0);
            for i in 0..m {
                let g_left = if i > 0 {
                    cell.conductance[i - 1]
                } else {
                    s(0.0)
                };
                let g_right = if i + 1 < m {
                    cell.conductance[i]
                } else {
                    s(0.0)
                };
                let mut diag = cell.capacity[i] + s(c) * (g_left + g_right);
                if i + 1 == m {
                    diag += s(c) * g_out;
                }
                lower[i] = s(-c) * g_left;
                if wire_held && i == 0 {
                    upper[i] = s(0.0);
                } else {
                    pivot[i] = diag - lower[i] * prev_upper;
                    upper[i] = s(-c) * g_right / pivot[i];
                }
                prev_upper = upper[i];
            }
        }
    }

    /// Solve stage `k`'s `(C + c A) x = rhs` with the factors into `x`.
    #[inline(always)]
    fn solve(&self, k: usize, rhs: &[R], x: &mut [R]) {
        let m = rhs.len();
        let (lower, pivot, upper) = (&self.lower[k], &self.pivot[k], &self.upper[k]);
        let mut prev_x = R::splat(0.0);
        for i in 0..m {
            x[i] = if self.wire_held && i == 0 {
                rhs[0]
            } else {
                (rhs[i] - lower[i] * prev_x) / pivot[i]
            };
            prev_x = x[i];
        }
        for i in (0..m.saturating_sub(1)).rev() {
            let next = x[i + 1];
            x[i] = x[i] - upper[i] * next;
        }
    }

    /// One step of the factorised size of `temps` (the cell's nodes, updated in place), a
    /// constant `wire_power` in the wire and surroundings at `ambient`: the heat given to the
    /// surroundings and passed into the silicone, accumulated with the scheme's own stage
    /// weights (so the energy balance closes to rounding).
    #[inline(always)]
    pub(crate) fn step(
        &mut self,
        cell: &SheathCellOf<R>,
        temps: &mut [R],
        wire_power: R,
        ambient: R,
    ) -> SheathStepHeatOf<R> {
        let s = R::splat;
        let (m, dt, g_out) = (cell.nodes(), self.dt, self.g_out);
        let mut rhs = std::mem::take(&mut self.rhs);
        let mut t_n = std::mem::take(&mut self.t_n);
        let mut t_g = std::mem::take(&mut self.t_g);
        t_n.copy_from_slice(temps);
        let (out_n, contact_n) = fluxes(cell, &t_n, g_out, ambient);

        // Stage 1 (trapezoid to gamma dt): (C + c A) T_g = (C - c A) T_n + gamma dt b.
        let c1 = 0.5 * GAMMA * dt;
        for (i, r) in rhs.iter_mut().enumerate() {
            let mut a_t = s(0.0); // (A T_n)_i
            if i > 0 {
                a_t += cell.conductance[i - 1] * (t_n[i] - t_n[i - 1]);
            }
            if i + 1 < m {
                a_t += cell.conductance[i] * (t_n[i] - t_n[i + 1]);
            }
            if i + 1 == m {
                a_t += g_out * t_n[i];
            }
            *r = cell.capacity[i] * t_n[i] - s(c1) * a_t
                + s(GAMMA * dt) * source(i, m, wire_power, g_out * ambient);
        }
        if self.wire_held {
            rhs[0] = t_n[0];
        }
        self.solve(0, &rhs, &mut t_g);
        let (out_g, contact_g) = fluxes(cell, &t_g, g_out, ambient);

        // Stage 2 (BDF2): (C + d A) T_1 = C (alpha T_g - beta T_n) + d b.
        let c2 = DELTA * dt;
        for (i, r) in rhs.iter_mut().enumerate() {
            *r = cell.capacity[i] * (s(ALPHA) * t_g[i] - s(BETA) * t_n[i])
                + s(c2) * source(i, m, wire_power, g_out * ambient);
        }
        if self.wire_held {
            rhs[0] = t_n[0];
        }
        self.solve(1, &rhs, temps);
        let (out_1, contact_1) = fluxes(cell, temps, g_out, ambient);
        (self.rhs, self.t_n, self.t_g) = (rhs, t_n, t_g);
        let w_tr = s(ALPHA * GAMMA * 0.5 * dt);
        let w_bdf = s(DELTA * dt);
        SheathStepHeatOf {
            to_ambient: w_tr * (out_n + out_g) + w_bdf * out_1,
            wire_to_sheath: w_tr * (contact_n + contact_g) + w_bdf * contact_1,
        }
    }
}

/// The heat flows of a cell's temperatures `t`: out through the free face, and from the wire
/// into the first shell (0 without shells), W.
#[inline(always)]
fn fluxes<R: Real>(cell: &SheathCellOf<R>, t: &[R], g_out: R, ambient: R) -> (R, R) {
    let m = t.len();
    let contact = if m > 1 {
        cell.conductance[0] * (t[0] - t[1])
    } else {
        R::splat(0.0)
    };
    (g_out * (t[m - 1] - ambient), contact)
}

/// Node `i`'s source of `m`: the wire's power, and the surroundings through the outer face.
#[inline(always)]
fn source<R: Real>(i: usize, m: usize, wire_power: R, outer: R) -> R {
    let mut b = R::splat(0.0);
    if i == 0 {
        b += wire_power;
    }
    if i + 1 == m {
        b += outer;
    }
    b
}

#[cfg(test)]
mod tests {
    // In the crate: the lanes (`crate::num`) are crate-private.
    use super::*;
    use crate::num::Lanes;
    type L4 = Lanes<4>;

    #[test]
    fn lanes_compute_what_each_wire_computes_alone() {
        // Four different cells (wire radii and contact), free and with the wire held, several
        // step sizes: every lane has the bits of its cell stepped alone.
        let s = Sheath::ecoflex_00_30(2.4e-3, 25e-3, 8, 0.15e-3, Some(16)).unwrap();
        let radii = [0.075e-3, 0.05e-3, 0.1e-3, 0.0635e-3];
        let cells: Vec<SheathCell> = radii
            .iter()
            .enumerate()
            .map(|(l, &r)| {
                let contact = if l == 2 { 3e4 } else { f64::INFINITY };
                let s = Sheath::new(
                    s.cell_radius,
                    s.conductivity,
                    s.density,
                    s.specific_heat,
                    s.outer_h,
                    s.outer_area_ratio,
                    s.shells,
                    contact,
                )
                .unwrap();
                s.cell(r, 6450.0 * 837.0, 0.080).unwrap()
            })
            .collect();
        let lane_cell = SheathCell::lanes::<4, L4>(std::array::from_fn(|l| &cells[l]));
        let powers = [0.5, 1.0, 3.0, 6.0];
        let hs = [5.0, 10.0, 20.0, 0.0];
        for held in [false, true] {
            let mut lanes = vec![L4::splat(25.0); lane_cell.nodes()];
            let mut alone: Vec<Vec<f64>> = (0..4).map(|_| vec![25.0; cells[0].nodes()]).collect();
            if held {
                lanes[0] = L4::from_fn(|l| 80.0 + l as f64);
                for (l, a) in alone.iter_mut().enumerate() {
                    a[0] = 80.0 + l as f64;
                }
            }
            let mut tr = TrBdf2::new();
            for k in 0..200 {
                let dt = [1e-3, 1.3e-4, 2e-2][k % 3];
                tr.factorise(&lane_cell, L4::from_fn(|l| hs[l]), dt, held);
                let heat = tr.step(
                    &lane_cell,
                    &mut lanes,
                    L4::from_fn(|l| powers[l]),
                    L4::splat(25.0),
                );
                for l in 0..4 {
                    let h1 = if held {
                        cells[l].step_with_wire_held(&mut alone[l], 25.0, hs[l], dt)
                    } else {
                        cells[l].step(&mut alone[l], powers[l], 25.0, hs[l], dt)
                    }
                    .unwrap();
                    assert_eq!(heat.to_ambient.lane(l).to_bits(), h1.to_ambient.to_bits());
                    assert_eq!(
                        heat.wire_to_sheath.lane(l).to_bits(),
                        h1.wire_to_sheath.to_bits()
                    );
                }
            }
            for (l, wire) in alone.iter().enumerate() {
                for (a, b) in lanes.iter().zip(wire) {
                    assert_eq!(a.lane(l).to_bits(), b.to_bits());
                }
            }
            // The run moved the cells (not a comparison of untouched values).
            assert!(alone.iter().all(|w| w[1] > 26.0));
        }
    }
}
