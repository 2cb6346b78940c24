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
