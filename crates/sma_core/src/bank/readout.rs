//! What a bank reads out: per-wire, per-SDS, per-chain and per-system values, system-major
//! (all values of system 0 first). Every readout allocates its result fallibly: too little
//! memory is [`SmaError::TooLarge`], never an abort.

use super::{Bank, Block};
use crate::bank::Broadcast;
use crate::error::{Result, SmaError};
use crate::integrate::Status;
use crate::params::WireConsts;
use crate::system::{channel_currents, resistance, DriveKind, SystemCtx};
use crate::topology::{wd, wv};

/// An empty vector with room for `len` values, or `TooLarge` if the memory is not there.
pub(crate) fn room<T>(len: usize, what: &'static str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| SmaError::TooLarge {
        requested: len as u128,
        what,
        allowed: "not enough memory for the readout".into(),
    })?;
    Ok(v)
}

/// A copy of `src` allocated fallibly.
pub(crate) fn copy_of<T: Clone>(src: &[T], what: &'static str) -> Result<Vec<T>> {
    let mut out = room(src.len(), what)?;
    out.extend_from_slice(src);
    Ok(out)
}

impl Bank {
    /// One value per wire, system-major: `f(block, k, y)` for the wire `k` of its block
    /// (`k = s * wires + i`: its constants are `block.consts[k]`) with its ODE values `y`.
    fn gather_wire(&self, f: impl Fn(&Block, usize, &[f64]) -> f64) -> Result<Vec<f64>> {
        let w = self.topo.wires();
        let mut out = room(self.n * w, "wire values")?;
        for b in &self.blocks {
            for s in 0..b.n {
                let y = b.state.y.column(s);
                let y = y.as_slice();
                for i in 0..w {
                    out.push(f(b, s * w + i, &y[i * wv::N..(i + 1) * wv::N]));
                }
            }
        }
        Ok(out)
    }

