//! The few complex-number operations a frequency response needs (f64): a dependency for
//! them would be larger than this file.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A complex number `re + j·im`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Complex {
    /// `re + j·im`.
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }

    /// A real number.
    pub const fn real(re: f64) -> Self {
        Self { re, im: 0.0 }
    }

    /// `e^{−jθ}`: the delay operator `z⁻¹` on the unit circle at normalised frequency `θ`.
    pub fn delay(theta: f64) -> Self {
        Self::new(theta.cos(), -theta.sin())
    }

    /// `|self|`.
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }

    /// The argument in `(−π, π]`.
    pub fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }

    /// `self` times a real number.
    pub fn scale(self, k: f64) -> Self {
        Self::new(self.re * k, self.im * k)
    }

    /// `self^n` for a small whole `n`, by squaring.
    pub fn powi(self, mut n: usize) -> Self {
        let (mut base, mut out) = (self, Self::real(1.0));
        while n > 0 {
            if n & 1 == 1 {
                out = out * base;
            }
            base = base * base;
            n >>= 1;
        }
        out
    }

    /// The polynomial `Σ cᵢ·selfⁱ` (Horner).
    pub fn polynomial(self, coefficients: &[f64]) -> Self {
        coefficients
            .iter()
            .rev()
            .fold(Self::real(0.0), |acc, &c| acc * self + Self::real(c))
    }
}

impl Add for Complex {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Complex {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
}

impl Neg for Complex {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.re, -self.im)
    }
}

impl Mul for Complex {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for Complex {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let d = o.re * o.re + o.im * o.im;
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}
