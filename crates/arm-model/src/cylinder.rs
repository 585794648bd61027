//! Cylinder mounting geometry: the triangle joint axis - pivot 1 - pivot 2 of each joint
//! (arm-parameters.md 1.3, from robotlib's HyQ model).

use crate::pose::SinCos;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Which joint a cylinder drives; it fixes how the triangle's angle depends on q.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Joint {
    /// gamma = pi/2 + q + eps: extension raises q.
    Shoulder,
    /// gamma = pi - q - eps: extension lowers q (straightens the elbow).
    Elbow,
}

/// A cylinder between two pivots at distances `a` and `b` from the joint axis.
/// Its pin-to-pin length is `c(q) = sqrt(a^2 + b^2 - 2 a b cos(gamma(q)))`, its rod
/// extension `xp = c - retracted_length`, nominally within `0..stroke`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CylinderMount {
    pub a: f64,
    pub b: f64,
    /// Angle offset of the triangle (shoulder eps11; elbow eps21 + eps22).
    pub eps: f64,
    pub joint: Joint,
    pub retracted_length: f64,
    pub stroke: f64,
}

impl CylinderMount {
    /// The shoulder (HFE) cylinder: a1 = 0.3219 m, b1 = 0.045 m, eps11 = 0.1089 rad.
    pub const fn shoulder() -> Self {
        CylinderMount {
            a: 0.3219,
            b: 0.045,
            eps: 0.1089,
            joint: Joint::Shoulder,
            retracted_length: 0.281,
            stroke: 0.08,
        }
    }

    /// The elbow (KFE) cylinder: a2 = 0.3218 m, b2 = 0.045 m, eps21 + eps22 = 0.1403 + 0.1047 rad.
    pub const fn elbow() -> Self {
        CylinderMount {
            a: 0.3218,
            b: 0.045,
            eps: 0.1403 + 0.1047,
            joint: Joint::Elbow,
            retracted_length: 0.281,
            stroke: 0.08,
        }
    }

    /// The triangle's angle at the joint axis, and its derivative with respect to q.
    fn gamma(&self, q: f64) -> (f64, f64) {
        match self.joint {
            Joint::Shoulder => (FRAC_PI_2 + q + self.eps, 1.0),
            Joint::Elbow => (PI - q - self.eps, -1.0),
        }
    }

    /// Pin-to-pin length c(q).
    pub fn length(&self, q: f64) -> f64 {
        let (gamma, _) = self.gamma(q);
        (self.a * self.a + self.b * self.b - 2.0 * self.a * self.b * gamma.cos()).sqrt()
    }

    /// Rod extension xp = c(q) - retracted length (may lie outside 0..stroke).
    pub fn extension(&self, q: f64) -> f64 {
        self.length(q) - self.retracted_length
    }

    /// dxp/dq = a b sin(gamma) / c * dgamma/dq: +lever arm at the shoulder, -lever arm at
    /// the elbow. The joint torque of a cylinder force F is F * dxp_dq (virtual work).
    pub fn dxp_dq(&self, q: f64) -> f64 {
        let (gamma, dgamma) = self.gamma(q);
        self.a * self.b * gamma.sin() / self.length(q) * dgamma
    }

    /// Lever arm |dxp/dq| = a b sin(gamma) / c.
    pub fn lever_arm(&self, q: f64) -> f64 {
        self.dxp_dq(q).abs()
    }

    /// Whether this mounting works over its whole stroke: the triangle can span the
    /// cylinder from fully retracted to fully extended (`|a - b| < c < a + b`), so that every
    /// extension has one angle and the lever arm, `a b sin(gamma) / c`, never vanishes inside
    /// the stroke (it does only where the triangle folds flat, at `c = a +- b`). `prefix`
    /// names the joint's parameters in the message (e.g. `shoulder.mount`).
    pub fn check(&self, prefix: &str) -> Result<(), String> {
        let (c0, c1) = (self.retracted_length, self.retracted_length + self.stroke);
        let (lo, hi) = ((self.a - self.b).abs(), self.a + self.b);
        if !(self.a > 0.0 && self.b > 0.0 && self.stroke > 0.0 && self.retracted_length > 0.0) {
            return Err(format!(
                "{prefix}: the pivot distances a = {:e} m, b = {:e} m, the retracted length \
                 {:e} m and the stroke {:e} m must all be positive",
                self.a, self.b, self.retracted_length, self.stroke
            ));
        }
        if !(c0 > lo && c1 < hi) {
            return Err(format!(
                "{prefix}: pivots a = {:e} m and b = {:e} m span pin-to-pin lengths of {lo:e} .. \
                 {hi:e} m only, but the cylinder runs from {c0:e} m (retracted) to {c1:e} m \
                 (extended): the lever arm would vanish or the stroke could not be reached",
                self.a, self.b
            ));
        }
        Ok(())
    }

