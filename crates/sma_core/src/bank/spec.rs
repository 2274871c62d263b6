//! What a bank is built from and what one call asks of it, validated in one place: the
//! [`BankSpec`] (counts, parameters, per-wire overrides, load, circuit, and the memory it will
//! take) and a call's [`Drive`] and [`Method`] (shapes, ranges, and whether the call can finish).

use crate::error::{Result, SmaError};
use crate::integrate::{Method, MELTING_POINT};
use crate::load::Load;
use crate::params::{WireConsts, WireParams, FIELDS, N_PARAMS, P};
use crate::physics::brinson::{InitialMartensite, ModulusRule};
use crate::physics::convection::AirCooling;
use crate::system::{Circuit, DriveKind};
use crate::topology::{wd, wv, Topology};

/// How everything of a bank is set up. [`BankSpec::validate`] checks all of it (and
/// [`crate::Bank::new`] calls it).
#[derive(Debug, Clone)]
pub struct BankSpec {
    /// Number of independent systems.
    pub n_systems: usize,
    /// Shape of every system (chains must match the load).
    pub topology: Topology,
    /// Base wire parameters.
    pub params: WireParams,
    /// Per-wire values replacing base parameters: (parameter index, one value per wire of the bank).
    pub overrides: Vec<(usize, Vec<f64>)>,
    /// Load law.
    pub load: Load,
    /// Per-system load multiplier (empty: all 1).
    pub load_scale: Vec<f64>,
    /// Silicone stiffness per SDS, N/m.
    pub silicone_stiffness: f64,
    /// Channel circuit.
    pub circuit: Circuit,
    /// Initial temperature of every wire (`None`: its ambient temperature), C.
    pub initial_temperature: Option<f64>,
    /// Silicone cast around every wire (docs/physics.md, "Silicone sheath"); `None`: the bare
    /// wire of docs/model.md with its own convection.
    pub sheath: Option<crate::physics::Sheath>,
    /// The wires' constitutive law (docs/physics.md, "Two martensites in the bank").
    pub constitutive: Constitutive,
    /// How the surface in air loses heat: the bare wires', or the sheath's free surface
    /// (docs/physics.md, "Convection in the bank"). The default is the wires' `h0 + h2 T^2` (or
    /// the sheath's `outer_h`) without radiation.
    pub cooling: AirCooling,
}

/// Which constitutive law the wires of a bank follow.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Constitutive {
    /// The paper's rate-form law with Liang-Rogers kinetics (docs/model.md).
    #[default]
    LiangRogers,
    /// The total-form law with detwinned and twinned martensite (Brinson 1993), installed as
    /// the setup says.
    Brinson(BrinsonSetup),
}

/// How the wires of a `brinson` bank are installed between the SDS plates (`L0` apart).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrinsonSetup {
    /// Phase of the wire before it is installed (a twinned wire under an installed tension
    /// above the detwinning band detwins).
    pub initial_martensite: InitialMartensite,
    /// Strain (from the stress-free austenite length) the wire is pre-stretched to before it is
    /// unloaded to its installed tension; `None`: no pre-stretch.
    pub pre_strain: Option<f64>,
    /// Stress of every wire as installed, Pa; `None`: the load's initial tension shared over the
    /// wires of the SDS (then the bank starts in equilibrium).
    pub install_stress: Option<f64>,
    /// Mixing rule of the Young's modulus.
    pub modulus: ModulusRule,
}

impl Default for BrinsonSetup {
    fn default() -> Self {
        BrinsonSetup {
            initial_martensite: InitialMartensite::Detwinned,
            pre_strain: None,
            install_stress: None,
            modulus: ModulusRule::Linear,
        }
    }
}

/// Largest bank accepted before allocating anything, in bytes.
pub const MAX_BANK_BYTES: u128 = 1 << 40;

