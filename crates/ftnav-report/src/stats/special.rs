//! Special functions: the complementary error function and the normal
//! distribution's CDF and quantile.

use super::common::polynomial;

/// The complementary error function erfc(x) = (2/√π) ∫ₓ^∞ e^(−t²) dt.
///
/// W. J. Cody's rational Chebyshev approximations (Cody 1969, *Math. Comp.* 23,
/// 631–637; the SPECFUN routine `CALERF`, ACM TOMS 715, 1993) on |x| ≤ 0.46875,
/// 0.46875 < |x| ≤ 4 and |x| > 4, with `erfc(−x) = 2 − erfc(x)`. The factor
/// e^(−x²) is split as e^(−x̃²)·e^(−(x−x̃)(x+x̃)) with x̃ = ⌊16x⌋/16, as in `CALERF`,
/// to keep the relative error near machine precision (≈ 1e-16) in the tail.
/// Returns 0 for x ≥ 26.543 (where erfc leaves the normal `f64` range), 2 for very
/// negative x, and `NaN` for `NaN`.
#[allow(clippy::excessive_precision)] // coefficients verbatim from CALERF
pub fn erfc(x: f64) -> f64 {
    const A: [f64; 5] = [
        3.16112374387056560e00,
        1.13864154151050156e02,
        3.77485237685302021e02,
        3.20937758913846947e03,
        1.85777706184603153e-1,
    ];
    const B: [f64; 4] = [
        2.36012909523441209e01,
        2.44024637934444173e02,
        1.28261652607737228e03,
        2.84423683343917062e03,
    ];
    const C: [f64; 9] = [
        5.64188496988670089e-1,
        8.88314979438837594e00,
        6.61191906371416295e01,
        2.98635138197400131e02,
        8.81952221241769090e02,
        1.71204761263407058e03,
        2.05107837782607147e03,
        1.23033935479799725e03,
        2.15311535474403846e-8,
    ];
    const D: [f64; 8] = [
        1.57449261107098347e01,
        1.17693950891312499e02,
        5.37181101862009858e02,
        1.62138957456669019e03,
        3.29079923573345963e03,
        4.36261909014324716e03,
        3.43936767414372164e03,
        1.23033935480374942e03,
    ];
    const P: [f64; 6] = [
        3.05326634961232344e-1,
        3.60344899949804439e-1,
        1.25781726111229246e-1,
        1.60837851487422766e-2,
        6.58749161529837803e-4,
        1.63153871373020978e-2,
    ];
    const Q: [f64; 5] = [
        2.56852019228982242e00,
        1.87295284992346047e00,
        5.27905102951428412e-1,
        6.05183413124413191e-2,
        2.33520497626869185e-3,
    ];
    const SQRT_PI_INV: f64 = 5.6418958354775628695e-1; // 1/√π
    const THRESHOLD: f64 = 0.468_75;
    const X_BIG: f64 = 26.543;

    let y = x.abs();
    if y <= THRESHOLD {
        // erfc(x) = 1 − erf(x), erf(x) = x·P(x²)/Q(x²).
        let ysq = y * y;
        let mut num = A[4] * ysq;
        let mut den = ysq;
        for i in 0..3 {
            num = (num + A[i]) * ysq;
            den = (den + B[i]) * ysq;
        }
        return 1.0 - x * (num + A[3]) / (den + B[3]);
    }
    let result = if y <= 4.0 {
        let mut num = C[8] * y;
        let mut den = y;
        for i in 0..7 {
            num = (num + C[i]) * y;
            den = (den + D[i]) * y;
        }
        scaled_gaussian(y) * (num + C[7]) / (den + D[7])
    } else if y >= X_BIG {
        0.0
    } else {
        let ysq = 1.0 / (y * y);
        let mut num = P[5] * ysq;
        let mut den = ysq;
        for i in 0..4 {
            num = (num + P[i]) * ysq;
            den = (den + Q[i]) * ysq;
        }
        let r = ysq * (num + P[4]) / (den + Q[4]);
        scaled_gaussian(y) * (SQRT_PI_INV - r) / y
    };
    if x < 0.0 {
        2.0 - result
    } else {
        result
    }
}

