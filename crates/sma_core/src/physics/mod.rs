//! Actuator physics of the second edition (docs/physics.md): the total-form Brinson law with
//! two martensites ([`brinson`]), radial conduction in the silicone cast around each wire
//! ([`sheath`]) and convection correlations ([`convection`]).
//!
//! Self-contained kernels with their own tests; the right-hand side and the integrators plug
//! them in (docs/physics.md, "Integration").

pub mod brinson;
pub mod convection;
pub mod sheath;

pub use brinson::{
    BrinsonLaw, BrinsonParams, BrinsonState, InitialMartensite, Installed, Mechanism, ModulusRule,
    Phases, StrainResponse, StressEquation,
};
pub use convection::{Air, AirCooling, Convection, Orientation, PlateOrientation, Surface};
pub use sheath::{Sheath, SheathCell, SheathStepHeat};
