//! Lane types on the vector registers of x86-64, written with `std::arch` intrinsics so that the
//! compiler sees vector values from the start: [`F64x2x2`] (SSE2, the baseline of x86-64: two xmm
//! registers per value), [`F64x4`] (AVX2, one ymm register) and [`F64x8`] (AVX-512, one zmm
//! register, truth values in a k-register). Over the plain arrays of
//! [`super::Lanes`], LLVM's loop vectoriser vectorised the loops over wires and state values
//! instead of the lanes, with a gather (or scatter) per lane and value at AVX-512, which made
//! the eight-lane kernel slower than the four-lane one.
//!
//! Every operation is the IEEE operation `f64` does, lane by lane: `+ - * /` correctly rounded,
//! comparisons ordered (false on NaN), no fused multiply-add, and `max`/`min` as LLVM lowers
//! `f64::max`/`f64::min` on x86-64 (the other operand where one is NaN). The one freedom left:
//! of two zeros of opposite sign, `f64::max` may return either (IEEE and Rust leave it open,
//! and LLVM picks by what it can prove about the operands); the lanes return `self`. No state
//! value depends on the sign of such a zero (the levels' digests agree, `tests/test_simd_levels.py`).
//!
//! SAFETY (of every `unsafe` block below): the intrinsics need AVX2 ([`F64x4`]) or AVX-512
//! F/DQ ([`F64x8`]); those of [`F64x2x2`] need only SSE2, which every x86-64 CPU has. These types are crate-private and the only kernels built over them are the
//! arms of `crate::dispatch::run`, which take them only after `SimdLevel::supported` confirmed
//! the features on this CPU (`std::arch::is_x86_feature_detected!`), and this module's tests,
//! which check the same first. The transmutes reinterpret a vector as the array of its lanes
//! (same size, every bit pattern valid).

#![allow(unsafe_code)]

use super::{LaneVec, Real};
use std::arch::x86_64::*;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub};

/// Four lanes in two xmm registers (SSE2 kernel, the baseline of x86-64): lanes 0-1 and 2-3.
#[derive(Clone, Copy)]
pub struct F64x2x2([__m128d; 2]);

/// Truth values of [`F64x2x2`]: all-ones or all-zeros per lane, as `cmppd` gives them.
#[derive(Clone, Copy)]
pub struct M64x2x2([__m128d; 2]);

/// Four lanes in one ymm register (AVX2 kernel).
#[derive(Clone, Copy)]
pub struct F64x4(__m256d);

/// Truth values of [`F64x4`]: all-ones or all-zeros per lane, as `vcmppd` gives them.
#[derive(Clone, Copy)]
pub struct M64x4(__m256d);

/// Eight lanes in one zmm register (AVX-512 kernel).
#[derive(Clone, Copy)]
pub struct F64x8(__m512d);

/// Truth values of [`F64x8`]: one bit per lane, as `vcmppd` into a k-register gives them.
#[derive(Clone, Copy)]
pub struct M8(__mmask8);

impl F64x2x2 {
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        unsafe { std::mem::transmute::<[__m128d; 2], [f64; 4]>(self.0) }
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        F64x2x2(unsafe { std::mem::transmute::<[f64; 4], [__m128d; 2]>(a) })
    }
    /// Both halves through `f`.
    #[inline(always)]
    fn map2(a: Self, b: Self, f: impl Fn(__m128d, __m128d) -> __m128d) -> Self {
        F64x2x2([f(a.0[0], b.0[0]), f(a.0[1], b.0[1])])
    }
}

impl M64x2x2 {
    #[inline(always)]
    fn map2(a: Self, b: Self, f: impl Fn(__m128d, __m128d) -> __m128d) -> Self {
        M64x2x2([f(a.0[0], b.0[0]), f(a.0[1], b.0[1])])
    }
    /// One bit per lane, lane 0 lowest.
    #[inline(always)]
    fn bits(self) -> i32 {
        unsafe { _mm_movemask_pd(self.0[0]) | (_mm_movemask_pd(self.0[1]) << 2) }
    }
}

