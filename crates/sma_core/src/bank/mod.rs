//! A bank: many independent systems of identical topology, stored in blocks that the
//! integrators advance in parallel. Results are bit-identical for any number of threads: each
//! system is integrated on its own, in the same order of operations, whichever thread runs it.

mod advance;
mod brinson;
mod readout;
mod sheathed;
mod spec;

pub use spec::{
    BankSpec, BrinsonSetup, Broadcast, Constitutive, Drive, ABSOLUTE_ZERO, MAX_BANK_BYTES,
    MAX_STEPS_PER_CALL, PWM_PERIOD_RESOLUTION,
};

use crate::error::{Result, SmaError};
use crate::integrate::lanes;
use crate::integrate::{Method, Run};
use crate::load::Load;
use crate::params::WireConsts;
use crate::physics::convection::AirCooling;
use crate::physics::sheath::{Sheath, SheathCell};
use crate::system::{joint_pretension, Circuit};
use crate::topology::{wd, wv, Topology};
use nalgebra::DMatrix;
use readout::copy_of;
use std::sync::atomic::{AtomicBool, Ordering};

/// Systems per block. A block is the unit of parallel work (each system is integrated over the
/// whole call on its own, so the block size does not matter for the cache): about 256 wires keep
/// even a bank of a few hundred systems in enough blocks for every thread, and the per-block
/// set-up negligible. A sheathed wire costs about what a bare one does per shell, so its blocks
/// hold about 256 wire-shells (a bank of 16 systems of 8 wires is then two blocks, one per
/// thread, where it was one). Always in whole lane groups of the widest level: a system left
/// over at a block's end goes alone, at several times a lane's cost (with 6 wires per system,
/// 42 systems a block were 5 lane groups and 2 systems alone in every block).
fn systems_per_block(topo: &Topology, shells: Option<usize>) -> usize {
    let group = crate::dispatch::SimdLevel::Avx512.lanes();
    let wire_cost = topo.wires() * (1 + shells.unwrap_or(0));
    (WIRES_PER_BLOCK / wire_cost)
        .next_multiple_of(group)
        .clamp(group, WIRES_PER_BLOCK)
}

/// Wires a block aims at (see [`systems_per_block`]).
const WIRES_PER_BLOCK: usize = 256;

/// What `advance` changes in a block, one column per system: copied before a call that must
/// leave the bank as it was on Ctrl-C.
#[derive(Debug, Clone)]
struct BlockState {
    y: DMatrix<f64>,
    disc: DMatrix<f64>,
    time: Vec<f64>,
    last_h: Vec<f64>,
    status: Vec<u8>,
    fail_time: Vec<f64>,
    steps: Vec<u64>,
    rejected: Vec<u64>,
    /// Shell temperatures of every wire's sheath, C: system-major, then wire, then shell
    /// (empty without a sheath). Advanced by its own implicit step (`sheathed`), not in `y`.
    shells: Vec<f64>,
    /// Phase state of every wire under `constitutive = Brinson` (empty otherwise).
    phases: Vec<crate::physics::brinson::BrinsonState>,
}

impl BlockState {
    /// A copy, allocated fallibly.
    fn try_clone(&self) -> Result<Self> {
        let matrix = |m: &DMatrix<f64>| -> Result<DMatrix<f64>> {
            Ok(DMatrix::from_vec(
                m.nrows(),
                m.ncols(),
                copy_of(m.as_slice(), "state values")?,
            ))
        };
        Ok(BlockState {
            y: matrix(&self.y)?,
            disc: matrix(&self.disc)?,
            time: copy_of(&self.time, "system values")?,
            last_h: copy_of(&self.last_h, "system values")?,
            status: copy_of(&self.status, "system values")?,
            fail_time: copy_of(&self.fail_time, "system values")?,
            steps: copy_of(&self.steps, "system values")?,
            rejected: copy_of(&self.rejected, "system values")?,
            shells: copy_of(&self.shells, "shell values")?,
            phases: copy_of(&self.phases, "wire values")?,
        })
    }
}

