//! The number type the right-hand side is written over: `f64` for one system, or [`L4`], four
//! systems advancing in lock-step, one per lane. The equations of [`crate::system`] are written
//! once, generic over [`Real`]; a lane computes exactly what `f64` computes (the same IEEE
//! operations in the same order, selects in place of branches), so a system gives the same bits
//! in a lane as on its own.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub};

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
    /// Number of lanes.
    const LANES: usize;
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
    /// `if m { a } else { b }` per lane, of masks.
    fn select_mask(m: Self::Mask, a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `f64::max` per lane.
    fn max(self, o: Self) -> Self;
    /// `f64::min` per lane.
    fn min(self, o: Self) -> Self;
    /// `if m { a } else { b }` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// [`Real::select`] of values worth computing only when needed: one of them for `f64`
    /// (a branch), both for lanes.
    #[inline(always)]
    fn choose(m: Self::Mask, a: impl FnOnce() -> Self, b: impl FnOnce() -> Self) -> Self {
        Self::select(m, a(), b())
    }
    /// [`Real::choose`] of two values at once.
    #[inline(always)]
    fn choose2(
        m: Self::Mask,
        a: impl FnOnce() -> (Self, Self),
        b: impl FnOnce() -> (Self, Self),
    ) -> (Self, Self) {
        let (a, b) = (a(), b());
        (Self::select(m, a.0, b.0), Self::select(m, a.1, b.1))
    }
    /// [`Real::choose`] of three values at once.
    #[inline(always)]
    fn choose3(
        m: Self::Mask,
        a: impl FnOnce() -> (Self, Self, Self),
        b: impl FnOnce() -> (Self, Self, Self),
    ) -> (Self, Self, Self) {
        let (a, b) = (a(), b());
        (
            Self::select(m, a.0, b.0),
            Self::select(m, a.1, b.1),
            Self::select(m, a.2, b.2),
        )
    }
}

impl Real for f64 {
    type Mask = bool;
    const LANES: usize = 1;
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

/// Lanes of [`L4`].
pub const LANES: usize = 4;

/// Four values, one per system of a lane group.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct L4(pub [f64; LANES]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for L4 {
            type Output = L4;
            #[inline(always)]
            fn $f(self, o: L4) -> L4 {
                let (a, b) = (self.0, o.0);
                L4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for L4 {
    type Output = L4;
    #[inline(always)]
    fn neg(self) -> L4 {
        L4(self.0.map(|v| -v))
    }
}
impl AddAssign for L4 {
    #[inline(always)]
    fn add_assign(&mut self, o: L4) {
        *self = *self + o;
    }
}
impl MulAssign for L4 {
    #[inline(always)]
    fn mul_assign(&mut self, o: L4) {
        *self = *self * o;
    }
}

impl Real for L4 {
    type Mask = [bool; LANES];
    const LANES: usize = LANES;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        L4([v; LANES])
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.0[l]
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        L4(std::array::from_fn(f))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        std::array::from_fn(|l| self.0[l] > o.0[l])
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        std::array::from_fn(|l| self.0[l] >= o.0[l])
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        std::array::from_fn(|l| self.0[l] < o.0[l])
    }
    #[inline(always)]
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        std::array::from_fn(|l| a[l] & b[l])
    }
    #[inline(always)]
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask {
        std::array::from_fn(|l| a[l] | b[l])
    }
    #[inline(always)]
    fn not(a: Self::Mask) -> Self::Mask {
        a.map(|v| !v)
    }
    #[inline(always)]
    fn mask(b: bool) -> Self::Mask {
        [b; LANES]
    }
    #[inline(always)]
    fn any(m: Self::Mask) -> bool {
        m.iter().any(|&v| v)
    }
    #[inline(always)]
    fn select_mask(m: Self::Mask, a: Self::Mask, b: Self::Mask) -> Self::Mask {
        std::array::from_fn(|l| if m[l] { a[l] } else { b[l] })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        L4(std::array::from_fn(|l| f64::max(self.0[l], o.0[l])))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        L4(std::array::from_fn(|l| f64::min(self.0[l], o.0[l])))
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        L4(std::array::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] }))
    }
}