/// Bytes per wire of a bank: its state, discrete memory, derived constants and initial
/// temperature.
const BYTES_PER_WIRE: u128 = ((wv::N + wd::N + 1) * 8 + std::mem::size_of::<WireConsts>()) as u128;

/// Bytes per system beside its wires (time, step size, status, counters).
const BYTES_PER_SYSTEM: u128 = 128;

/// Bytes per wire that `constitutive = Brinson` adds: the wire's law with its stress-free
/// length, and its phase state with the branch memory.
pub(super) const BYTES_PER_BRINSON_WIRE: u128 = (std::mem::size_of::<super::brinson::BrinsonWire>()
    + std::mem::size_of::<crate::physics::brinson::BrinsonState>())
    as u128;

/// Most steps one system may need in a fixed-step call (duration / dt, PWM edges, load
/// breakpoints) unless the call allows more ([`crate::CallOptions::max_steps`]): 1e8 RK4 steps
/// take minutes even for one wire; beyond that a call is a mistake (a dt in the wrong unit) more
/// often than a plan.
pub const MAX_STEPS_PER_CALL: f64 = 1e8;

/// A resolved PWM period must exceed this fraction of the largest time reached, so that every
/// period edge is a distinct float64 time (below it an edge can round onto the current time).
pub const PWM_PERIOD_RESOLUTION: f64 = 1e-9;

impl BankSpec {
    /// Bytes a bank of `n_systems` systems of `topology` holds, about (see
    /// [`crate::Bank::memory_bytes`] for a built bank).
    pub fn estimated_bytes(n_systems: usize, topology: &Topology) -> u128 {
        n_systems as u128 * topology.wires() as u128 * BYTES_PER_WIRE
            + n_systems as u128 * BYTES_PER_SYSTEM
    }

    /// Refuse a bank larger than [`MAX_BANK_BYTES`] or than the memory that can be reserved now
    /// (reserved and released at once): `TooLarge` before anything is allocated, never an abort
    /// later. Cheap; callers that read large per-wire inputs call it before reading them.
    pub fn check_size(n_systems: usize, topology: &Topology) -> Result<()> {
        Self::check_bytes(
            n_systems,
            topology,
            Self::estimated_bytes(n_systems, topology),
        )
    }

    /// Bytes this bank will hold, about: [`BankSpec::estimated_bytes`] and what its
    /// constitutive law adds per wire.
    pub fn estimated_bank_bytes(&self) -> u128 {
        let extra = match self.constitutive {
            Constitutive::LiangRogers => 0,
            Constitutive::Brinson(_) => self.n_wires() as u128 * BYTES_PER_BRINSON_WIRE,
        };
        Self::estimated_bytes(self.n_systems, &self.topology) + extra
    }

    fn check_bytes(n_systems: usize, topology: &Topology, bytes: u128) -> Result<()> {
        let n_wires = n_systems as u128 * topology.wires() as u128;
        if bytes > MAX_BANK_BYTES {
            return Err(SmaError::TooLarge {
                requested: n_wires,
                what: "wires",
                allowed: format!("needs {bytes} bytes; at most {MAX_BANK_BYTES}"),
            });
        }
        let fail = || SmaError::TooLarge {
            requested: n_wires,
            what: "wires",
            allowed: format!("needs about {bytes} bytes, more than can be allocated"),
        };
        let n = usize::try_from(bytes).map_err(|_| fail())?;
        Vec::<u8>::new().try_reserve_exact(n).map_err(|_| fail())
    }

    /// Number of wires of the bank.
    pub fn n_wires(&self) -> usize {
        self.n_systems * self.topology.wires()
    }

