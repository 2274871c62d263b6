//! The number type the right-hand side is written over: `f64` for one system, or a lane type
//! ([`LaneVec`]), `N` systems advancing in lock-step, one per lane. The equations of
//! [`crate::system`] are written once, generic over [`Real`]; a lane computes exactly what `f64`
//! computes (the same IEEE operations in the same order, selects in place of branches), so a
//! system gives the same bits in a lane as on its own.
//!
//! The lane types: on x86-64 `x86::F64x2x2` (SSE2), `x86::F64x4` (AVX2) and `x86::F64x8`
//! (AVX-512), vector registers through `std::arch` intrinsics, for the kernels of
//! [`crate::dispatch`] that run them; on other architectures [`Lanes`], a plain array operated on
//! element by element that the compiler vectorises for whatever the function it is inlined into
//! is compiled for (on x86-64 the tests compare the vector types with it).
//! Every operation is `#[inline(always)]`, so it is compiled inside each dispatched kernel.
//! Nothing contracts `a * b + c` into a fused multiply-add (Rust never does so on its own, and no
//! lane type asks for it), so every instruction set gives the same bits.

#![allow(clippy::needless_range_loop)] // lane loops index several arrays at once, in step

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub};

#[cfg(target_arch = "x86_64")]
pub(crate) mod x86;