/// Systems of a bank stored together: their constants and their [`BlockState`].
#[derive(Debug, Clone)]
struct Block {
    n: usize,
    consts: Vec<WireConsts>,
    /// Every wire's discretised sheath (empty without a sheath).
    cells: Vec<SheathCell>,
    /// Every wire's law under `constitutive = Brinson` (empty otherwise).
    brinson: Vec<brinson::BrinsonWire>,
    t_init: Vec<f64>,
    load_scale: Vec<f64>,
    state: BlockState,
}

/// Rows `pick(0..n)` of `v`, which holds `of` systems' values in equal rows (empty if `v` is).
fn rows_of<T: Clone>(v: &[T], of: usize, n: usize, pick: impl Fn(usize) -> usize) -> Vec<T> {
    let per = v.len() / of;
    (0..n)
        .flat_map(|l| v[pick(l) * per..(pick(l) + 1) * per].iter().cloned())
        .collect()
}

/// Rows `0..count` of `src` (of `src_n` systems) into rows `s..s + count` of `dst` (of `dst_n`).
fn put_rows<T: Clone>(
    dst: &mut [T],
    dst_n: usize,
    s: usize,
    src: &[T],
    src_n: usize,
    count: usize,
) {
    let per = dst.len() / dst_n;
    debug_assert_eq!(per, src.len() / src_n);
    dst[s * per..(s + count) * per].clone_from_slice(&src[..count * per]);
}

impl Block {
    /// Systems `s..s + count` of this block, then copies of the last of them up to `n`
    /// systems: the block of one lane group at this block's end (the copies' results are not
    /// used; [`Block::take_back`] returns the state of the others).
    fn padded(&self, s: usize, count: usize, n: usize) -> Block {
        let of = self.n;
        let pick = |l: usize| s + l.min(count - 1);
        let matrix =
            |m: &DMatrix<f64>| DMatrix::from_vec(m.nrows(), n, rows_of(m.as_slice(), of, n, pick));
        let st = &self.state;
        Block {
            n,
            consts: rows_of(&self.consts, of, n, pick),
            cells: rows_of(&self.cells, of, n, pick),
            brinson: rows_of(&self.brinson, of, n, pick),
            t_init: rows_of(&self.t_init, of, n, pick),
            load_scale: rows_of(&self.load_scale, of, n, pick),
            state: BlockState {
                y: matrix(&st.y),
                disc: matrix(&st.disc),
                time: rows_of(&st.time, of, n, pick),
                last_h: rows_of(&st.last_h, of, n, pick),
                status: rows_of(&st.status, of, n, pick),
                fail_time: rows_of(&st.fail_time, of, n, pick),
                steps: rows_of(&st.steps, of, n, pick),
                rejected: rows_of(&st.rejected, of, n, pick),
                shells: rows_of(&st.shells, of, n, pick),
                phases: rows_of(&st.phases, of, n, pick),
            },
        }
    }

    /// The state of systems `0..count` of `padded` (a [`Block::padded`] of this block's
    /// systems `s..s + count`) back into them; the constants do not change in a call.
    fn take_back(&mut self, padded: &Block, s: usize, count: usize) {
        let (n, pn) = (self.n, padded.n);
        let (st, ps) = (&mut self.state, &padded.state);
        put_rows(st.y.as_mut_slice(), n, s, ps.y.as_slice(), pn, count);
        put_rows(st.disc.as_mut_slice(), n, s, ps.disc.as_slice(), pn, count);
        put_rows(&mut st.time, n, s, &ps.time, pn, count);
        put_rows(&mut st.last_h, n, s, &ps.last_h, pn, count);
        put_rows(&mut st.status, n, s, &ps.status, pn, count);
        put_rows(&mut st.fail_time, n, s, &ps.fail_time, pn, count);
        put_rows(&mut st.steps, n, s, &ps.steps, pn, count);
        put_rows(&mut st.rejected, n, s, &ps.rejected, pn, count);
        put_rows(&mut st.shells, n, s, &ps.shells, pn, count);
        put_rows(&mut st.phases, n, s, &ps.phases, pn, count);
    }