    /// One ODE variable of every wire (see [`crate::topology::wv`]), system-major.
    pub fn wire_var(&self, var: usize) -> Result<Vec<f64>> {
        self.gather_wire(|_, _, y| y[var])
    }
    /// Unrecoverable (plastic) strain of every wire as a share of its installed length `L0`:
    /// its permanent elongation over `L0`, under either law. The Brinson step carries it from
    /// the stress-free austenite length `L_A` (its strain's reference), so it is scaled by
    /// `L_A/L0` here; the rate form's is from `L0` already (docs/physics.md, "Two martensites
    /// in the bank").
    pub fn plastic_strain(&self) -> Result<Vec<f64>> {
        self.gather_wire(|b, k, y| match b.brinson.get(k) {
            Some(bw) => y[wv::EPS_P] * bw.austenite_length() / b.consts[k].length,
            None => y[wv::EPS_P],
        })
    }
    /// Electrical resistance of every wire, ohm.
    pub fn resistance(&self) -> Result<Vec<f64>> {
        self.gather_wire(|b, k, y| resistance(&b.consts[k], y[wv::T], y[wv::XI], y[wv::EPS]))
    }
    /// Contraction `L0 (eps_r - eps)` of every wire, m.
    pub fn wire_contraction(&self) -> Result<Vec<f64>> {
        self.gather_wire(|b, k, y| {
            let c = &b.consts[k];
            c.length * (c.eps_r - y[wv::EPS])
        })
    }
    /// Heat stored since the start, `rho c V (T - T_init)`, J, per wire.
    pub fn stored_heat(&self) -> Result<Vec<f64>> {
        self.gather_wire(|b, k, y| b.consts[k].heat_capacity * (y[wv::T] - b.t_init[k]))
    }
    /// Whether each wire carries load (1) or is slack (0).
    pub fn taut(&self) -> Result<Vec<f64>> {
        self.gather_disc(|w| w * wd::N + wd::TAUT, self.topo.wires())
    }
    /// Highest temperature of each wire at a step end since the start or the last
    /// [`Bank::reset_peaks`], C.
    pub fn peak_temperature(&self) -> Result<Vec<f64>> {
        self.gather_disc(|w| w * wd::N + wd::PEAK, self.topo.wires())
    }
    /// Restart the peak temperatures from the current temperatures.
    pub fn reset_peaks(&mut self) {
        let w = self.topo.wires();
        for b in &mut self.blocks {
            for s in 0..b.n {
                for i in 0..w {
                    let t = b.state.y[(i * wv::N + wv::T, s)];
                    b.state.disc[(i * wd::N + wd::PEAK, s)] = t;
                }
            }
        }
    }
    /// Branch of each wire: 0 heating (M -> A), 1 cooling (A -> M).
    pub fn branch(&self) -> Result<Vec<f64>> {
        self.gather_disc(|w| w * wd::N + wd::BRANCH, self.topo.wires())
    }
    fn gather_disc(&self, index: impl Fn(usize) -> usize, count: usize) -> Result<Vec<f64>> {
        let mut out = room(self.n * count, "wire values")?;
        for b in &self.blocks {
            for s in 0..b.n {
                let d = b.state.disc.column(s);
                out.extend((0..count).map(|i| d[index(i)]));
            }
        }
        Ok(out)
    }
    fn gather_state(&self, offset: usize, count: usize) -> Result<Vec<f64>> {
        let mut out = room(self.n * count, "state values")?;
        for b in &self.blocks {
            for s in 0..b.n {
                let y = b.state.y.column(s);
                out.extend((0..count).map(|i| y[offset + i]));
            }
        }
        Ok(out)
    }
    /// Contraction of every SDS, m.
    pub fn sds_contraction(&self) -> Result<Vec<f64>> {
        self.gather_state(self.topo.sds_offset(), self.topo.sds())
    }
    /// Tension of every chain, N.
    pub fn chain_force(&self) -> Result<Vec<f64>> {
        self.gather_state(self.topo.chain_offset(), self.topo.chains)
    }
    /// Contraction of every chain (sum of its SDSs), m.
    pub fn chain_contraction(&self) -> Result<Vec<f64>> {
        let m = self.topo.sds_per_chain;
        let sds = self.sds_contraction()?;
        let mut out = room(sds.len() / m.max(1), "chain values")?;
        out.extend(sds.chunks(m).map(|c| c.iter().sum::<f64>()));
        Ok(out)
    }
    /// Joint angle (rad) and angular velocity (rad/s) of every system (zero without a joint).
    pub fn joint(&self) -> Result<(Vec<f64>, Vec<f64>)> {
        let v = self.gather_state(self.topo.joint_offset(), 2)?;
        let (mut angle, mut rate) = (room(self.n, "joint values")?, room(self.n, "joint values")?);
        angle.extend(v.iter().step_by(2));
        rate.extend(v.iter().skip(1).step_by(2));
        Ok((angle, rate))
    }
    /// Resistance of every channel (its strands in series), ohm.
    pub fn channel_resistance(&self) -> Result<Vec<f64>> {
        let k = self.topo.strands_per_channel;
        let r = self.resistance()?;
        let mut out = room(r.len() / k.max(1), "channel values")?;
        out.extend(r.chunks(k).map(|c| c.iter().sum::<f64>()));
        Ok(out)
    }
    /// Channel currents (A) with every switch closed at the given levels.
    pub fn channel_current(&self, kind: DriveKind, level: Broadcast) -> Result<Vec<f64>> {
        let nc = self.topo.channels();
        let mut out = room(self.n * nc, "channel values")?;
        out.resize(self.n * nc, 0.0);
        let mut lv = room(nc, "channel values")?;
        lv.resize(nc, 0.0);
        let mut first = 0;
        for b in &self.blocks {
            for s in 0..b.n {
                let g = first + s;
                for (c, l) in lv.iter_mut().enumerate() {
                    *l = level.get(g, c);
                }
                let ctx = self.ctx(b, s, kind);
                channel_currents(
                    &ctx,
                    b.state.y.column(s).as_slice(),
                    &lv,
                    &mut out[g * nc..(g + 1) * nc],
                );
            }
            first += b.n;
        }
        Ok(out)
    }
    fn ctx<'a>(&'a self, b: &'a Block, s: usize, kind: DriveKind) -> SystemCtx<'a> {
        let w = self.topo.wires();
        SystemCtx {
            topo: self.topo,
            consts: &b.consts[s * w..(s + 1) * w],
            load: &self.load,
            load_scale: b.load_scale[s],
            silicone_stiffness: self.silicone_stiffness,
            circuit: self.circuit,
            kind,
        }
    }
    /// Time of every system, s.
    pub fn time(&self) -> Result<Vec<f64>> {
        self.per_system(|b| &b.state.time, "system values")
    }
    /// Status code of every system (see [`Status`]).
    pub fn status(&self) -> Result<Vec<u8>> {
        self.per_system(|b| &b.state.status, "system values")
    }
    /// Time at which each failed system failed (NaN when it has not).
    pub fn fail_time(&self) -> Result<Vec<f64>> {
        self.per_system(|b| &b.state.fail_time, "system values")
    }
    /// Accepted and rejected steps of each system in the last call.
    pub fn steps(&self) -> Result<(Vec<u64>, Vec<u64>)> {
        Ok((
            self.per_system(|b| &b.state.steps, "system values")?,
            self.per_system(|b| &b.state.rejected, "system values")?,
        ))
    }
    /// One per-system value of every block, system-major.
    fn per_system<T: Copy>(
        &self,
        field: impl Fn(&Block) -> &Vec<T>,
        what: &'static str,
    ) -> Result<Vec<T>> {
        let mut out = room(self.n, what)?;
        for b in &self.blocks {
            out.extend_from_slice(field(b));
        }
        Ok(out)
    }

    /// The first failed system, if any: (index, time, status, how many have failed).
    pub fn first_failure(&self) -> Option<(usize, f64, Status, usize)> {
        let (mut count, mut first, mut base) = (0, None, 0);
        for b in &self.blocks {
            for (s, &c) in b.state.status.iter().enumerate() {
                if c != 0 {
                    count += 1;
                    first = first.or(Some((base + s, b.state.fail_time[s], Status::from_code(c))));
                }
            }
            base += b.n;
        }
        first.map(|(i, t, st)| (i, t, st, count))
    }
    /// Bytes held by the bank's arrays.
    pub fn memory_bytes(&self) -> usize {
        self.blocks
            .iter()
            .map(|b| {
                (b.state.y.len() + b.state.disc.len() + b.t_init.len() + 4 * b.n) * 8
                    + b.consts.len() * std::mem::size_of::<WireConsts>()
                    + 10 * b.n
                    + b.brinson.len() * std::mem::size_of::<super::brinson::BrinsonWire>()
                    + b.state.phases.len()
                        * std::mem::size_of::<crate::physics::brinson::BrinsonState>()
            })
            .sum()
    }
}