    /// Check everything: counts against the load, the size, the base parameters and every
    /// overridden wire's (the error names the wire), the load multipliers, the circuit and the
    /// initial temperature.
    pub fn validate(&self) -> Result<()> {
        let topo = self.topology;
        if self.n_systems == 0 {
            return Err(SmaError::arg("n_systems", 0, "at least 1"));
        }
        if topo.chains != self.load.chains() {
            return Err(SmaError::arg(
                "chains",
                topo.chains,
                format!("{} for this load", self.load.chains()),
            ));
        }
        self.load.validate()?;
        self.params.validate()?;
        Self::check_bytes(self.n_systems, &topo, self.estimated_bank_bytes())?;
        let n_wires = self.n_wires();
        for (idx, vals) in &self.overrides {
            if *idx >= N_PARAMS {
                return Err(SmaError::arg(
                    "overrides",
                    *idx,
                    format!("a parameter index < {N_PARAMS}"),
                ));
            }
            if vals.len() != n_wires {
                return Err(SmaError::arg(
                    format!("overrides[{}]", FIELDS[*idx].name),
                    format!("{} values", vals.len()),
                    format!("one per wire ({n_wires})"),
                ));
            }
        }
        if !self.load_scale.is_empty() && self.load_scale.len() != self.n_systems {
            return Err(SmaError::arg(
                "load_scale",
                format!("{} values", self.load_scale.len()),
                format!("one per system ({})", self.n_systems),
            ));
        }
        if let Some((i, &v)) = self
            .load_scale
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite() || **v < 0.0)
        {
            return Err(SmaError::arg(
                format!("load_scale[{i}]"),
                v,
                "finite and >= 0",
            ));
        }
        for (name, v) in [
            ("silicone_stiffness", self.silicone_stiffness),
            ("sampling_resistance", self.circuit.sampling_resistance),
            ("lead_resistance", self.circuit.lead_resistance),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(SmaError::arg(name, v, "finite and >= 0"));
            }
        }
        if let Some(t) = self.initial_temperature {
            if !t.is_finite() || !(-100.0..=400.0).contains(&t) {
                return Err(SmaError::arg(
                    "initial_temperature",
                    t,
                    "finite, -100 <= T <= 400 C",
                ));
            }
        }
        if !self.overrides.is_empty() {
            for wire in 0..n_wires {
                self.wire_params(wire).validate_at(Some(wire))?;
            }
        }
        if let Constitutive::Brinson(setup) = self.constitutive {
            super::brinson::validate(self, &setup)?;
        }
        self.cooling.validate(self.sheath.is_some())?;
        if self.sheath.is_none() && self.cooling.convection.is_some() {
            // The law replaces the wires' h0 and h2: per-wire values of them would be ignored.
            if let Some((idx, _)) = self
                .overrides
                .iter()
                .find(|(i, _)| *i == P::H0 as usize || *i == P::H2 as usize)
            {
                return Err(SmaError::arg(
                    format!("overrides[{}]", FIELDS[*idx].name),
                    "per-wire values",
                    "no per-wire h0 or h2 with a convection law (it replaces them); drop \
                     the convection or the override",
                ));
            }
        }
        Ok(())
    }

    /// The parameters of wire `wire` of the bank (the base with its overrides; not validated).
    pub(crate) fn wire_params(&self, wire: usize) -> WireParams {
        let mut p = self.params;
        for (idx, vals) in &self.overrides {
            p.values[*idx] = vals[wire];
        }
        p
    }

    /// The load multiplier of system `s`.
    pub(crate) fn load_scale_of(&self, s: usize) -> f64 {
        self.load_scale.get(s).copied().unwrap_or(1.0)
    }
}

/// Drive of one call for the whole bank. Level and duty broadcast like numpy from
/// `(rows, cols)` with rows in {1, n_systems} and cols in {1, channels per system}.
#[derive(Debug, Clone, Copy)]
pub struct Broadcast<'a> {
    /// Row-major values.
    pub data: &'a [f64],
    /// 1 or n_systems.
    pub rows: usize,
    /// 1 or channels.
    pub cols: usize,
}

impl Broadcast<'_> {
    /// Value for system `s`, channel `c`.
    #[inline]
    pub fn get(&self, s: usize, c: usize) -> f64 {
        let r = if self.rows == 1 { 0 } else { s };
        let k = if self.cols == 1 { 0 } else { c };
        self.data[r * self.cols + k]
    }
}