    /// A copy, allocated fallibly.
    fn try_clone(&self) -> Result<Self> {
        Ok(Block {
            n: self.n,
            consts: copy_of(&self.consts, "wires")?,
            cells: copy_of(&self.cells, "wires")?,
            brinson: copy_of(&self.brinson, "wires")?,
            t_init: copy_of(&self.t_init, "wires")?,
            load_scale: copy_of(&self.load_scale, "systems")?,
            state: self.state.try_clone()?,
        })
    }
}

/// How a call treats Ctrl-C and failed systems.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CallOptions {
    /// Copy the mutable state first, so that a cancelled call leaves the bank exactly as it was
    /// (the copy costs about one step: for long calls).
    pub keep_on_cancel: bool,
    /// Return [`SmaError::SystemFailed`] if any system has failed by the end of the call.
    pub strict: bool,
    /// Most steps one system may need in a fixed-step call (`None`: [`MAX_STEPS_PER_CALL`]); the
    /// adaptive solver's budget is its own `max_steps`.
    pub max_steps: Option<u64>,
}

/// The ensemble.
#[derive(Debug, Clone)]
pub struct Bank {
    topo: Topology,
    n: usize,
    per_block: usize,
    load: Load,
    silicone_stiffness: f64,
    circuit: Circuit,
    blocks: Vec<Block>,
    /// The sheath and its shell count (the same for every wire).
    sheath: Option<(Sheath, usize)>,
    constitutive: Constitutive,
    cooling: AirCooling,
}

/// A copy of a load's table, allocated fallibly.
pub(crate) fn copy_table(v: &[f64]) -> Result<Vec<f64>> {
    copy_of(v, "load table points")
}

fn alloc(len: usize, value: f64, what: &'static str) -> Result<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| SmaError::TooLarge {
        requested: len as u128,
        what,
        allowed: "allocation failed: not enough memory".into(),
    })?;
    v.resize(len, value);
    Ok(v)
}

impl Bank {
    /// Build a bank from a spec ([`BankSpec::validate`]d first); every system starts stretched
    /// and fully martensitic.
    pub fn new(spec: BankSpec) -> Result<Self> {
        spec.validate()?;
        let topo = spec.topology;
        let w = topo.wires();
        let (ns, nd) = (topo.n_state(), topo.n_disc());
        let sheath = match spec.sheath {
            Some(sh) => Some((sh, sheathed::shell_count(&spec, &sh)?)),
            None => None,
        };
        let per_block = systems_per_block(&topo, sheath.map(|(_, n)| n));
        let mut blocks = Vec::new();
        let mut first = 0;
        while first < spec.n_systems {
            let n = per_block.min(spec.n_systems - first);
            let mut consts = Vec::new();
            consts
                .try_reserve_exact(n * w)
                .map_err(|_| SmaError::TooLarge {
                    requested: spec.n_wires() as u128,
                    what: "wires",
                    allowed: "not enough memory".into(),
                })?;
            for wi in first * w..(first + n) * w {
                let c = WireConsts::new(&spec.wire_params(wi));
                // With a sheath the bank's cooling acts on the sheet's free surface instead.
                consts.push(if sheath.is_some() {
                    c
                } else {
                    c.cooled(&spec.cooling)
                });
            }
            let load_scale: Vec<f64> = (first..first + n).map(|s| spec.load_scale_of(s)).collect();
            let cells = match &sheath {
                Some((sh, shells)) => sheathed::cells(sh, *shells, &consts)?,
                None => Vec::new(),
            };
            let mut block = Block {
                n,
                t_init: Vec::with_capacity(n * w),
                consts,
                cells,
                brinson: Vec::new(),
                load_scale,
                state: BlockState {
                    y: DMatrix::from_vec(ns, n, alloc(ns * n, 0.0, "state values")?),
                    disc: DMatrix::from_vec(nd, n, alloc(nd * n, 0.0, "state values")?),
                    time: vec![0.0; n],
                    last_h: vec![0.0; n],
                    status: vec![0; n],
                    fail_time: vec![f64::NAN; n],
                    steps: vec![0; n],
                    rejected: vec![0; n],
                    shells: Vec::new(),
                    phases: Vec::new(),
                },
            };
            for s in 0..n {
                let cs = &block.consts[s * w..(s + 1) * w];
                let t_init: Vec<f64> = cs
                    .iter()
                    .map(|c| spec.initial_temperature.unwrap_or(c.ambient))
                    .collect();
                initial_state(
                    &topo,
                    &spec.load,
                    block.load_scale[s],
                    cs,
                    &t_init,
                    block.state.y.column_mut(s).as_mut_slice(),
                    block.state.disc.column_mut(s).as_mut_slice(),
                );
                block.t_init.extend(t_init);
                // A load no wire can carry: reported from the start.
                let y = block.state.y.column(s);
                if (0..w).any(|i| y[i * wv::N + wv::SIG].abs() > crate::integrate::BREAKING_STRESS)
                {
                    block.state.status[s] = crate::integrate::Status::Overstressed as u8;
                    block.state.fail_time[s] = 0.0;
                }
            }
            if let Constitutive::Brinson(setup) = &spec.constitutive {
                brinson::install_block(&spec, setup, first, &mut block)?;
            }
            if let Some((_, shells)) = sheath {
                // The cast starts at its wire's initial temperature.
                let t = &block.t_init;
                block.state.shells = t
                    .iter()
                    .flat_map(|&v| std::iter::repeat_n(v, shells))
                    .collect();
            }
            blocks.push(block);
            first += n;
        }
        Ok(Bank {
            topo,
            n: spec.n_systems,
            per_block,
            load: spec.load,
            silicone_stiffness: spec.silicone_stiffness,
            circuit: spec.circuit,
            blocks,
            sheath,
            constitutive: spec.constitutive,
            cooling: spec.cooling,
        })
    }

