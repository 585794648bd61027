//! The sines and cosines of a pose, taken once: every term of the arm's equations
//! ([`crate::Body`], [`crate::ArmParams`]) and of its cylinders' mounting triangles
//! ([`crate::MountTerms`]) is a product of them and of constants (angle-sum identities),
//! so that one evaluation of the dynamics takes two `sin_cos` instead of a dozen libm calls.

use serde::{Deserialize, Serialize};

/// The sine and cosine of one angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SinCos {
    pub sin: f64,
    pub cos: f64,
}

impl SinCos {
    #[inline]
    pub fn of(x: f64) -> Self {
        let (sin, cos) = x.sin_cos();
        SinCos { sin, cos }
    }

    /// Of the sum of this angle and `b`'s.
    #[inline]
    pub fn plus(self, b: SinCos) -> SinCos {
        SinCos {
            sin: self.sin * b.cos + self.cos * b.sin,
            cos: self.cos * b.cos - self.sin * b.sin,
        }
    }

    /// Of the angle times `sign` (+1 or -1).
    #[inline]
    pub fn times_sign(self, sign: f64) -> SinCos {
        SinCos {
            sin: sign * self.sin,
            cos: self.cos,
        }
    }
}

/// The joint angles with the sines and cosines the arm's terms take: of each joint angle
/// (one `sin_cos` each) and of the forearm's absolute angle `q1 + q2` (from those).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub q: [f64; 2],
    pub joint: [SinCos; 2],
    /// Of `q1 + q2`.
    pub forearm: SinCos,
}

impl Pose {
    #[inline]
    pub fn new(q: [f64; 2]) -> Self {
        let joint = [SinCos::of(q[0]), SinCos::of(q[1])];
        Pose {
            q,
            joint,
            forearm: joint[0].plus(joint[1]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_agree_with_libm_to_rounding() {
        for k in 0..200 {
            let a = -7.0 + 0.071 * k as f64;
            let b = 3.3 - 0.043 * k as f64;
            let s = SinCos::of(a).plus(SinCos::of(b));
            assert!((s.sin - (a + b).sin()).abs() < 4e-16, "{a} {b}");
            assert!((s.cos - (a + b).cos()).abs() < 4e-16, "{a} {b}");
            let n = SinCos::of(a).times_sign(-1.0);
            assert_eq!((n.sin, n.cos), ((-a).sin(), (-a).cos()));
            let p = Pose::new([a, b]);
            assert_eq!(p.forearm, s);
        }
    }
}
