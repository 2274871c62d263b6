//! The memory a brinson bank holds: its laws and phase states are counted, in the built bank
//! and in the estimate that refuses a bank too large before anything is allocated.

mod common;
use common::*;
use sma_core::physics::brinson::{BrinsonLaw, BrinsonState};
use sma_core::*;

#[test]
fn brinson_arrays_are_counted() {
    let mut s = spec(3, 4, Load::Constant { force: 1.0 });
    let lr = Bank::new(s.clone()).unwrap();
    let lr_estimate = s.estimated_bank_bytes();
    s.constitutive = Constitutive::Brinson(BrinsonSetup::default());
    let estimate = s.estimated_bank_bytes();
    let br = Bank::new(s).unwrap();
    // Per wire: the law and its stress-free length, the phase state with its branch memory.
    let per_wire = std::mem::size_of::<BrinsonLaw>() + 8 + std::mem::size_of::<BrinsonState>();
    assert_eq!(br.memory_bytes() - lr.memory_bytes(), 12 * per_wire);
    assert_eq!((estimate - lr_estimate) as usize, 12 * per_wire);
    assert!(per_wire > 200, "{per_wire}");
}