    /// The joint angle at which the rod extension is `xp` (inverse of [`Self::extension`]),
    /// taking gamma in 0..pi (the branch the joint range lies on). Extensions beyond the
    /// triangle's reach give the nearest reachable angle (gamma = 0 or pi).
    pub fn angle_from_extension(&self, xp: f64) -> f64 {
        let c = xp + self.retracted_length;
        let cos_gamma = ((self.a * self.a + self.b * self.b - c * c) / (2.0 * self.a * self.b))
            .clamp(-1.0, 1.0);
        let gamma = cos_gamma.acos();
        match self.joint {
            Joint::Shoulder => gamma - FRAC_PI_2 - self.eps,
            Joint::Elbow => PI - self.eps - gamma,
        }
    }
}

/// Where a cylinder is at one joint angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lever {
    /// Pin-to-pin length c(q), m.
    pub length: f64,
    /// Rod extension xp, m.
    pub extension: f64,
    /// dxp/dq, m/rad, signed.
    pub dxp_dq: f64,
}

/// A mount with the constants of its triangle taken once (build it once, evaluate at many
/// angles): since `gamma(q) = offset +- q`, its cosine and sine follow from those of the
/// offset and of `q` (angle sums), so [`Self::at`] gives the length, extension and lever of
/// [`CylinderMount::length`], [`CylinderMount::extension`] and [`CylinderMount::dxp_dq`]
/// (to rounding) from the sine and cosine of `q` with one square root and no libm call.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MountTerms {
    /// Of gamma's offset.
    offset: SinCos,
    /// dgamma/dq.
    sign: f64,
    /// a^2 + b^2.
    sides: f64,
    /// a b.
    ab: f64,
    retracted_length: f64,
}

impl MountTerms {
    pub fn new(m: &CylinderMount) -> Self {
        let (offset, sign) = m.gamma(0.0);
        MountTerms {
            offset: SinCos::of(offset),
            sign,
            sides: m.a * m.a + m.b * m.b,
            ab: m.a * m.b,
            retracted_length: m.retracted_length,
        }
    }

