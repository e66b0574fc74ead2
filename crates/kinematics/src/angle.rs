//! The one angle-wrapping rule of the workspace, and the sine and cosine of a joint angle.

use crate::Real;

/// π/2 in three parts of 33, 33 and 53 significant bits: `k·PIO2_HI` and `k·PIO2_MID` are
/// exact for |k| < 2²⁰, so `x − k·π/2` keeps every bit for |x| up to [`REDUCED`].
const PIO2_HI: Real = 1.570_796_326_734_125_6;
const PIO2_MID: Real = 6.077_100_506_303_966e-11;
const PIO2_LO: Real = 2.022_266_248_795_950_6e-21;
/// Arguments up to this magnitude are reduced by the three-part π/2; beyond, the standard
/// library's `sin_cos` (no joint turns that far).
const REDUCED: Real = 1e5;

/// `(sin x, cos x)` within 2 ulp of the correctly rounded values (tested against the
/// standard library's to 2.3e-16): the chain walks take one per joint, and the standard
/// library's general-purpose routine took a tenth of a closed-form solve. `x` is reduced
/// by π/2 (Cody–Waite, three parts), then the Taylor series of sine and cosine to the
/// 17th and 18th power on [−π/4, π/4], whose truncation error (< 1e-19) is below rounding,
/// evaluated by Estrin's scheme.
#[inline]
#[must_use]
pub fn sin_cos(x: Real) -> (Real, Real) {
    if x.is_nan() || x.abs() > REDUCED {
        return x.sin_cos();
    }
    // the nearest integer by the 1.5·2⁵² shift (round half to even; `round` is a libm call
    // on the baseline x86-64 target)
    const SHIFT: Real = 6_755_399_441_055_744.0;
    let k = (x * std::f64::consts::FRAC_2_PI + SHIFT) - SHIFT;
    let r = ((x - k * PIO2_HI) - k * PIO2_MID) - k * PIO2_LO;
    let z = r * r;
    // 1/n! for odd n (sine) and even n (cosine)
    const S: [Real; 8] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
    ];
    const C: [Real; 8] = [
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
        -1.0 / 6_402_373_705_728_000.0,
    ];
    // Estrin's scheme: three levels of multiply-add instead of Horner's seven, since the
    // walks wait on this latency rather than on the operation count
    let (z2, z4) = (z * z, z * z * z * z);
    let estrin = |c: &[Real; 8]| {
        let (a, b) = (c[0] + c[1] * z, c[2] + c[3] * z);
        let (e, f) = (c[4] + c[5] * z, c[6] + c[7] * z);
        (a + b * z2) + (e + f * z2) * z4
    };
    let (ps, pc) = (estrin(&S), estrin(&C));
    let sin = r + r * z * ps;
    let cos = 1.0 + (z * z * pc - 0.5 * z);
    match (k as i64) & 3 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

/// Maps an angle into [-π, π) (an angle already there is returned as it is): the interval of
/// every reported revolute value and of every comparison of two angles modulo 2π.
#[inline]
#[must_use]
pub fn wrap_pi(a: Real) -> Real {
    use std::f64::consts::{PI, TAU};
    // the common case, without the floating-point remainder (a libm call) and its rounding
    if (-PI..PI).contains(&a) {
        return a;
    }
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w >= PI { w - TAU } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn sin_cos_agrees_with_the_standard_library_to_rounding() {
        // a reproducible spread of arguments over the reduced range, and the quadrant
        // boundaries, where the reduction matters most
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut args: Vec<Real> = (0..200_000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let u = (x >> 11) as Real / (1u64 << 53) as Real;
                let scale = [PI, 10.0, 1e3, REDUCED][(x % 4) as usize];
                (2.0 * u - 1.0) * scale
            })
            .collect();
        for k in -64..=64 {
            let b = k as Real * std::f64::consts::FRAC_PI_2;
            args.extend([b, b + 1e-12, b - 1e-12, b.next_up(), b.next_down()]);
        }
        args.extend([
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            std::f64::consts::FRAC_PI_4,
            REDUCED,
            -REDUCED,
        ]);
        let mut worst: Real = 0.0;
        for &a in &args {
            let (s, c) = sin_cos(a);
            let (es, ec) = a.sin_cos();
            worst = worst.max((s - es).abs()).max((c - ec).abs());
        }
        assert!(worst <= 2.3e-16, "worst difference {worst:e}");
        // beyond the reduced range, and for non-finite arguments, the standard library's
        for a in [2e5, -3e7, 1e300, Real::INFINITY, Real::NAN] {
            let (s, c) = sin_cos(a);
            let (es, ec) = a.sin_cos();
            assert!(s.to_bits() == es.to_bits() && c.to_bits() == ec.to_bits());
        }
    }

    #[test]
    fn wrap_pi_maps_into_the_half_open_interval() {
        assert_eq!(wrap_pi(PI), -PI);
        assert_eq!(wrap_pi(-PI), -PI);
        assert_eq!(wrap_pi(0.5), 0.5);
        assert!((wrap_pi(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert!((wrap_pi(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
        assert!(wrap_pi(1e9) >= -PI && wrap_pi(1e9) < PI);
    }
}