    /// A copy of the bank (state, parameters, load), or `TooLarge` if the memory for it is not
    /// there (`Clone` aborts instead).
    pub fn try_clone(&self) -> Result<Self> {
        let mut blocks = readout::room(self.blocks.len(), "systems")?;
        for b in &self.blocks {
            blocks.push(b.try_clone()?);
        }
        Ok(Bank {
            topo: self.topo,
            n: self.n,
            per_block: self.per_block,
            load: self.load.try_clone()?,
            silicone_stiffness: self.silicone_stiffness,
            circuit: self.circuit,
            sheath: self.sheath,
            constitutive: self.constitutive,
            cooling: self.cooling,
            blocks,
        })
    }

    /// Number of systems.
    pub fn n_systems(&self) -> usize {
        self.n
    }
    /// Shape of each system.
    pub fn topology(&self) -> Topology {
        self.topo
    }
    /// The load law.
    pub fn load(&self) -> &Load {
        &self.load
    }
    /// The channel circuit.
    pub fn circuit(&self) -> Circuit {
        self.circuit
    }
    /// How the surface in air loses heat (the bare wires', or the sheath's free surface).
    pub fn cooling(&self) -> AirCooling {
        self.cooling
    }

    /// Check a drive against this bank.
    pub fn check_drive(&self, drive: &Drive) -> Result<()> {
        drive.check(self.n, self.topo.channels())
    }

    /// Check a call (duration, method, drive) and estimate its work: the steps one system takes
    /// at most. Rejects calls that could never finish (see [`MAX_STEPS_PER_CALL`] and
    /// [`PWM_PERIOD_RESOLUTION`]). [`Bank::advance_with`] runs the same check.
    pub fn check_call(&self, duration: f64, drive: &Drive, method: Method) -> Result<f64> {
        self.check_call_with(duration, drive, method, CallOptions::default())
    }