/// `if m { a } else { b }` per lane (SSE2 has no blend: and, and-not, or).
#[inline(always)]
fn blend2(m: __m128d, a: __m128d, b: __m128d) -> __m128d {
    unsafe { _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b)) }
}

impl F64x4 {
    // Reinterpretations, not intrinsics: `Debug` calls `to_array` outside the kernels too.
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        unsafe { std::mem::transmute::<__m256d, [f64; 4]>(self.0) }
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        F64x4(unsafe { std::mem::transmute::<[f64; 4], __m256d>(a) })
    }
}

impl F64x8 {
    // Reinterpretations, not intrinsics: `Debug` calls `to_array` outside the kernels too.
    #[inline(always)]
    fn to_array(self) -> [f64; 8] {
        unsafe { std::mem::transmute::<__m512d, [f64; 8]>(self.0) }
    }
    #[inline(always)]
    fn from_array(a: [f64; 8]) -> Self {
        F64x8(unsafe { std::mem::transmute::<[f64; 8], __m512d>(a) })
    }
}

impl Default for F64x2x2 {
    #[inline(always)]
    fn default() -> Self {
        F64x2x2([unsafe { _mm_setzero_pd() }; 2])
    }
}

impl Default for F64x4 {
    #[inline(always)]
    fn default() -> Self {
        F64x4(unsafe { _mm256_setzero_pd() })
    }
}

impl Default for F64x8 {
    #[inline(always)]
    fn default() -> Self {
        F64x8(unsafe { _mm512_setzero_pd() })
    }
}

impl std::fmt::Debug for F64x2x2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("F64x2x2").field(&self.to_array()).finish()
    }
}

impl std::fmt::Debug for F64x4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("F64x4").field(&self.to_array()).finish()
    }
}

impl std::fmt::Debug for F64x8 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("F64x8").field(&self.to_array()).finish()
    }
}

macro_rules! vector_ops {
    ($t:ident, $add:ident, $sub:ident, $mul:ident, $div:ident) => {
        impl Add for $t {
            type Output = $t;
            #[inline(always)]
            fn add(self, o: $t) -> $t {
                $t(unsafe { $add(self.0, o.0) })
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline(always)]
            fn sub(self, o: $t) -> $t {
                $t(unsafe { $sub(self.0, o.0) })
            }
        }
        impl Mul for $t {
            type Output = $t;
            #[inline(always)]
            fn mul(self, o: $t) -> $t {
                $t(unsafe { $mul(self.0, o.0) })
            }
        }
        impl Div for $t {
            type Output = $t;
            #[inline(always)]
            fn div(self, o: $t) -> $t {
                $t(unsafe { $div(self.0, o.0) })
            }
        }
        impl AddAssign for $t {
            #[inline(always)]
            fn add_assign(&mut self, o: $t) {
                *self = *self + o;
            }
        }
        impl MulAssign for $t {
            #[inline(always)]
            fn mul_assign(&mut self, o: $t) {
                *self = *self * o;
            }
        }
    };
}
macro_rules! halves_ops {
    ($($tr:ident, $f:ident, $op:ident;)*) => {
        $(
            impl $tr for F64x2x2 {
                type Output = F64x2x2;
                #[inline(always)]
                fn $f(self, o: F64x2x2) -> F64x2x2 {
                    F64x2x2::map2(self, o, |a, b| unsafe { $op(a, b) })
                }
            }
        )*
    };
}
halves_ops!(Add, add, _mm_add_pd; Sub, sub, _mm_sub_pd; Mul, mul, _mm_mul_pd; Div, div, _mm_div_pd;);
impl AddAssign for F64x2x2 {
    #[inline(always)]
    fn add_assign(&mut self, o: F64x2x2) {
        *self = *self + o;
    }
}
impl MulAssign for F64x2x2 {
    #[inline(always)]
    fn mul_assign(&mut self, o: F64x2x2) {
        *self = *self * o;
    }
}
vector_ops!(
    F64x4,
    _mm256_add_pd,
    _mm256_sub_pd,
    _mm256_mul_pd,
    _mm256_div_pd
);
vector_ops!(
    F64x8,
    _mm512_add_pd,
    _mm512_sub_pd,
    _mm512_mul_pd,
    _mm512_div_pd
);

