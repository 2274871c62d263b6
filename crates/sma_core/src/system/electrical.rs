//! The channel circuit: the resistance law of a wire, channel currents under a current or
//! voltage drive, and the Joule power and thermal rate of every wire.

use super::{DriveKind, ScratchOf, StepDriveOf, SystemCtx, SystemCtxOf, WireScratch};
use crate::num::Real;
use crate::params::WireConstsOf;
use crate::physics::convection::wire_loss;
use crate::topology::wv;

/// Electrical resistance of a wire, ohm (docs/model.md, Resistance): resistivity mixed by phase, length
/// squared at constant volume.
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub fn resistance<R: Real>(c: &WireConstsOf<R>, t: R, xi: R, eps: R) -> R {
    let one = R::splat(1.0);
    let dt = t - c.t_ref;
    let stretch = one + eps - c.eps_r;
    (xi * c.r_m * (one + c.alpha_m * dt) + (one - xi) * c.r_a * (one + c.alpha_a * dt))
        * stretch
        * stretch
}

/// Channel currents (A) with every switch closed, for the given levels.
pub(crate) fn channel_currents(ctx: &SystemCtx, y: &[f64], level: &[f64], out: &mut [f64]) {
    let k = ctx.topo.strands_per_channel;
    for (ch, cur) in out.iter_mut().enumerate() {
        *cur = match ctx.kind {
            DriveKind::Current => level[ch],
            DriveKind::Voltage => {
                let mut r = ctx.circuit.sampling_resistance + ctx.circuit.lead_resistance;
                for w in ch * k..(ch + 1) * k {
                    let b = w * wv::N;
                    r += resistance(&ctx.consts[w], y[b + wv::T], y[b + wv::XI], y[b + wv::EPS]);
                }
                level[ch] / r
            }
        };
    }
}

/// Joule power, heat loss and thermal rate without latent heat of one wire (values `yw`)
/// carrying `i2f`, its current squared times its power factor.
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn wire_heat<R: Real>(c: &WireConstsOf<R>, yw: &[R], i2f: R, s: &mut WireScratch<R>) {
    let t = yw[wv::T];
    let r = resistance(c, t, yw[wv::XI], yw[wv::EPS]);
    s.power = r * i2f;
    let h = c.h0 + c.h2 * t * t;
    s.loss = h * c.surface * (t - c.ambient);
    s.q = (s.power - s.loss) * c.inv_heat_capacity + c.ramp;
}

/// Whether [`thermal`] is [`wire_heat`] of each wire on its own (one strand per channel,
/// current drive, the linear loss law), so that a loop over the wires can do it in passing.
#[inline(always)]
pub(crate) fn heat_per_wire<R>(ctx: &SystemCtxOf<R>) -> bool {
    one_current_strand(ctx) && !ctx.consts.first().is_some_and(|c| c.beyond_linear)
}

#[inline(always)]
fn one_current_strand<R>(ctx: &SystemCtxOf<R>) -> bool {
    ctx.topo.strands_per_channel == 1 && ctx.kind == DriveKind::Current
}

/// Joule power and the thermal rate without latent heat, per wire (the prescribed ramp when the
/// wire's temperature is held: see `WireConsts::held`). The heat loss is evaluated here, inside
/// every evaluation of the right-hand side, so RK4 and DP5 keep their order with any law.
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn thermal<R: Real>(
    ctx: &SystemCtxOf<R>,
    y: &[R],
    drive: &StepDriveOf<R>,
    sc: &mut ScratchOf<R>,
) {
    joule_and_linear_loss(ctx, y, drive, sc);
    if ctx.consts.first().is_some_and(|c| c.beyond_linear) {
        // Natural convection or radiation (the same for every wire of a bank): the loss in
        // place of the linear law's.
        let nw = ctx.consts.len();
        let wires = ctx
            .consts
            .iter()
            .zip(y[..nw * wv::N].chunks_exact(wv::N))
            .zip(sc.w[..nw].iter_mut());
        for ((c, yw), s) in wires {
            let t = yw[wv::T];
            s.loss = wire_loss(c.natural, &c.loss, c.h0, c.h2, c.surface, t, c.ambient);
            s.q = (s.power - s.loss) * c.inv_heat_capacity + c.ramp;
        }
    }
}

/// [`thermal`] with the loss `(h0 + h2 T^2) S (T - T_0)`.
#[inline(always)] // inlined into each instruction set of crate::dispatch
fn joule_and_linear_loss<R: Real>(
    ctx: &SystemCtxOf<R>,
    y: &[R],
    drive: &StepDriveOf<R>,
    sc: &mut ScratchOf<R>,
) {
    let k = ctx.topo.strands_per_channel;
    let nw = ctx.consts.len();
    if one_current_strand(ctx) {
        // One strand per channel, current drive: the same arithmetic in one flat loop.
        let wires = ctx
            .consts
            .iter()
            .zip(y[..nw * wv::N].chunks_exact(wv::N))
            .zip(sc.w[..nw].iter_mut())
            .zip(drive.level.iter().zip(drive.factor));
        for (((c, yw), s), (&i, &factor)) in wires {
            wire_heat(c, yw, i * i * factor, s);
        }
        return;
    }
    let channels = ctx
        .consts
        .chunks_exact(k)
        .zip(y[..nw * wv::N].chunks_exact(k * wv::N))
        .zip(sc.w[..nw].chunks_exact_mut(k))
        .zip(drive.level.iter().zip(drive.factor));
    for (((cs, ys), ws), (&level, &factor)) in channels {
        let mut r_strands = R::splat(0.0);
        for ((c, yw), s) in cs.iter().zip(ys.chunks_exact(wv::N)).zip(ws.iter_mut()) {
            let r = resistance(c, yw[wv::T], yw[wv::XI], yw[wv::EPS]);
            s.power = r;
            r_strands += r;
        }
        let i = match ctx.kind {
            DriveKind::Current => level,
            DriveKind::Voltage => {
                level
                    / (r_strands
                        + R::splat(ctx.circuit.sampling_resistance)
                        + R::splat(ctx.circuit.lead_resistance))
            }
        };
        let i2f = i * i * factor;
        for ((c, yw), s) in cs.iter().zip(ys.chunks_exact(wv::N)).zip(ws.iter_mut()) {
            s.power *= i2f;
            let t = yw[wv::T];
            let h = c.h0 + c.h2 * t * t;
            s.loss = h * c.surface * (t - c.ambient);
            s.q = (s.power - s.loss) * c.inv_heat_capacity + c.ramp;
        }
    }
}