    /// The cylinder at the joint angle whose sine and cosine are `q`.
    #[inline]
    pub fn at(&self, q: SinCos) -> Lever {
        let gamma = self.offset.plus(q.times_sign(self.sign));
        let length = (self.sides - 2.0 * self.ab * gamma.cos).sqrt();
        Lever {
            length,
            extension: length - self.retracted_length,
            dxp_dq: self.ab * gamma.sin / length * self.sign,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(x: f64) -> f64 {
        x.to_radians()
    }

    /// arm-parameters.md 1.3: (angle deg, xp mm, lever mm).
    const SHOULDER_TABLE: [(f64, f64, f64); 6] = [
        (-73.3, 0.0, 20.1),
        (-60.0, 5.8, 29.9),
        (-30.0, 25.5, 43.2),
        (0.0, 48.8, 43.7),
        (20.0, 63.2, 37.8),
        (52.2, 80.0, 20.9),
    ];
    const ELBOW_TABLE: [(f64, f64, f64); 6] = [
        (17.3, 80.0, 20.7),
        (50.0, 62.9, 37.9),
        (70.0, 48.5, 43.7),
        (90.0, 32.9, 44.7),
        (130.0, 5.6, 29.7),
        (142.8, 0.0, 20.3),
    ];

    fn check_table(m: CylinderMount, table: &[(f64, f64, f64)]) {
        for &(q, xp_mm, r_mm) in table {
            let xp = m.extension(deg(q)) * 1e3;
            let r = m.lever_arm(deg(q)) * 1e3;
            // The table prints one decimal of mm. Its lever arms at full extension (20.9 mm
            // shoulder, 20.7 mm elbow) sit 0.10 and 0.16 mm below what its own formulas give
            // at the printed angles (21.00, 20.86 mm; the lever changes 0.6 mm/deg there), so
            // those two entries get 0.2 mm; every other entry holds to 0.1 mm.
            let r_tol = if xp_mm == 80.0 { 0.2 } else { 0.1 };
            assert!(
                (xp - xp_mm).abs() <= 0.1,
                "{:?} q={q}: xp {xp} vs {xp_mm}",
                m.joint
            );
            assert!(
                (r - r_mm).abs() <= r_tol,
                "{:?} q={q}: lever {r} vs {r_mm}",
                m.joint
            );
        }
    }

    #[test]
    fn shoulder_table() {
        check_table(CylinderMount::shoulder(), &SHOULDER_TABLE);
    }

    #[test]
    fn elbow_table() {
        check_table(CylinderMount::elbow(), &ELBOW_TABLE);
    }

    #[test]
    fn dxp_dq_is_the_derivative_with_sign() {
        for m in [CylinderMount::shoulder(), CylinderMount::elbow()] {
            let range = match m.joint {
                Joint::Shoulder => (-70.0, 50.0),
                Joint::Elbow => (20.0, 140.0),
            };
            for k in 0..=24 {
                let q = deg(range.0 + (range.1 - range.0) * k as f64 / 24.0);
                let e = 1e-6;
                let fd = (m.extension(q + e) - m.extension(q - e)) / (2.0 * e);
                assert!((fd - m.dxp_dq(q)).abs() < 1e-9, "{:?} at {q}", m.joint);
                match m.joint {
                    Joint::Shoulder => assert!(m.dxp_dq(q) > 0.0),
                    Joint::Elbow => assert!(m.dxp_dq(q) < 0.0),
                }
                assert_eq!(m.lever_arm(q), m.dxp_dq(q).abs());
            }
        }
    }

    #[test]
    fn mount_terms_are_the_mounts_to_rounding() {
        for m in [CylinderMount::shoulder(), CylinderMount::elbow()] {
            let t = MountTerms::new(&m);
            for k in 0..=200 {
                let q = deg(-80.0 + 230.0 * k as f64 / 200.0);
                let l = t.at(SinCos::of(q));
                assert!((l.length - m.length(q)).abs() < 1e-16, "{:?} {q}", m.joint);
                assert!(
                    (l.extension - m.extension(q)).abs() < 1e-16,
                    "{:?} {q}",
                    m.joint
                );
                assert!((l.dxp_dq - m.dxp_dq(q)).abs() < 1e-16, "{:?} {q}", m.joint);
            }
        }
    }

    #[test]
    fn the_hyq_mounts_pass_and_impossible_ones_are_named() {
        CylinderMount::shoulder().check("shoulder.mount").unwrap();
        CylinderMount::elbow().check("elbow.mount").unwrap();
        let short = CylinderMount {
            b: 0.01,
            ..CylinderMount::shoulder()
        };
        let e = short.check("shoulder.mount").unwrap_err();
        assert!(
            e.starts_with("shoulder.mount:") && e.contains("vanish"),
            "{e}"
        );
        let long_stroke = CylinderMount {
            stroke: 0.2,
            ..CylinderMount::elbow()
        };
        assert!(long_stroke.check("elbow.mount").is_err());
        let negative = CylinderMount {
            a: -1.0,
            ..CylinderMount::elbow()
        };
        assert!(negative
            .check("elbow.mount")
            .unwrap_err()
            .contains("positive"));
    }

    #[test]
    fn angle_from_extension_round_trip() {
        for m in [CylinderMount::shoulder(), CylinderMount::elbow()] {
            for k in 0..=40 {
                // c reaches a - b .. a + b, i.e. xp from -4.1 mm to +85.9 mm.
                let xp = -0.003 + 0.087 * k as f64 / 40.0;
                let q = m.angle_from_extension(xp);
                assert!((m.extension(q) - xp).abs() < 1e-12, "{:?} xp={xp}", m.joint);
                assert!((m.angle_from_extension(m.extension(q)) - q).abs() < 1e-9);
            }
        }
        // Beyond the triangle's reach: finite, at the fold.
        let m = CylinderMount::shoulder();
        assert!(m.angle_from_extension(10.0).is_finite());
        assert!(m.angle_from_extension(-10.0).is_finite());
    }
}
