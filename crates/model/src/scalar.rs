//! The number type of the closed-form mechanics (the chain's floating-base algebra, the impacts,
//! the section 6 geometry): `f64` for values, or a dual number ([`num_dual::Dual64`]) whose
//! derivative part carries the exact directional derivative through the same code, for the
//! optimiser's design sensitivities (MODEL.md section 10).
//!
//! ```
//! use gait_model::scalar::{Dual64, Scalar};
//! // One function, written once for any scalar.
//! fn f<T: Scalar>(x: T) -> T {
//!     x.sin() * x.cos()
//! }
//! // Its value and, along the unit direction, its exact derivative cos(2x).
//! let y = f(Dual64::new(0.3, 1.0));
//! assert_eq!(y.value(), f(0.3));
//! assert!((y.slope() - 0.6f64.cos()).abs() < 1e-15);
//! ```

pub use num_dual::Dual64;

/// A real number the closed-form mechanics can run on: `f64`, or [`Dual64`] for an exact
/// derivative along one direction.
pub trait Scalar: nalgebra::RealField + Copy {
    /// The number's value (its real part).
    fn value(self) -> f64;
    /// Its derivative part (0 for `f64`).
    fn slope(self) -> f64;
    /// A constant of this type.
    fn of(x: f64) -> Self;
}

impl Scalar for f64 {
    fn value(self) -> f64 {
        self
    }
    fn slope(self) -> f64 {
        0.0
    }
    fn of(x: f64) -> Self {
        x
    }
}

impl Scalar for Dual64 {
    fn value(self) -> f64 {
        self.re
    }
    fn slope(self) -> f64 {
        self.eps
    }
    fn of(x: f64) -> Self {
        Dual64::from_re(x)
    }
}

/// `(sin x, cos x)` of an angle `x` (rad), within one unit in the last place: the port of musl's
/// `sin` and `cos` in the `libm` crate, which inlines. It stands in the right-hand sides, which
/// take three per call: `f64::sin_cos` calls glibc's `sincos`, which saves and restores the
/// floating-point environment on every call (measured: a sprung split variant's sweep in 0.87 of
/// the CPU time, and every canonical cost within 1.1e-9 of glibc's, 1.0e-10 but for the fitted
/// variants whose fit moved; docs/BENCHMARKS.md).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// Units in the last place between two finite numbers of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn sin_cos_is_within_an_ulp_of_the_platform_s_and_keeps_sin2_plus_cos2_one() {
        // Angles over [-60, 60] rad (the swing's stay within a few) by a low-discrepancy walk,
        // and the hard ones: multiples of pi/2 (cancellation), tiny, huge, signed zero.
        let walk = (0..200_000).map(|i| -60.0 + 120.0 * ((i as f64 * 0.618_033_988_749_894_9) % 1.0));
        let hard = (-40..=40).map(|k| k as f64 * std::f64::consts::FRAC_PI_2);
        let special = [0.0, -0.0, 1e-300, -1e-8, 1e6, -3.7e7, 1e300];
        let mut worst = 0;
        for x in walk.chain(hard).chain(special) {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            let apart = ulps(s, s0).max(ulps(c, c0));
            assert!(apart <= 1, "{x}: ({s}, {c}) against ({s0}, {c0})");
            assert!((s * s + c * c - 1.0).abs() <= 4.0 * f64::EPSILON, "{x}");
            worst = worst.max(apart);
        }
        // Not the same function: they differ in the last place somewhere.
        assert_eq!(worst, 1);
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(-0.0).0.is_sign_negative());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(bad);
            assert!(s.is_nan() && c.is_nan(), "{bad}");
        }
    }
}