/// One call's drive.
#[derive(Debug, Clone, Copy)]
pub struct Drive<'a> {
    /// Current or voltage.
    pub kind: DriveKind,
    /// Level per channel.
    pub level: Broadcast<'a>,
    /// Duty per channel, in [0, 1].
    pub duty: Broadcast<'a>,
    /// PWM period when edges are resolved inside the integration; `None`: cycle-averaged.
    pub resolved_period: Option<f64>,
}

impl Drive<'_> {
    /// System `g`'s drive over a call from `t0` (its `channels` levels and duties).
    pub(crate) fn of_system(
        &self,
        g: usize,
        channels: usize,
        t0: f64,
    ) -> crate::integrate::SysDrive {
        crate::integrate::SysDrive {
            level: (0..channels).map(|c| self.level.get(g, c)).collect(),
            duty: (0..channels).map(|c| self.duty.get(g, c)).collect(),
            resolved_period: self.resolved_period,
            t0,
        }
    }

    /// Check shapes and values against a bank of `n_systems` systems of `channels` channels.
    pub fn check(&self, n_systems: usize, channels: usize) -> Result<()> {
        let nc = channels;
        for (name, b) in [("level", self.level), ("duty", self.duty)] {
            let name = if name == "level" {
                match self.kind {
                    DriveKind::Current => "current",
                    DriveKind::Voltage => "voltage",
                }
            } else {
                name
            };
            if !(b.rows == 1 || b.rows == n_systems)
                || !(b.cols == 1 || b.cols == nc)
                || b.data.len() != b.rows * b.cols
            {
                return Err(SmaError::arg(
                    name,
                    format!("shape ({}, {})", b.rows, b.cols),
                    format!("broadcastable to (n_systems, channels) = ({n_systems}, {nc})"),
                ));
            }
            for (i, &v) in b.data.iter().enumerate() {
                let ok = v.is_finite()
                    && (name != "duty" || (0.0..=1.0).contains(&v))
                    && (name != "voltage" || v >= 0.0);
                if !ok {
                    let allowed = if name == "duty" {
                        "finite, 0 <= duty <= 1"
                    } else if name == "voltage" {
                        "finite, >= 0 V"
                    } else {
                        "finite"
                    };
                    return Err(SmaError::arg(format!("{name}[{i}]"), v, allowed));
                }
            }
        }
        if let Some(p) = self.resolved_period {
            if !(p.is_finite() && p > 0.0) {
                return Err(SmaError::arg("pwm_period", p, "finite and > 0 s"));
            }
        }
        Ok(())
    }
}

/// Absolute zero, C.
pub const ABSOLUTE_ZERO: f64 = -273.15;

/// Check a prescribed temperature: broadcastable to `(n_systems, wires)`, every value finite,
/// from [`ABSOLUTE_ZERO`] to the melting point.
pub(crate) fn check_temperature(t: &Broadcast, n_systems: usize, wires: usize) -> Result<()> {
    if !(t.rows == 1 || t.rows == n_systems)
        || !(t.cols == 1 || t.cols == wires)
        || t.data.len() != t.rows * t.cols
    {
        return Err(SmaError::arg(
            "temperature",
            format!("shape ({}, {})", t.rows, t.cols),
            format!("broadcastable to (n_systems, wires) = ({n_systems}, {wires})"),
        ));
    }
    match t
        .data
        .iter()
        .position(|v| !(v.is_finite() && (ABSOLUTE_ZERO..=MELTING_POINT).contains(v)))
    {
        Some(i) => Err(SmaError::arg(
            format!("temperature[{i}]"),
            t.data[i],
            format!("finite, {ABSOLUTE_ZERO} <= T <= {MELTING_POINT} C (absolute zero to the melting point)"),
        )),
        None => Ok(()),
    }
}