impl Neg for F64x2x2 {
    type Output = F64x2x2;
    #[inline(always)]
    fn neg(self) -> F64x2x2 {
        let sign = unsafe { _mm_set1_pd(-0.0) };
        F64x2x2::map2(self, self, |a, _| unsafe { _mm_xor_pd(a, sign) })
    }
}

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        // The sign bit flipped, as `-x` does for f64 (also of zeros and NaNs).
        F64x4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

impl Neg for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn neg(self) -> F64x8 {
        F64x8(unsafe { _mm512_xor_pd(self.0, _mm512_set1_pd(-0.0)) })
    }
}

impl Real for F64x2x2 {
    type Mask = M64x2x2;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64x2x2([unsafe { _mm_set1_pd(v) }; 2])
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut a = [0.0; 4];
        for (l, v) in a.iter_mut().enumerate() {
            *v = f(l);
        }
        Self::from_array(a)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M64x2x2 {
        M64x2x2(F64x2x2::map2(self, o, |a, b| unsafe { _mm_cmpgt_pd(a, b) }).0)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M64x2x2 {
        M64x2x2(F64x2x2::map2(self, o, |a, b| unsafe { _mm_cmpge_pd(a, b) }).0)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M64x2x2 {
        M64x2x2(F64x2x2::map2(self, o, |a, b| unsafe { _mm_cmplt_pd(a, b) }).0)
    }
    #[inline(always)]
    fn and(a: M64x2x2, b: M64x2x2) -> M64x2x2 {
        M64x2x2::map2(a, b, |x, y| unsafe { _mm_and_pd(x, y) })
    }
    #[inline(always)]
    fn or(a: M64x2x2, b: M64x2x2) -> M64x2x2 {
        M64x2x2::map2(a, b, |x, y| unsafe { _mm_or_pd(x, y) })
    }
    #[inline(always)]
    fn not(a: M64x2x2) -> M64x2x2 {
        let ones = unsafe { _mm_castsi128_pd(_mm_set1_epi64x(-1)) };
        M64x2x2::map2(a, a, |x, _| unsafe { _mm_xor_pd(x, ones) })
    }
    #[inline(always)]
    fn mask(b: bool) -> M64x2x2 {
        M64x2x2([unsafe { _mm_castsi128_pd(_mm_set1_epi64x(-(b as i64))) }; 2])
    }
    #[inline(always)]
    fn any(m: M64x2x2) -> bool {
        unsafe { _mm_movemask_pd(_mm_or_pd(m.0[0], m.0[1])) != 0 }
    }
    #[inline(always)]
    fn all(m: M64x2x2) -> bool {
        unsafe { _mm_movemask_pd(_mm_and_pd(m.0[0], m.0[1])) == 0b11 }
    }
    #[inline(always)]
    fn select_mask(m: M64x2x2, a: M64x2x2, b: M64x2x2) -> M64x2x2 {
        M64x2x2([
            blend2(m.0[0], a.0[0], b.0[0]),
            blend2(m.0[1], a.0[1], b.0[1]),
        ])
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        // As for F64x4: `o` where self is NaN, else maxpd(o, self).
        F64x2x2::map2(self, o, |a, b| {
            blend2(unsafe { _mm_cmpunord_pd(a, a) }, b, unsafe {
                _mm_max_pd(b, a)
            })
        })
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        F64x2x2::map2(self, o, |a, b| {
            blend2(unsafe { _mm_cmpunord_pd(a, a) }, b, unsafe {
                _mm_min_pd(b, a)
            })
        })
    }
    #[inline(always)]
    fn select(m: M64x2x2, a: Self, b: Self) -> Self {
        F64x2x2([
            blend2(m.0[0], a.0[0], b.0[0]),
            blend2(m.0[1], a.0[1], b.0[1]),
        ])
    }
    #[inline(always)]
    fn at_least(self, lo: Self) -> Self {
        // maxpd gives its second operand unless the first is greater.
        F64x2x2::map2(self, lo, |a, b| unsafe { _mm_max_pd(a, b) })
    }
    #[inline(always)]
    fn at_most(self, hi: Self) -> Self {
        F64x2x2::map2(self, hi, |a, b| unsafe { _mm_min_pd(a, b) })
    }
}

impl LaneVec<4> for F64x2x2 {
    #[inline(always)]
    fn set(&mut self, l: usize, v: f64) {
        // In the register (see `F64x8::set`): `movsd` replaces the low lane of a half,
        // `unpcklpd` the high one.
        debug_assert!(l < 4);
        let half = &mut self.0[(l >> 1) & 1];
        *half = unsafe {
            if l & 1 == 0 {
                _mm_move_sd(*half, _mm_set_sd(v))
            } else {
                _mm_unpacklo_pd(*half, _mm_set_sd(v))
            }
        };
    }
    #[inline(always)]
    fn finite(self) -> M64x2x2 {
        let (sign, inf) = unsafe { (_mm_set1_pd(-0.0), _mm_set1_pd(f64::INFINITY)) };
        M64x2x2(
            F64x2x2::map2(self, self, |a, _| unsafe {
                _mm_cmplt_pd(_mm_andnot_pd(sign, a), inf)
            })
            .0,
        )
    }
    #[inline(always)]
    fn mask_lane(m: M64x2x2, l: usize) -> bool {
        (m.bits() >> l) & 1 != 0
    }
}

impl Real for F64x4 {
    type Mask = M64x4;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64x4(unsafe { _mm256_set1_pd(v) })
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut a = [0.0; 4];
        for (l, v) in a.iter_mut().enumerate() {
            *v = f(l);
        }
        Self::from_array(a)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M64x4 {
        M64x4(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M64x4 {
        M64x4(unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M64x4 {
        M64x4(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn and(a: M64x4, b: M64x4) -> M64x4 {
        M64x4(unsafe { _mm256_and_pd(a.0, b.0) })
    }
    #[inline(always)]
    fn or(a: M64x4, b: M64x4) -> M64x4 {
        M64x4(unsafe { _mm256_or_pd(a.0, b.0) })
    }
    #[inline(always)]
    fn not(a: M64x4) -> M64x4 {
        M64x4(unsafe { _mm256_xor_pd(a.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
    #[inline(always)]
    fn mask(b: bool) -> M64x4 {
        M64x4(unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(-(b as i64))) })
    }
    #[inline(always)]
    fn any(m: M64x4) -> bool {
        unsafe { _mm256_movemask_pd(m.0) != 0 }
    }
    #[inline(always)]
    fn all(m: M64x4) -> bool {
        unsafe { _mm256_movemask_pd(m.0) == 0b1111 }
    }
    #[inline(always)]
    fn select_mask(m: M64x4, a: M64x4, b: M64x4) -> M64x4 {
        M64x4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        // f64::max: `o` where self is NaN, else vmaxpd(o, self) (self where o is NaN or both
        // are zeros), as LLVM lowers it on x86-64.
        unsafe {
            let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0);
            F64x4(_mm256_blendv_pd(_mm256_max_pd(o.0, self.0), o.0, nan))
        }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        unsafe {
            let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0);
            F64x4(_mm256_blendv_pd(_mm256_min_pd(o.0, self.0), o.0, nan))
        }
    }
    #[inline(always)]
    fn select(m: M64x4, a: Self, b: Self) -> Self {
        F64x4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn at_least(self, lo: Self) -> Self {
        // vmaxpd gives its second operand unless the first is greater.
        F64x4(unsafe { _mm256_max_pd(self.0, lo.0) })
    }
    #[inline(always)]
    fn at_most(self, hi: Self) -> Self {
        F64x4(unsafe { _mm256_min_pd(self.0, hi.0) })
    }
}

impl LaneVec<4> for F64x4 {
    #[inline(always)]
    fn set(&mut self, l: usize, v: f64) {
        // In the register (see `F64x8::set`): a blend with `v` where the lane index is `l`.
        debug_assert!(l < 4);
        unsafe {
            let at =
                _mm256_cmpeq_epi64(_mm256_set_epi64x(3, 2, 1, 0), _mm256_set1_epi64x(l as i64));
            self.0 = _mm256_blendv_pd(self.0, _mm256_set1_pd(v), _mm256_castsi256_pd(at));
        }
    }
    #[inline(always)]
    fn finite(self) -> M64x4 {
        unsafe {
            let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0);
            M64x4(_mm256_cmp_pd::<_CMP_LT_OQ>(
                abs,
                _mm256_set1_pd(f64::INFINITY),
            ))
        }
    }
    #[inline(always)]
    fn mask_lane(m: M64x4, l: usize) -> bool {
        unsafe { (_mm256_movemask_pd(m.0) >> l) & 1 != 0 }
    }
}

impl Real for F64x8 {
    type Mask = M8;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64x8(unsafe { _mm512_set1_pd(v) })
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut a = [0.0; 8];
        for (l, v) in a.iter_mut().enumerate() {
            *v = f(l);
        }
        Self::from_array(a)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M8 {
        M8(unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M8 {
        M8(unsafe { _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M8 {
        M8(unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn and(a: M8, b: M8) -> M8 {
        M8(a.0 & b.0)
    }
    #[inline(always)]
    fn or(a: M8, b: M8) -> M8 {
        M8(a.0 | b.0)
    }
    #[inline(always)]
    fn not(a: M8) -> M8 {
        M8(!a.0)
    }
    #[inline(always)]
    fn mask(b: bool) -> M8 {
        M8(if b { 0xff } else { 0 })
    }
    #[inline(always)]
    fn any(m: M8) -> bool {
        m.0 != 0
    }
    #[inline(always)]
    fn all(m: M8) -> bool {
        m.0 == 0xff
    }
    #[inline(always)]
    fn select_mask(m: M8, a: M8, b: M8) -> M8 {
        M8((m.0 & a.0) | (!m.0 & b.0))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        // As for F64x4.
        unsafe {
            let nan = _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0);
            F64x8(_mm512_mask_blend_pd(nan, _mm512_max_pd(o.0, self.0), o.0))
        }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        unsafe {
            let nan = _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0);
            F64x8(_mm512_mask_blend_pd(nan, _mm512_min_pd(o.0, self.0), o.0))
        }
    }
    #[inline(always)]
    fn select(m: M8, a: Self, b: Self) -> Self {
        F64x8(unsafe { _mm512_mask_blend_pd(m.0, b.0, a.0) })
    }
    #[inline(always)]
    fn at_least(self, lo: Self) -> Self {
        F64x8(unsafe { _mm512_max_pd(self.0, lo.0) })
    }
    #[inline(always)]
    fn at_most(self, hi: Self) -> Self {
        F64x8(unsafe { _mm512_min_pd(self.0, hi.0) })
    }
}

impl LaneVec<8> for F64x8 {
    #[inline(always)]
    fn set(&mut self, l: usize, v: f64) {
        // A masked broadcast, in the register. Through an array (store the vector, store the
        // lane, load the vector) each call stalled on a failed store-to-load forward, and a lane
        // refill sets every value of a system that way: the adaptive lanes' loads of a system
        // were a third of a one-step call's time.
        debug_assert!(l < 8);
        self.0 = unsafe { _mm512_mask_broadcastsd_pd(self.0, 1 << (l & 7), _mm_set_sd(v)) };
    }
    #[inline(always)]
    fn finite(self) -> M8 {
        unsafe {
            let abs = _mm512_abs_pd(self.0);
            M8(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(
                abs,
                _mm512_set1_pd(f64::INFINITY),
            ))
        }
    }
    #[inline(always)]
    fn mask_lane(m: M8, l: usize) -> bool {
        (m.0 >> l) & 1 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispatch::SimdLevel;

    /// Values that exercise every case of the operations: signed zeros, infinities, NaN,
    /// subnormals, ties.
    const SPECIAL: [f64; 12] = [
        0.0,
        -0.0,
        1.0,
        -1.5,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        5e-324,
        -2.2e-308,
        1e300,
        std::f64::consts::PI,
        1.0,
    ];

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Every pair of `SPECIAL` through each operation, against `f64` lane by lane.
    fn check<const N: usize, L: LaneVec<N>>() {
        for chunk in 0..SPECIAL.len() {
            let a = L::from_fn(|l| SPECIAL[(chunk + l) % SPECIAL.len()]);
            for shift in 0..SPECIAL.len() {
                let b = L::from_fn(|l| SPECIAL[(chunk + shift + 3 * l) % SPECIAL.len()]);
                for l in 0..N {
                    let (x, y) = (a.lane(l), b.lane(l));
                    assert!(same((a + b).lane(l), x + y));
                    assert!(same((a - b).lane(l), x - y));
                    assert!(same((a * b).lane(l), x * y));
                    assert!(same((a / b).lane(l), x / y));
                    assert!(same((-a).lane(l), -x));
                    assert_eq!(L::mask_lane(a.gt(b), l), x > y);
                    assert_eq!(L::mask_lane(a.ge(b), l), x >= y);
                    assert_eq!(L::mask_lane(a.lt(b), l), x < y);
                    assert_eq!(L::mask_lane(a.finite(), l), x.is_finite());
                    let gt = a.gt(b);
                    assert!(same(L::select(gt, a, b).lane(l), if x > y { x } else { y }));
                    let not = L::not(gt);
                    assert_eq!(L::mask_lane(not, l), !L::mask_lane(gt, l));
                    assert!(!L::mask_lane(L::and(gt, a.lt(b)), l));
                    assert!(L::mask_lane(L::or(gt, not), l));
                    assert!(same(a.at_least(b).lane(l), if x > y { x } else { y }));
                    assert!(same(a.at_most(b).lane(l), if x < y { x } else { y }));
                    for (v, w) in [(a.max(b).lane(l), x.max(y)), (a.min(b).lane(l), x.min(y))] {
                        if x == 0.0 && y == 0.0 {
                            assert!(v == 0.0 && v.to_bits() == x.to_bits(), "{x} {y}: {v}");
                        } else {
                            assert!(same(v, w), "{x} {y}: {v} vs {w}");
                        }
                    }
                }
            }
        }
        assert!(L::all(L::mask(true)) && !L::any(L::mask(false)));
        // `set` changes its lane and no other, from every lane to every value.
        for l in 0..N {
            for x in SPECIAL {
                let mut v = L::from_fn(|k| k as f64 + 0.5);
                v.set(l, x);
                for k in 0..N {
                    assert!(
                        same(v.lane(k), if k == l { x } else { k as f64 + 0.5 }),
                        "{l} {k} {x}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_vector_lanes_compute_what_f64_computes() {
        check::<4, F64x2x2>();
        if SimdLevel::Avx2.supported() {
            check::<4, F64x4>();
        }
        if SimdLevel::Avx512.supported() {
            check::<8, F64x8>();
        }
        check::<4, super::super::Lanes<4>>();
    }
}