    /// [`Bank::check_call`] with the call's options (its step limit).
    pub fn check_call_with(
        &self,
        duration: f64,
        drive: &Drive,
        method: Method,
        options: CallOptions,
    ) -> Result<f64> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(SmaError::arg("duration", duration, "finite and >= 0 s"));
        }
        method.check()?;
        self.check_drive(drive)?;
        if duration == 0.0 {
            return Ok(1.0);
        }
        let times = self.blocks.iter().flat_map(|b| b.state.time.iter());
        let (t_min, t_max) = times.fold((f64::INFINITY, 0.0_f64), |(lo, hi), &t| {
            (lo.min(t), hi.max(t.abs()))
        });
        let breaks = self.load.breakpoints();
        let breakpoints = breaks.partition_point(|&b| b <= t_max + duration)
            - breaks.partition_point(|&b| b <= t_min);
        let size = spec::CallSize {
            duration,
            resolved_period: drive.resolved_period,
            t_reach: t_max + duration,
            breakpoints,
            max_steps: options.max_steps.map_or(MAX_STEPS_PER_CALL, |n| n as f64),
        };
        spec::steps_needed(&size, method)
    }

    /// Advance every system by `duration` seconds with `drive`, on rayon's current pool (run it
    /// inside `ThreadPool::install` to choose the threads). Failed systems stay frozen with
    /// their status. Returns `Err(Cancelled)` when `cancel` is raised (systems then stand at
    /// different times; see [`Bank::advance_cancellable`] to keep the bank unchanged instead).
    pub fn advance(
        &mut self,
        duration: f64,
        drive: &Drive,
        method: Method,
        cancel: &AtomicBool,
    ) -> Result<()> {
        self.advance_with(duration, drive, method, CallOptions::default(), cancel)
    }

    /// [`Bank::advance`] that first copies the mutable state, so that a cancelled call leaves
    /// the bank exactly as it was. The copy costs about one step: use it for long calls.
    pub fn advance_cancellable(
        &mut self,
        duration: f64,
        drive: &Drive,
        method: Method,
        cancel: &AtomicBool,
    ) -> Result<()> {
        let options = CallOptions {
            keep_on_cancel: true,
            ..CallOptions::default()
        };
        self.advance_with(duration, drive, method, options, cancel)
    }

    /// [`Bank::advance`] with the [`CallOptions`] spelled out.
    pub fn advance_with(
        &mut self,
        duration: f64,
        drive: &Drive,
        method: Method,
        options: CallOptions,
        cancel: &AtomicBool,
    ) -> Result<()> {
        self.run_call(duration, drive, None, method, options, cancel)
    }

    /// Check a prescribed temperature for a call of `duration` (see
    /// [`Bank::advance_prescribed`]): its shape and that every value is a temperature a wire can
    /// have, from absolute zero to the melting point.
    pub fn check_temperature(&self, duration: f64, temperature: &Broadcast) -> Result<()> {
        if self.sheath.is_some() {
            return Err(SmaError::arg(
                "temperature",
                "a prescribed temperature",
                "bare wires only (a sheathed wire's temperature follows its heat balance)",
            ));
        }
        spec::check_temperature(temperature, self.n, self.topo.wires())?;
        if duration.is_nan() || duration <= 0.0 {
            return Err(SmaError::arg(
                "duration",
                duration,
                "> 0 s when the temperature is prescribed (a ramp needs time)",
            ));
        }
        Ok(())
    }

    /// [`Bank::advance_with`] with the wires' temperature prescribed instead of computed: every
    /// wire goes by a linear ramp from its temperature now to `temperature` (C, broadcast from
    /// `(rows, cols)` with rows in {1, n_systems}, cols in {1, wires per system}) at the end of
    /// the call, so that a sequence of calls prescribes a piecewise-linear `T(t)`. The heat
    /// balance is bypassed (`T'` is the ramp's rate); the kinetics, the stress coupling, the
    /// resistance, the Joule power of `drive` and the latent-heat counter run as usual, and the
    /// heat the surroundings (a chamber) supply is booked as negative loss, so that
    /// `E_el - E_loss - E_lat = rho c V (T - T_start)` holds. Runs on the scalar path.
    pub fn advance_prescribed(
        &mut self,
        duration: f64,
        drive: &Drive,
        temperature: &Broadcast,
        method: Method,
        options: CallOptions,
        cancel: &AtomicBool,
    ) -> Result<()> {
        self.check_temperature(duration, temperature)?;
        self.run_call(duration, drive, Some(*temperature), method, options, cancel)
    }

    fn run_call(
        &mut self,
        duration: f64,
        drive: &Drive,
        temperature: Option<Broadcast>,
        method: Method,
        options: CallOptions,
        cancel: &AtomicBool,
    ) -> Result<()> {
        self.check_call_with(duration, drive, method, options)?;
        if duration == 0.0 {
            return self.check_strict(options);
        }
        let snapshot = if options.keep_on_cancel {
            // A fallible copy: too little memory for it is an error, never an abort.
            let mut copy = readout::room(self.blocks.len(), "systems")?;
            for b in &self.blocks {
                copy.push(b.state.try_clone().map_err(|_| {
                    SmaError::TooLarge {
                        requested: self.n as u128,
                        what: "systems",
                        allowed:
                            "not enough memory for the copy that keeps the bank unchanged on Ctrl-C"
                                .into(),
                    }
                })?);
            }
            Some(copy)
        } else {
            None
        };
        let call = advance::Call {
            shared: lanes::Shared {
                topo: self.topo,
                load: &self.load,
                silicone_stiffness: self.silicone_stiffness,
                circuit: self.circuit,
                kind: drive.kind,
            },
            duration,
            drive,
            run: Run { method, cancel },
            temperature,
            outer: advance::OuterSurface {
                outer_h: self.sheath.map_or(0.0, |(s, _)| s.outer_h),
                cooling: self.cooling,
            },
        };
        let per_block = self.per_block;
        let run =
            |bi: usize, block: &mut Block| advance::advance_block(&call, bi * per_block, block);
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            self.blocks
                .par_iter_mut()
                .enumerate()
                .for_each(|(bi, b)| run(bi, b));
        }
        #[cfg(not(feature = "parallel"))]
        {
            self.blocks
                .iter_mut()
                .enumerate()
                .for_each(|(bi, b)| run(bi, b));
        }
        if cancel.load(Ordering::Relaxed) {
            if let Some(s) = snapshot {
                for (b, st) in self.blocks.iter_mut().zip(s) {
                    b.state = st;
                }
            }
            return Err(SmaError::Cancelled);
        }
        self.check_strict(options)
    }

    /// Strict mode: the first failed system as an error.
    fn check_strict(&self, options: CallOptions) -> Result<()> {
        if options.strict {
            if let Some((system, time, status, count)) = self.first_failure() {
                return Err(SmaError::SystemFailed {
                    count,
                    system,
                    time,
                    status: status.name(),
                });
            }
        }
        Ok(())
    }
}