/// A real number, or a vector of them operated on lane by lane.
pub trait Real:
    Copy
    + Default
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + MulAssign
{
    /// Truth value per lane.
    type Mask: Copy;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Lane `l`.
    fn lane(self, l: usize) -> f64;
    /// Lane by lane from a function of the lane index.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// `self > o` per lane.
    fn gt(self, o: Self) -> Self::Mask;
    /// `self >= o` per lane.
    fn ge(self, o: Self) -> Self::Mask;
    /// `self < o` per lane.
    fn lt(self, o: Self) -> Self::Mask;
    /// Logical and.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Logical or.
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Logical not.
    fn not(a: Self::Mask) -> Self::Mask;
    /// The mask of a scalar truth value.
    fn mask(b: bool) -> Self::Mask;
    /// Whether any lane is true.
    fn any(m: Self::Mask) -> bool;
    /// Whether every lane is true.
    fn all(m: Self::Mask) -> bool;
    /// `if m { a } else { b }` per lane, of masks.
    fn select_mask(m: Self::Mask, a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `f64::max` per lane.
    fn max(self, o: Self) -> Self;
    /// `f64::min` per lane.
    fn min(self, o: Self) -> Self;
    /// `if m { a } else { b }` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `if self > lo { self } else { lo }` per lane: [`Real::max`] but for which of two zeros
    /// it returns (`lo`), and `lo` where `lo` is NaN. One instruction (`maxpd`) where
    /// [`Real::max`] takes three.
    fn at_least(self, lo: Self) -> Self;
    /// `if self < hi { self } else { hi }` per lane, as [`Real::at_least`].
    fn at_most(self, hi: Self) -> Self;
    /// [`Real::select`] of values worth computing only when needed: one of them for `f64`
    /// (a branch); for lanes, only the side every lane takes when they agree (the usual case:
    /// all heating, all taut, none transforming), both otherwise.
    #[inline(always)]
    fn choose(m: Self::Mask, a: impl FnOnce() -> Self, b: impl FnOnce() -> Self) -> Self {
        if !Self::any(m) {
            b()
        } else if Self::all(m) {
            a()
        } else {
            Self::select(m, a(), b())
        }
    }
    /// [`Real::choose`] of two values at once.
    #[inline(always)]
    fn choose2(
        m: Self::Mask,
        a: impl FnOnce() -> (Self, Self),
        b: impl FnOnce() -> (Self, Self),
    ) -> (Self, Self) {
        if !Self::any(m) {
            b()
        } else if Self::all(m) {
            a()
        } else {
            let (a, b) = (a(), b());
            (Self::select(m, a.0, b.0), Self::select(m, a.1, b.1))
        }
    }
    /// [`Real::choose`] of three values at once.
    #[inline(always)]
    fn choose3(
        m: Self::Mask,
        a: impl FnOnce() -> (Self, Self, Self),
        b: impl FnOnce() -> (Self, Self, Self),
    ) -> (Self, Self, Self) {
        if !Self::any(m) {
            b()
        } else if Self::all(m) {
            a()
        } else {
            let (a, b) = (a(), b());
            (
                Self::select(m, a.0, b.0),
                Self::select(m, a.1, b.1),
                Self::select(m, a.2, b.2),
            )
        }
    }
}

/// `Default` for a struct of lane values, every field its default, `#[inline(always)]`: a derived
/// `Default` is only `#[inline]`, and left out of line it would build vector registers outside
/// the dispatched kernels' target-feature functions (`tests/test_simd_levels.py` checks the
/// extension for that).
macro_rules! lane_default {
    ($t:ident { $($f:ident),* $(,)? }) => {
        impl<R: Default> Default for $t<R> {
            #[inline(always)]
            fn default() -> Self {
                $t { $($f: Default::default()),* }
            }
        }
    };
}
pub(crate) use lane_default;

/// The values of `N` systems of a lane group, one per lane: what the lane kernel needs beyond
/// [`Real`] to move systems in and out of lanes.
pub trait LaneVec<const N: usize>: Real {
    /// Set lane `l`.
    fn set(&mut self, l: usize, v: f64);
    /// Which lanes are finite.
    fn finite(self) -> Self::Mask;
    /// Lane `l` of a mask.
    fn mask_lane(m: Self::Mask, l: usize) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a || b
    }
    #[inline(always)]
    fn not(a: bool) -> bool {
        !a
    }
    #[inline(always)]
    fn mask(b: bool) -> bool {
        b
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn select_mask(m: bool, a: bool, b: bool) -> bool {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn at_least(self, lo: Self) -> Self {
        if self > lo {
            self
        } else {
            lo
        }
    }
    #[inline(always)]
    fn at_most(self, hi: Self) -> Self {
        if self < hi {
            self
        } else {
            hi
        }
    }
    #[inline(always)]
    fn choose(m: bool, a: impl FnOnce() -> Self, b: impl FnOnce() -> Self) -> Self {
        if m {
            a()
        } else {
            b()
        }
    }
    #[inline(always)]
    fn choose2(
        m: bool,
        a: impl FnOnce() -> (Self, Self),
        b: impl FnOnce() -> (Self, Self),
    ) -> (Self, Self) {
        if m {
            a()
        } else {
            b()
        }
    }
    #[inline(always)]
    fn choose3(
        m: bool,
        a: impl FnOnce() -> (Self, Self, Self),
        b: impl FnOnce() -> (Self, Self, Self),
    ) -> (Self, Self, Self) {
        if m {
            a()
        } else {
            b()
        }
    }
}

/// `N` values, one per system of a lane group.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))] // x86-64 kernels use num::x86's types
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes<const N: usize>(pub [f64; N]);

impl<const N: usize> Default for Lanes<N> {
    #[inline(always)]
    fn default() -> Self {
        Lanes([0.0; N])
    }
}

impl<const N: usize> LaneVec<N> for Lanes<N> {
    #[inline(always)]
    fn set(&mut self, l: usize, v: f64) {
        self.0[l] = v;
    }
    #[inline(always)]
    fn finite(self) -> Mask<N> {
        let mut m = [0u64; N];
        for l in 0..N {
            m[l] = if self.0[l].is_finite() { !0 } else { 0 };
        }
        Mask(m)
    }
    #[inline(always)]
    fn mask_lane(m: Mask<N>, l: usize) -> bool {
        m.0[l] != 0
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Lanes<N> {
            type Output = Lanes<N>;
            #[inline(always)]
            fn $f(self, o: Lanes<N>) -> Lanes<N> {
                let mut r = [0.0; N];
                for l in 0..N {
                    r[l] = self.0[l] $op o.0[l];
                }
                Lanes(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Lanes<N>;
    #[inline(always)]
    fn neg(self) -> Lanes<N> {
        let mut r = [0.0; N];
        for l in 0..N {
            r[l] = -self.0[l];
        }
        Lanes(r)
    }
}
impl<const N: usize> AddAssign for Lanes<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: Lanes<N>) {
        *self = *self + o;
    }
}
impl<const N: usize> MulAssign for Lanes<N> {
    #[inline(always)]
    fn mul_assign(&mut self, o: Lanes<N>) {
        *self = *self * o;
    }
}

/// Truth values of [`Lanes`]: all-ones or all-zeros per lane, as vector compares give.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mask<const N: usize>(pub [u64; N]);

impl<const N: usize> Mask<N> {
    #[inline(always)]
    fn zip(a: Self, b: Self, f: impl Fn(u64, u64) -> u64) -> Self {
        let mut r = [0u64; N];
        for l in 0..N {
            r[l] = f(a.0[l], b.0[l]);
        }
        Mask(r)
    }
}

#[inline(always)]
fn cmp<const N: usize>(a: Lanes<N>, b: Lanes<N>, f: impl Fn(f64, f64) -> bool) -> Mask<N> {
    let mut m = [0u64; N];
    for l in 0..N {
        m[l] = if f(a.0[l], b.0[l]) { !0 } else { 0 };
    }
    Mask(m)
}

#[inline(always)]
fn blend<const N: usize>(m: Mask<N>, a: Lanes<N>, b: Lanes<N>) -> Lanes<N> {
    let mut r = [0.0; N];
    for l in 0..N {
        r[l] = if m.0[l] != 0 { a.0[l] } else { b.0[l] };
    }
    Lanes(r)
}

impl<const N: usize> Real for Lanes<N> {
    type Mask = Mask<N>;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; N])
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.0[l]
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mask<N> {
        cmp(self, o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Mask<N> {
        cmp(self, o, |a, b| a >= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mask<N> {
        cmp(self, o, |a, b| a < b)
    }
    #[inline(always)]
    fn and(a: Mask<N>, b: Mask<N>) -> Mask<N> {
        Mask::zip(a, b, |x, y| x & y)
    }
    #[inline(always)]
    fn or(a: Mask<N>, b: Mask<N>) -> Mask<N> {
        Mask::zip(a, b, |x, y| x | y)
    }
    #[inline(always)]
    fn not(a: Mask<N>) -> Mask<N> {
        Mask::zip(a, a, |x, _| !x)
    }
    #[inline(always)]
    fn mask(b: bool) -> Mask<N> {
        Mask([if b { !0 } else { 0 }; N])
    }
    #[inline(always)]
    fn any(m: Mask<N>) -> bool {
        m.0.iter().fold(0, |acc, &x| acc | x) != 0
    }
    #[inline(always)]
    fn all(m: Mask<N>) -> bool {
        m.0.iter().fold(!0, |acc, &x| acc & x) != 0
    }
    #[inline(always)]
    fn select_mask(m: Mask<N>, a: Mask<N>, b: Mask<N>) -> Mask<N> {
        let mut r = [0u64; N];
        for l in 0..N {
            r[l] = if m.0[l] != 0 { a.0[l] } else { b.0[l] };
        }
        Mask(r)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let mut r = [0.0; N];
        for l in 0..N {
            r[l] = f64::max(self.0[l], o.0[l]);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        let mut r = [0.0; N];
        for l in 0..N {
            r[l] = f64::min(self.0[l], o.0[l]);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn select(m: Mask<N>, a: Self, b: Self) -> Self {
        blend(m, a, b)
    }
    #[inline(always)]
    fn at_least(self, lo: Self) -> Self {
        let mut r = [0.0; N];
        for l in 0..N {
            r[l] = if self.0[l] > lo.0[l] {
                self.0[l]
            } else {
                lo.0[l]
            };
        }
        Lanes(r)
    }
    #[inline(always)]
    fn at_most(self, hi: Self) -> Self {
        let mut r = [0.0; N];
        for l in 0..N {
            r[l] = if self.0[l] < hi.0[l] {
                self.0[l]
            } else {
                hi.0[l]
            };
        }
        Lanes(r)
    }
}