impl Method {
    /// Check the settings.
    pub fn check(&self) -> Result<()> {
        match *self {
            Method::Rk4 { dt } => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(SmaError::arg("dt", dt, "finite and > 0 s"));
                }
            }
            Method::Adaptive {
                rtol,
                atol,
                max_steps,
                h_min,
                h_max,
            } => {
                if !(rtol.is_finite()
                    && rtol >= 0.0
                    && atol.is_finite()
                    && atol >= 0.0
                    && rtol + atol > 0.0)
                {
                    return Err(SmaError::arg(
                        "rtol/atol",
                        format!("{rtol}/{atol}"),
                        "finite, >= 0, not both 0",
                    ));
                }
                if max_steps == 0 {
                    return Err(SmaError::arg("max_steps", 0, "at least 1"));
                }
                if !(h_min.is_finite() && h_min >= 0.0) {
                    return Err(SmaError::arg("h_min", h_min, "finite and >= 0 s"));
                }
                if h_max.is_nan() || h_max <= 0.0 {
                    return Err(SmaError::arg("h_max", h_max, "> 0 s"));
                }
                if h_max < h_min {
                    return Err(SmaError::arg(
                        "h_max",
                        h_max,
                        format!("at least h_min = {h_min} s"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What a call asks of one system, for [`steps_needed`].
pub(crate) struct CallSize {
    /// Seconds to advance.
    pub duration: f64,
    /// PWM period when the edges are resolved.
    pub resolved_period: Option<f64>,
    /// The largest time the bank will reach, s.
    pub t_reach: f64,
    /// Breakpoints of a prescribed load inside the call (each ends a step).
    pub breakpoints: usize,
    /// Most steps a fixed-step call may need ([`MAX_STEPS_PER_CALL`] unless raised).
    pub max_steps: f64,
}

/// The steps one system takes in a call at most (the adaptive solver's budget, or RK4's even
/// steps, switch edges and breakpoints, doubled for the steps shortened at frontiers), after
/// refusing calls that cannot finish: more fixed steps than `max_steps`, an adaptive call whose
/// `h_max` needs more steps than its budget, or a PWM period too short to resolve at `t_reach`.
/// The method and drive are checked already.
pub(crate) fn steps_needed(call: &CallSize, method: Method) -> Result<f64> {
    let CallSize {
        duration,
        resolved_period,
        t_reach,
        breakpoints,
        max_steps,
    } = *call;
    let mut events = breakpoints as f64;
    if let Some(p) = resolved_period {
        let shortest = PWM_PERIOD_RESOLUTION * t_reach.max(1.0);
        if p < shortest {
            return Err(SmaError::arg(
                "pwm_period",
                p,
                format!(">= {shortest:e} s at the bank's time ({t_reach} s): shorter edges are not distinct float64 times"),
            ));
        }
        events += 2.0 * duration / p;
    }
    match method {
        Method::Rk4 { dt } => {
            let n = duration / dt + events;
            if n > max_steps {
                return Err(SmaError::arg(
                    "dt",
                    dt,
                    format!("a call of at most max_steps = {max_steps:e} steps per system (duration = {duration} s needs {n:.3e} with this dt, PWM period and load table); pass a larger max_steps= to allow more, or use a larger dt, or split the call"),
                ));
            }
            Ok(2.0 * n.max(1.0))
        }
        Method::Adaptive {
            max_steps, h_max, ..
        } => {
            let least = (duration / h_max).max(events);
            if least > max_steps as f64 {
                let (field, value) = if duration / h_max >= events {
                    ("h_max", h_max)
                } else {
                    ("max_steps", max_steps as f64)
                };
                return Err(SmaError::arg(
                    field,
                    value,
                    format!("a call that can finish within max_steps = {max_steps} steps per system (duration = {duration} s needs at least {least:.3e} with this h_max, PWM period and load table); pass a larger max_steps= to allow more, or a larger h_max, or split the call"),
                ));
            }
            Ok(max_steps as f64)
        }
    }
}