/// e^(−y²) computed as e^(−ỹ²)·e^(−(y−ỹ)(y+ỹ)) with ỹ = ⌊16y⌋/16 (Cody's trick:
/// ỹ² is exact, so the rounding error of y² is not amplified by the exponential).
fn scaled_gaussian(y: f64) -> f64 {
    let y_trunc = (y * 16.0).trunc() / 16.0;
    let del = (y - y_trunc) * (y + y_trunc);
    (-y_trunc * y_trunc).exp() * (-del).exp()
}

/// The standard normal CDF Φ(x) = erfc(−x/√2)/2 (via [`erfc`], so the lower tail
/// keeps full relative precision).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// The standard normal quantile Φ⁻¹(p).
///
/// Wichura's algorithm AS 241 (`PPND16`, *Applied Statistics* 37(3), 477–484,
/// 1988): rational approximations in p − ½ on |p − ½| ≤ 0.425 and in
/// r = √(−ln min(p, 1 − p)) otherwise, relative accuracy about 1e-16.
/// Returns −∞ at 0, +∞ at 1 and `NaN` for p outside \[0, 1\] or `NaN`.
#[allow(clippy::excessive_precision)] // coefficients verbatim from AS 241
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 8] = [
        3.3871328727963666080e0,
        1.3314166789178437745e+2,
        1.9715909503065514427e+3,
        1.3731693765509461125e+4,
        4.5921953931549871457e+4,
        6.7265770927008700853e+4,
        3.3430575583588128105e+4,
        2.5090809287301226727e+3,
    ];
    const B: [f64; 8] = [
        1.0,
        4.2313330701600911252e+1,
        6.8718700749205790830e+2,
        5.3941960214247511077e+3,
        2.1213794301586595867e+4,
        3.9307895800092710610e+4,
        2.8729085735721942674e+4,
        5.2264952788528545610e+3,
    ];
    const C: [f64; 8] = [
        1.42343711074968357734e0,
        4.63033784615654529590e0,
        5.76949722146069140550e0,
        3.64784832476320460504e0,
        1.27045825245236838258e0,
        2.41780725177450611770e-1,
        2.27238449892691845833e-2,
        7.74545014278341407640e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.05319162663775882187e0,
        1.67638483018380384940e0,
        6.89767334985100004550e-1,
        1.48103976427480074590e-1,
        1.51986665636164571966e-2,
        5.47593808499534494600e-4,
        1.05075007164441684324e-9,
    ];
    const E: [f64; 8] = [
        6.65790464350110377720e0,
        5.46378491116411436990e0,
        1.78482653991729133580e0,
        2.96560571828504891230e-1,
        2.65321895265761230930e-2,
        1.24266094738807843860e-3,
        2.71155556874348757815e-5,
        2.01033439929228813265e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        5.99832206555887937690e-1,
        1.36929880922735805310e-1,
        1.48753612908506148525e-2,
        7.86869131145613259100e-4,
        1.84631831751005468180e-5,
        1.42151175831644588870e-7,
        2.04426310338993978564e-15,
    ];
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180_625 - q * q;
        return q * polynomial(&A, r) / polynomial(&B, r);
    }
    let tail = if q < 0.0 { p } else { 1.0 - p };
    if tail == 0.0 {
        return if q < 0.0 {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        };
    }
    let r = (-tail.ln()).sqrt();
    let x = if r <= 5.0 {
        let r = r - 1.6;
        polynomial(&C, r) / polynomial(&D, r)
    } else {
        let r = r - 5.0;
        polynomial(&E, r) / polynomial(&F, r)
    };
    if q < 0.0 {
        -x
    } else {
        x
    }
}

/// The two-sided normal p-value 2·Φ(−|z|) = erfc(|z|/√2), capped at 1.
pub(super) fn two_sided_normal_p(z: f64) -> f64 {
    erfc(z.abs() / std::f64::consts::SQRT_2).min(1.0)
}
