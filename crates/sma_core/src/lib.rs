//! # sma_core
//!
//! Ensembles of shape-memory-alloy (NiTi) wires: Liang-Rogers phase kinetics with branch anchors
//! (minor loops without jumps), stress-shifted transformation bands, the heat balance with
//! Joule heating, convection `h(T) = h0 + h2 T^2` and latent heat, the phase- and
//! strain-dependent electrical resistance used for self-sensing, slack wires, a bearing-capacity
//! limit with unrecoverable strain, and per-wire energy counters.
//!
//! Units are SI (m, s, N, Pa, A, V, ohm, J) with temperatures in degrees Celsius. Strain is
//! measured so that `eps = eps_r` is the stretched, fully martensitic wire of length `L0`; a
//! wire's contraction is `L0 (eps_r - eps)`. Tensions are positive.
//!
//! Wires are arranged in independent *systems* ([`topology::Topology`]): chains of SDSs in
//! series (shared tension), each SDS a set of channels in parallel (shared contraction), each
//! channel a set of strands in series (shared current). [`bank::Bank`] holds many systems and
//! advances them in parallel with [`integrate::Method::Rk4`] or the adaptive
//! [`integrate::Method::Adaptive`]. The equations are in the crate's `system` module and in the
//! project's model page (docs/model.md).
//!
//! # Example
//!
//! Eight wires of the paper's Table A1 in parallel against a 500 N/m bias spring, heated at
//! 1.2 A each for 0.15 s: they transform fully and pull the spring in by the whole stroke
//! `eps_r L0` (4 mm) less their elastic stretch under its 2 N.
//!
//! ```
//! use sma_core::{Bank, BankSpec, Broadcast, Circuit, Constitutive, Drive, DriveKind, Load, Method};
//! use sma_core::{Topology, WireParams};
//! use std::sync::atomic::AtomicBool;
//!
//! let mut bank = Bank::new(BankSpec {
//!     n_systems: 1,
//!     topology: Topology::new(1, 1, 8, 1)?,
//!     params: WireParams::table_a1(),
//!     overrides: vec![],
//!     load: Load::Spring { stiffness: 500.0, preload: 0.0 },
//!     load_scale: vec![],
//!     silicone_stiffness: 0.0,
//!     circuit: Circuit { sampling_resistance: 1.0, lead_resistance: 0.0 },
//!     initial_temperature: None,
//!     sheath: None,
//!     constitutive: Constitutive::LiangRogers,
//!     cooling: Default::default(),
//! })?;
//! let (current, duty) = ([1.2], [1.0]);
//! let drive = Drive {
//!     kind: DriveKind::Current,
//!     level: Broadcast { data: &current, rows: 1, cols: 1 },
//!     duty: Broadcast { data: &duty, rows: 1, cols: 1 },
//!     resolved_period: None,
//! };
//! bank.advance(0.15, &drive, Method::Rk4 { dt: 1e-4 }, &AtomicBool::new(false))?;
//! let austenite = bank.wire_var(sma_core::topology::wv::XI)?;
//! assert!(austenite.iter().all(|&xi| xi < 1e-6)); // fully austenite
//! let stroke = bank.chain_contraction()?[0];
//! let tension = bank.chain_force()?[0];
//! assert!((tension - 500.0 * stroke).abs() < 1e-9); // on the spring's law
//! assert!(stroke > 3.9e-3 && stroke < 4.0e-3);
//! # Ok::<(), sma_core::SmaError>(())
//! ```

pub mod bank;
pub mod dispatch;
pub mod error;
pub mod integrate;
pub mod load;
pub(crate) mod num;
pub mod params;
pub mod physics;
pub(crate) mod system;
pub mod topology;

pub use bank::{Bank, BankSpec, BrinsonSetup, Broadcast, CallOptions, Constitutive, Drive};
pub use error::{Result, SmaError};
pub use integrate::{Method, Status};
pub use load::{Joint, Load};
pub use params::{WireParams, FIELDS, P};
pub use system::{Circuit, DriveKind};
pub use topology::{Topology, MAX_COUNT};
