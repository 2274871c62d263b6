//! `amm.WireBank`: many systems of SMA wires advanced together from one Python call.
//!
//! A little over 600 lines: pyo3 takes one `#[pymethods]` block per class (without its
//! `multiple-pymethods` feature), so the constructor, `advance` and the generated readouts stay
//! together here; running calls lives in `run.rs`, conversions in `conv.rs`.

use crate::conv::{broadcast2, broadcast_to, check_levels, f64_array, Int};
use crate::errors::{internal_error, param_error, CoreError};
use crate::load::PyLoad;
use crate::params::PyWireParams;
use crate::pools::{pool_for, Pools};
use crate::run::{guarded, shielded, watched, WATCHED_WORK};
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sma_core::bank::{Bank, BankSpec, Broadcast, CallOptions, Drive};
use sma_core::params::{field_index, FIELDS};
use sma_core::topology::wv;
use sma_core::{Circuit, DriveKind, Method, SmaError, Status, Topology};
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

/// The `#[pymethods]` of `WireBank` with its readout getters generated: every line
/// `name: Cols [as "dtype"], |bank| values;` under its doc comment becomes a property returning
/// a read-only array of those values (see `PyWireBank::readout`).
macro_rules! pymethods_with_readouts {
    (
        readouts {
            $( $(#[doc = $doc:literal])+ $name:ident: $cols:ident $(as $dtype:literal)?, $read:expr; )*
        }
        $($methods:tt)*
    ) => {
        #[pymethods]
        impl PyWireBank {
            $(
                $(#[doc = $doc])+
                #[getter]
                fn $name<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    self.readout(py, Cols::$cols, $read, None $(.or(Some($dtype)))?)
                }
            )*
            $($methods)*
        }
    };
}

/// The adaptive solver's step budget per system and call unless `max_steps` is given.
const ADAPTIVE_MAX_STEPS: u64 = 1_000_000;

/// Many independent systems of SMA wires (see the package documentation for the topology).
#[pyclass(module = "amm._core", name = "WireBank")]
pub struct PyWireBank {
    inner: Bank,
    /// The constructor of its load (the core keeps only the law).
    load_kind: crate::load::Kind,
    /// Its pools of a chosen number of threads (`threads=n`), by count.
    pools: Mutex<Pools>,
    /// Test hook (feature `test-hooks`): the next `advance` panics inside a rayon worker of its
    /// own pool, on the same thread, guard and join path as a real call.
    #[cfg(feature = "test-hooks")]
    panic_in_next_advance: bool,
}

impl PyWireBank {
    /// Channel currents at supply `voltage` (checked), system-major.
    fn currents_at(&self, py: Python<'_>, voltage: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let (n, c) = (self.inner.n_systems(), self.inner.topology().channels());
        let (data, rows, cols) = broadcast2(py, voltage, "voltage", n, c)?;
        check_levels("voltage", &data, 0.0, f64::INFINITY, "finite, >= 0 V")?;
        let level = Broadcast {
            data: &data,
            rows,
            cols,
        };
        shielded(py, || self.inner.channel_current(DriveKind::Voltage, level))?
            .map_err(|e| CoreError(e).into())
    }

    /// A readout of the core as a read-only array: `(n_systems, cols)`, or `(n_systems,)` for
    /// [`Cols::System`]; cast to `dtype` when given.
    fn readout<'py, T: numpy::Element>(
        &self,
        py: Python<'py>,
        cols: Cols,
        read: impl FnOnce(&Bank) -> Result<Vec<T>, SmaError>,
        dtype: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let topo = self.inner.topology();
        let n = self.inner.n_systems();
        let width = match cols {
            Cols::System => 1,
            Cols::Wires => topo.wires(),
            Cols::Sds => topo.sds(),
            Cols::Chains => topo.chains,
            Cols::Channels => topo.channels(),
        };
        let v = shielded(py, || read(&self.inner))?.map_err(CoreError)?;
        if v.len() != n * width {
            return Err(internal_error(
                py,
                format!("a readout has {} values, expected {n} x {width}", v.len()),
            ));
        }
        let array = v.into_pyarray(py);
        let array = match cols {
            Cols::System => array.into_any(),
            _ => array.reshape([n, width])?.into_any(),
        };
        let array = match dtype {
            Some(d) => array.call_method1("astype", (d,))?,
            None => array,
        };
        read_only(array)
    }
}

/// The columns of a readout.
#[derive(Clone, Copy)]
enum Cols {
    /// One value per system: a 1-D array.
    System,
    Wires,
    Sds,
    Chains,
    Channels,
}

/// A readout array marked read-only: it is a copy, so writing into it would change nothing in
/// the bank; numpy then says so instead.
fn read_only(array: Bound<'_, PyAny>) -> PyResult<Bound<'_, PyAny>> {
    let kwargs = PyDict::new(array.py());
    kwargs.set_item("write", false)?;
    array.call_method("setflags", (), Some(&kwargs))?;
    Ok(array)
}

pymethods_with_readouts! {
    readouts {
        /// Time of every system, s.
        time: System, |b| b.time();
        /// Temperature of every wire, C, shape (n_systems, wires_per_system).
        temperature: Wires, |b| b.wire_var(wv::T);
        /// Martensite fraction of every wire.
        martensite_fraction: Wires, |b| b.wire_var(wv::XI);
        /// Detwinned (stress-induced) martensite fraction of every wire (``liang_rogers``: the
        /// martensite fraction, its martensite is always the stretched one).
        detwinned_fraction: Wires, |b| b.detwinned_fraction();
        /// Twinned (temperature-induced) martensite fraction of every wire (0 for
        /// ``liang_rogers``).
        twinned_fraction: Wires, |b| b.twinned_fraction();
        /// Strain of every wire (eps_r = stretched martensite).
        strain: Wires, |b| b.wire_var(wv::EPS);
        /// Stress of every wire, Pa.
        stress: Wires, |b| b.wire_var(wv::SIG);
        /// Unrecoverable strain accumulated by every wire: its permanent elongation over the
        /// installed length ``L0``, under either law.
        plastic_strain: Wires, |b| b.plastic_strain();
        /// Electrical energy into every wire since the start, J.
        energy_electrical: Wires, |b| b.wire_var(wv::E_EL);
        /// Heat lost by every wire to the surroundings, J (with a sheath: through the cast's
        /// free surface).
        energy_lost: Wires, |b| b.wire_var(wv::E_LOSS);
        /// Latent heat absorbed by every wire (negative when released), J.
        energy_latent: Wires, |b| b.wire_var(wv::E_LAT);
        /// Heat held by every wire's silicone sheath since the start, J (0 without a sheath).
        sheath_stored_heat: Wires, |b| b.sheath_stored_heat();
        /// Sensible heat stored since the start, rho c V (T - T_init), J.
        stored_heat: Wires, |b| b.stored_heat();
        /// Electrical resistance of every wire, ohm.
        resistance: Wires, |b| b.resistance();
        /// Contraction of every wire, L0 (eps_r - eps), m.
        contraction: Wires, |b| b.wire_contraction();
        /// Whether every wire carries load.
        taut: Wires as "bool", |b| b.taut();
        /// Highest temperature of every wire at any step end since the start or ``reset_peaks()``, C.
        peak_temperature: Wires, |b| b.peak_temperature();
        /// Branch of every wire: 0 heating (M -> A), 1 cooling (A -> M).
        branch: Wires as "int8", |b| b.branch();
        /// Contraction of every SDS, m, shape (n_systems, sds_per_system).
        sds_contraction: Sds, |b| b.sds_contraction();
        /// Contraction of every chain, m, shape (n_systems, chains_per_system).
        displacement: Chains, |b| b.chain_contraction();
        /// Tension of every chain, N, shape (n_systems, chains_per_system).
        force: Chains, |b| b.chain_force();
        /// Joint angle of every system, rad (0 without a joint).
        angle: System, |b| b.joint().map(|j| j.0);
        /// Joint angular velocity, rad/s.
        angular_velocity: System, |b| b.joint().map(|j| j.1);
        /// Resistance of every channel (strands in series), ohm, shape (n_systems, channels).
        channel_resistance: Channels, |b| b.channel_resistance();
        /// Status code of every system: 0 ok, 1 step budget exhausted, 2 step below minimum,
        /// 3 non-finite, 4 a wire above its melting point, 5 a stress above 10 GPa (see
        /// ``status_names()``).
        status: System, |b| b.status();
        /// Time at which each failed system failed, s (NaN if it has not).
        fail_time: System, |b| b.fail_time();
        /// Accepted steps of every system in the last call.
        steps: System, |b| b.steps().map(|s| s.0);
        /// Rejected steps of every system in the last call (adaptive only).
        rejected_steps: System, |b| b.steps().map(|s| s.1);
    }
    #[new]
    #[pyo3(signature = (params=None, n_systems=Int::new(1), *, sds_per_chain=Int::new(1), channels_per_sds=Int::new(1), strands_per_channel=Int::new(1), load=None, silicone_stiffness=0.0, sampling_resistance=1.0, lead_resistance=0.0, overrides=None, load_scale=None, initial_temperature=None, sheath=None, constitutive="liang_rogers", initial_martensite="detwinned", pre_strain=None, install_stress=None, modulus_rule="linear", convection=None, emissivity=0.0))]
    #[pyo3(
        text_signature = "(params=None, n_systems=1, *, sds_per_chain=1, channels_per_sds=1, strands_per_channel=1, load=None, silicone_stiffness=0.0, sampling_resistance=1.0, lead_resistance=0.0, overrides=None, load_scale=None, initial_temperature=None, sheath=None, constitutive='liang_rogers', initial_martensite='detwinned', pre_strain=None, install_stress=None, modulus_rule='linear', convection=None, emissivity=0.0)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        params: Option<PyWireParams>,
        n_systems: Int,
        sds_per_chain: Int,
        channels_per_sds: Int,
        strands_per_channel: Int,
        load: Option<PyRef<'_, PyLoad>>,
        silicone_stiffness: f64,
        sampling_resistance: f64,
        lead_resistance: f64,
        overrides: Option<&Bound<'_, PyDict>>,
        load_scale: Option<&Bound<'_, PyAny>>,
        initial_temperature: Option<f64>,
        sheath: Option<PyRef<'_, crate::sheath::PySheath>>,
        constitutive: &str,
        initial_martensite: &str,
        pre_strain: Option<f64>,
        install_stress: Option<f64>,
        modulus_rule: &str,
        convection: Option<PyRef<'_, crate::convection::PyConvection>>,
        emissivity: f64,
    ) -> PyResult<Self> {
        let constitutive = crate::params::constitutive(
            constitutive,
            initial_martensite,
            pre_strain,
            install_stress,
            modulus_rule,
        )?;
        let count = |name: &str, v: &Int, hi: i128| -> PyResult<usize> {
            let v = v.within(name, 1, hi, &format!("an integer in 1..={hi}"))?;
            usize::try_from(v).map_err(|_| param_error(name, v, "an integer that fits in memory"))
        };
        let n_systems = count("n_systems", &n_systems, i128::from(u32::MAX) << 24)?;
        let PyLoad {
            inner: load,
            kind: load_kind,
        } = load.map(|l| l.clone()).unwrap_or_default();
        let topology = Topology::new(
            load.chains(),
            count("sds_per_chain", &sds_per_chain, sma_core::MAX_COUNT as i128)?,
            count(
                "channels_per_sds",
                &channels_per_sds,
                sma_core::MAX_COUNT as i128,
            )?,
            count(
                "strands_per_channel",
                &strands_per_channel,
                sma_core::MAX_COUNT as i128,
            )?,
        )
        .map_err(CoreError)?;
        // Refuse a bank too large before reading per-wire overrides for it.
        BankSpec::check_size(n_systems, &topology).map_err(CoreError)?;
        let n_wires = (n_systems as u128) * (topology.wires() as u128);
        let mut base = params.map(|p| p.inner).unwrap_or_default();
        let mut per_wire = Vec::new();
        if let Some(ov) = overrides {
            for (k, v) in ov.iter() {
                let name: String = k.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(format!(
                        "`overrides` keys must be wire parameter names (str), got {}",
                        k.repr().map(|r| r.to_string()).unwrap_or_default()
                    ))
                })?;
                let idx = field_index(&name).map_err(CoreError)?;
                let (vals, shape) = f64_array(py, &v, &format!("overrides[{name:?}]"))?;
                if shape.is_empty() {
                    if let Some(slot) = base.values.get_mut(idx) {
                        *slot = vals.first().copied().unwrap_or(f64::NAN);
                    }
                } else if vals.len() as u128 == n_wires
                    && (shape.len() == 1 || (shape.len() == 2 && shape.first() == Some(&n_systems)))
                {
                    per_wire.push((idx, vals));
                } else {
                    return Err(param_error(
                        &format!("overrides[{name:?}]"),
                        format!("shape {shape:?}"),
                        &format!(
                            "a scalar, ({n_wires},) or ({n_systems}, {})",
                            topology.wires()
                        ),
                    ));
                }
            }
        }
        let load_scale = match load_scale {
            None => vec![],
            Some(obj) => {
                let (v, shape) = f64_array(py, obj, "load_scale")?;
                match shape.as_slice() {
                    [] => vec![v.first().copied().unwrap_or(f64::NAN); n_systems],
                    [n] if *n == n_systems => v,
                    _ => {
                        return Err(param_error(
                            "load_scale",
                            format!("an array of shape {shape:?}"),
                            &format!("a scalar or one value per system, shape ({n_systems},)"),
                        ))
                    }
                }
            }
        };
        let spec = BankSpec {
            n_systems,
            topology,
            params: base,
            overrides: per_wire,
            load,
            load_scale,
            silicone_stiffness,
            circuit: Circuit {
                sampling_resistance,
                lead_resistance,
            },
            initial_temperature,
            cooling: crate::convection::cooling(
                convection.map(|c| c.inner),
                emissivity,
                sheath.as_deref(),
                base.get(sma_core::P::Length),
            ),
            sheath: match sheath {
                Some(s) => Some(s.for_diameter(base.get(sma_core::P::Diameter))?),
                None => None,
            },
            constitutive,
        };
        let inner = py
            .detach(|| guarded(|| Bank::new(spec)))
            .map_err(|m| internal_error(py, m))?
            .map_err(CoreError)?;
        Ok(PyWireBank {
            inner,
            load_kind,
            pools: Mutex::new(Pools::default()),
            #[cfg(feature = "test-hooks")]
            panic_in_next_advance: false,
        })
    }

    /// Advance every system by ``duration`` seconds.
    ///
    /// Drive: ``current`` (A) or ``voltage`` (V, through strands + sampling + lead resistance),
    /// scalar or broadcastable to ``(n_systems, channels_per_system)``; ``duty`` likewise.
    /// ``pwm="averaged"`` applies power x duty; ``pwm="resolved"`` switches each channel on for
    /// ``duty*pwm_period`` at the start of every period (periods start at the call's start).
    /// ``method="rk4"`` with steps of at most ``dt`` (shorter where a PWM edge, a wire's
    /// frontier or the thermal stability limit ``2/|d q/d T|`` comes first: a ``dt`` beyond it
    /// is sub-stepped) or ``"adaptive"`` (Dormand-Prince 5(4), per-system steps, ``rtol``,
    /// ``atol``). With ``strict=True`` a failed system raises ``SolverError``.
    /// ``max_steps``: most steps per system in this call; rk4 refuses up front a call that needs
    /// more (default 1e8), the adaptive solver stops there with status 1 (default 1e6) and
    /// refuses up front a call whose ``h_max`` needs more.
    ///
    /// ``temperature`` (C, scalar or broadcastable to ``(n_systems, wires_per_system)``)
    /// prescribes the wires' temperature at the end of the call, reached by a linear ramp from
    /// their temperature at its start (a chamber; the heat balance is bypassed, the kinetics,
    /// stresses, resistance and the electrical drive's power still run, and the heat the chamber
    /// supplies is booked as negative ``energy_lost``).
    #[pyo3(signature = (duration, *, current=None, voltage=None, duty=None, pwm="averaged", pwm_period=None, method="rk4", dt=1e-4, rtol=1e-6, atol=1e-6, max_steps=None, h_min=1e-12, h_max=None, strict=false, threads=None, temperature=None))]
    #[pyo3(
        text_signature = "(self, duration, *, current=None, voltage=None, duty=None, pwm='averaged', pwm_period=None, method='rk4', dt=1e-4, rtol=1e-6, atol=1e-6, max_steps=None, h_min=1e-12, h_max=None, strict=False, threads=None, temperature=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn advance(
        &mut self,
        py: Python<'_>,
        duration: f64,
        current: Option<&Bound<'_, PyAny>>,
        voltage: Option<&Bound<'_, PyAny>>,
        duty: Option<&Bound<'_, PyAny>>,
        pwm: &str,
        pwm_period: Option<f64>,
        method: &str,
        dt: f64,
        rtol: f64,
        atol: f64,
        max_steps: Option<Int>,
        h_min: f64,
        h_max: Option<f64>,
        strict: bool,
        threads: Option<Int>,
        temperature: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n_sys = self.inner.n_systems();
        let wires = self.inner.topology().wires();
        let held = match temperature {
            Some(o) => Some(broadcast_to(py, o, "temperature", n_sys, (wires, "wires"))?),
            None => None,
        };
        let held = held.as_ref().map(|(data, rows, cols)| Broadcast {
            data,
            rows: *rows,
            cols: *cols,
        });
        if let Some(t) = &held {
            self.inner
                .check_temperature(duration, t)
                .map_err(CoreError)?;
        }
        let n_ch = self.inner.topology().channels();
        let (kind, level_obj) = match (current, voltage) {
            (Some(_), Some(_)) => {
                return Err(param_error(
                    "current/voltage",
                    "both given",
                    "give either current= or voltage=, not both",
                ))
            }
            (Some(c), None) => (DriveKind::Current, Some(c)),
            (None, Some(v)) => (DriveKind::Voltage, Some(v)),
            (None, None) => (DriveKind::Current, None),
        };
        let name = if kind == DriveKind::Voltage {
            "voltage"
        } else {
            "current"
        };
        let (level, lr, lc) = match level_obj {
            Some(o) => broadcast2(py, o, name, n_sys, n_ch)?,
            None => (vec![0.0], 1, 1),
        };
        let (duty_v, dr, dc) = match duty {
            Some(o) => broadcast2(py, o, "duty", n_sys, n_ch)?,
            None => (vec![1.0], 1, 1),
        };
        let resolved_period = match pwm {
            "averaged" => match pwm_period {
                None => None,
                Some(p) => {
                    return Err(param_error(
                        "pwm_period",
                        p,
                        "None with pwm=\"averaged\" (a period only applies to pwm=\"resolved\")",
                    ))
                }
            },
            "resolved" => Some(pwm_period.ok_or_else(|| {
                param_error(
                    "pwm_period",
                    "None",
                    "a period in seconds when pwm=\"resolved\"",
                )
            })?),
            other => {
                return Err(param_error(
                    "pwm",
                    format!("{other:?}"),
                    "\"averaged\" or \"resolved\"",
                ))
            }
        };
        let step_limit = match max_steps {
            Some(n) => {
                let n = n.within("max_steps", 1, i128::from(u64::MAX), "an integer >= 1")?;
                Some(
                    u64::try_from(n)
                        .map_err(|_| param_error("max_steps", n, "an integer >= 1"))?,
                )
            }
            None => None,
        };
        let max_steps = step_limit.unwrap_or(ADAPTIVE_MAX_STEPS);
        let method = match method {
            "rk4" => Method::Rk4 { dt },
            "adaptive" => Method::Adaptive {
                rtol,
                atol,
                max_steps,
                h_min,
                h_max: h_max.unwrap_or(f64::INFINITY),
            },
            other => {
                return Err(param_error(
                    "method",
                    format!("{other:?}"),
                    "\"rk4\" or \"adaptive\"",
                ))
            }
        };
        let threads = match threads {
            Some(n) => {
                let n = n.within(
                    "threads",
                    1,
                    1024,
                    "an integer in 1..=1024, or None for all cores",
                )?;
                Some(
                    usize::try_from(n)
                        .map_err(|_| param_error("threads", n, "an integer in 1..=1024"))?,
                )
            }
            None => None,
        };
        // Always a pool of ours (never rayon's global one): it is rebuilt in a forked child.
        let pool = pool_for(&self.pools, threads)?;
        let drive = Drive {
            kind,
            level: Broadcast {
                data: &level,
                rows: lr,
                cols: lc,
            },
            duty: Broadcast {
                data: &duty_v,
                rows: dr,
                cols: dc,
            },
            resolved_period,
        };
        let mut options = CallOptions {
            keep_on_cancel: false,
            strict,
            max_steps: step_limit,
        };
        let steps = self
            .inner
            .check_call_with(duration, &drive, method, options)
            .map_err(CoreError)?;
        // The most work the call can take: a call that could run long is watched for Ctrl-C.
        let work = (n_sys * wires) as f64 * steps;
        // Only a watched (interruptible) call pays for the copy that survives Ctrl-C.
        let watch = work >= WATCHED_WORK;
        options.keep_on_cancel = watch;
        #[cfg(feature = "test-hooks")]
        let inject_fault = std::mem::take(&mut self.panic_in_next_advance);
        let bank = &mut self.inner;
        let cancel = AtomicBool::new(false);
        let mut run = |cancel: &AtomicBool| -> Result<(), SmaError> {
            let go = || {
                #[cfg(feature = "test-hooks")]
                if inject_fault {
                    crate::test_hooks::injected_worker_panic();
                }
                match &held {
                    Some(t) => bank.advance_prescribed(duration, &drive, t, method, options, cancel),
                    None => bank.advance_with(duration, &drive, method, options, cancel),
                }
            };
            pool.install(go)
        };
        let outcome = if !watch {
            py.detach(|| guarded(|| run(&cancel)))
        } else {
            watched(py, &cancel, run)?
        };
        match outcome {
            Err(message) => Err(internal_error(py, message)),
            Ok(Err(e)) => Err(CoreError(e).into()),
            Ok(Ok(())) => Ok(()),
        }
    }

    /// Test hook (feature `test-hooks`): the next ``advance`` panics inside a rayon worker
    /// before it integrates (the bank is left as it was); the panic must arrive as
    /// ``amm.errors.AmmError``.
    #[cfg(feature = "test-hooks")]
    fn _panic_in_next_advance_for_tests(&mut self) {
        self.panic_in_next_advance = true;
    }

    /// A deep copy (state, parameters, load); ``MemoryError`` if there is no room for it.
    fn copy(&self, py: Python<'_>) -> PyResult<Self> {
        let inner = shielded(py, || self.inner.try_clone())?.map_err(CoreError)?;
        Ok(PyWireBank {
            inner,
            load_kind: self.load_kind,
            pools: Mutex::new(Pools::default()),
            #[cfg(feature = "test-hooks")]
            panic_in_next_advance: false,
        })
    }

    /// Shell temperatures of every wire's silicone sheath, C, shape (n_systems,
    /// wires_per_system, shells), from the wire outwards (no shells without a sheath).
    #[getter]
    fn sheath_temperature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::sheath::sheath_temperature(py, &self.inner)
    }

    /// The convection law of the surface in air (None: the wires' ``h0 + h2 T^2``, or the
    /// sheath's ``outer_h``); a horizontal preset sheet shows the length it was given.
    #[getter]
    fn convection(&self) -> Option<crate::convection::PyConvection> {
        self.inner
            .cooling()
            .convection
            .map(|inner| crate::convection::PyConvection { inner })
    }
    /// Emissivity of the surface in air (0: no radiation).
    #[getter]
    fn emissivity(&self) -> f64 {
        self.inner.cooling().emissivity
    }

    /// The wires' constitutive law: ``"liang_rogers"`` or ``"brinson"``.
    #[getter]
    fn constitutive(&self) -> &'static str {
        match self.inner.constitutive() {
            sma_core::Constitutive::LiangRogers => "liang_rogers",
            sma_core::Constitutive::Brinson(_) => "brinson",
        }
    }

    /// Number of systems.
    #[getter]
    fn n_systems(&self) -> usize {
        self.inner.n_systems()
    }
    /// Wires per system.
    #[getter]
    fn wires_per_system(&self) -> usize {
        self.inner.topology().wires()
    }
    /// Channels per system.
    #[getter]
    fn channels_per_system(&self) -> usize {
        self.inner.topology().channels()
    }
    /// SDSs per system.
    #[getter]
    fn sds_per_system(&self) -> usize {
        self.inner.topology().sds()
    }
    /// Chains per system (2 on a joint).
    #[getter]
    fn chains_per_system(&self) -> usize {
        self.inner.topology().chains
    }
    /// (chains, sds_per_chain, channels_per_sds, strands_per_channel).
    #[getter]
    fn topology(&self) -> (usize, usize, usize, usize) {
        let t = self.inner.topology();
        (
            t.chains,
            t.sds_per_chain,
            t.channels_per_sds,
            t.strands_per_channel,
        )
    }
    /// Total number of wires.
    #[getter]
    fn n_wires(&self) -> usize {
        self.inner.n_systems() * self.inner.topology().wires()
    }
    /// Sampling resistor of every channel, ohm.
    #[getter]
    fn sampling_resistance(&self) -> f64 {
        self.inner.circuit().sampling_resistance
    }
    /// Lead resistance of every channel, ohm.
    #[getter]
    fn lead_resistance(&self) -> f64 {
        self.inner.circuit().lead_resistance
    }
    /// The load law.
    #[getter]
    fn load(&self) -> PyLoad {
        PyLoad {
            inner: self.inner.load().clone(),
            kind: self.load_kind,
        }
    }
    /// Restart the peak temperatures from the current temperatures.
    fn reset_peaks(&mut self) {
        self.inner.reset_peaks()
    }
    /// Current of every channel with its switch closed at supply ``voltage`` (V), A.
    fn channel_current<'py>(
        &self,
        py: Python<'py>,
        voltage: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let currents = self.currents_at(py, voltage)?;
        self.readout(py, Cols::Channels, |_| Ok(currents), None)
    }
    /// Voltage across every channel's sampling resistor with its switch closed at ``voltage``, V.
    fn sampling_voltage<'py>(
        &self,
        py: Python<'py>,
        voltage: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner.circuit().sampling_resistance;
        let mut volts = self.currents_at(py, voltage)?;
        volts.iter_mut().for_each(|i| *i *= r);
        self.readout(py, Cols::Channels, |_| Ok(volts), None)
    }
    /// Bytes held by the bank's arrays.
    #[getter]
    fn memory_bytes(&self) -> usize {
        self.inner.memory_bytes()
    }
    /// Names of the status codes.
    #[staticmethod]
    fn status_names() -> Vec<&'static str> {
        [
            Status::Ok,
            Status::StepBudget,
            Status::StepTooSmall,
            Status::NonFinite,
            Status::OutOfRange,
            Status::Overstressed,
        ]
        .iter()
        .map(|s| s.name())
        .collect()
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let t = self.inner.topology();
        let load = Bound::new(py, self.load())?.repr()?;
        Ok(format!(
            "WireBank(n_systems={}, chains={}, sds_per_chain={}, channels_per_sds={}, strands_per_channel={}, load={load})",
            self.inner.n_systems(), t.chains, t.sds_per_chain, t.channels_per_sds, t.strands_per_channel
        ))
    }
}

/// Names of every wire parameter, in index order.
#[pyfunction]
pub fn parameter_names() -> Vec<&'static str> {
    FIELDS.iter().map(|f| f.name).collect()
}
