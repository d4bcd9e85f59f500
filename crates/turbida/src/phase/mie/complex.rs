//! A minimal complex number in f64 for the Lorenz–Mie recurrences (only the operations the
//! solver needs, so that the crate does not pull in a complex-number dependency).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A complex number `re + i·im` in double precision.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Complex64 {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Complex64 {
    /// `re + i·im`.
    #[must_use]
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    /// A real number.
    #[must_use]
    pub const fn real(re: f64) -> Self {
        Self { re, im: 0.0 }
    }
    /// Complex conjugate.
    #[must_use]
    pub fn conj(self) -> Self {
        Self::new(self.re, -self.im)
    }
    /// Squared modulus |z|².
    #[must_use]
    pub fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    /// Modulus |z| (overflow-safe).
    #[must_use]
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    /// Whether both parts are finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
}

impl Add for Complex64 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}
impl Add<f64> for Complex64 {
    type Output = Self;
    fn add(self, s: f64) -> Self {
        Self::new(self.re + s, self.im)
    }
}
impl Sub for Complex64 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
}
impl Neg for Complex64 {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.re, -self.im)
    }
}
impl Mul for Complex64 {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl Mul<f64> for Complex64 {
    type Output = Self;
    fn mul(self, s: f64) -> Self {
        Self::new(self.re * s, self.im * s)
    }
}
impl Mul<Complex64> for f64 {
    type Output = Complex64;
    fn mul(self, z: Complex64) -> Complex64 {
        z * self
    }
}
impl Div for Complex64 {
    type Output = Self;
    /// Smith's algorithm, which avoids overflow when |o| is large or small.
    fn div(self, o: Self) -> Self {
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let d = o.re + o.im * r;
            Self::new((self.re + self.im * r) / d, (self.im - self.re * r) / d)
        } else {
            let r = o.re / o.im;
            let d = o.re * r + o.im;
            Self::new((self.re * r + self.im) / d, (self.im * r - self.re) / d)
        }
    }
}
impl Div<f64> for Complex64 {
    type Output = Self;
    fn div(self, s: f64) -> Self {
        Self::new(self.re / s, self.im / s)
    }
}
impl Div<Complex64> for f64 {
    type Output = Complex64;
    fn div(self, z: Complex64) -> Complex64 {
        Complex64::real(self) / z
    }
}