fn initial_state(
    topo: &Topology,
    load: &Load,
    load_scale: f64,
    consts: &[WireConsts],
    t_init: &[f64],
    y: &mut [f64],
    disc: &mut [f64],
) {
    let wps = topo.wires_per_sds();
    let m = topo.sds_per_chain;
    for ch in 0..topo.chains {
        let (force, chain_taut) = match load {
            Load::Joint(j) => (joint_pretension(j, load_scale, ch), true),
            Load::Blocked | Load::Prescribed { .. } => (0.0, true),
            law => law
                .law(0.0, load_scale)
                .map_or((0.0, false), |(f, _)| (f.max(0.0), f >= 0.0)),
        };
        y[topo.chain_offset() + ch] = force;
        disc[topo.wires() * wd::N + ch] = if chain_taut { 1.0 } else { 0.0 };
        for s in ch * m..(ch + 1) * m {
            let area: f64 = consts[s * wps..(s + 1) * wps].iter().map(|c| c.area).sum();
            for w in s * wps..(s + 1) * wps {
                let b = w * wv::N;
                let c = &consts[w];
                y[b + wv::T] = t_init[w];
                y[b + wv::XI] = 1.0;
                y[b + wv::EPS] = c.eps_r;
                y[b + wv::SIG] = force / area;
                let d = w * wd::N;
                disc[d + wd::BRANCH] = 0.0;
                disc[d + wd::ANGLE] = 0.0;
                disc[d + wd::XI_R] = 1.0;
                disc[d + wd::TAUT] = 1.0;
                disc[d + wd::PEAK] = t_init[w];
                disc[d + wd::COEF] = crate::system::anchor_coef(false, 0.0, 1.0);
                disc[d + wd::FRONT] = 0.0;
                disc[d + wd::O_ANGLE] = std::f64::consts::PI;
                disc[d + wd::O_XI_R] = 1.0;
                disc[d + wd::O_FRONT] = std::f64::consts::PI;
                disc[d + wd::O_EXIT] = f64::NAN;
            }
        }
    }
}
