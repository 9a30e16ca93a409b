//! The generated C's tanh: a table of quadratics, one per interval of 1/32 on [0, 10).
//!
//! `tanhf` from avr-libc costs about 3,260 cycles on the ATmega328P, and the
//! fault-tolerant policy evaluates 80 of them per policy step. The table version costs
//! under a third of that (about 900): two float multiply-adds after an index taken from
//! the float's bits. Each interval's quadratic (in the position t ∈ [0, 1) within the interval)
//! interpolates tanh at the three Chebyshev nodes of the interval, in f64; its
//! coefficients are then rounded to `float`. Beyond 10, tanh(x) rounds to ±1 in `float`.
//! The error, measured against `tanh` in f64 and glibc's `tanhf` on the compiled C, is
//! reported by the export checks and in docs/RESULTS.md (about 3.2e-7; a cubic per 1/16
//! would be within 6.5e-8 but cost one multiply-add more, about 250 cycles, per call).

/// Table intervals per unit of x (the interval width is its inverse, exact in binary).
/// A power of two: the generated code forms STEPS_PER_UNIT · |x| by adding its log2 to the
/// exponent.
pub const STEPS_PER_UNIT: usize = 32;
/// |x| from which tanh is ±1.
pub const RANGE: usize = 10;
/// Coefficients per interval (a quadratic).
pub const COEFFICIENTS: usize = 3;

/// Below this |x| (the first interval, 1/STEPS_PER_UNIT) the generated code computes
/// x − x³/3 instead of the table (the series' next term, 2x⁵/15, is below 5e-9 there; the
/// table's quadratics are not odd, and near 0 their error would be a large part of x).
pub const FIRST: f32 = 1.0 / STEPS_PER_UNIT as f32;

/// The quadratic of every interval, `[c0, c1, c2]` with tanh((i + t) / STEPS_PER_UNIT) ≈
/// c0 + t (c1 + t c2).
/// The first interval's entry is there to keep the index simple; the code does not use it
/// (see [`FIRST`]).
pub fn table() -> Vec<[f64; COEFFICIENTS]> {
    (0..RANGE * STEPS_PER_UNIT)
        .map(interval_polynomial)
        .collect()
}

fn interval_polynomial(i: usize) -> [f64; COEFFICIENTS] {
    const N: usize = COEFFICIENTS;
    let h = 1.0 / STEPS_PER_UNIT as f64;
    // Chebyshev nodes of [0, 1].
    let nodes: [f64; N] = std::array::from_fn(|k| {
        0.5 - 0.5 * ((2 * k + 1) as f64 * std::f64::consts::PI / (2 * N) as f64).cos()
    });
    // Vandermonde system a · [1, t, t², ...] = tanh(x(t)), solved by Gaussian elimination.
    let mut m = [[0.0f64; N + 1]; N];
    for (row, &t) in m.iter_mut().zip(&nodes) {
        for (p, v) in row[..N].iter_mut().enumerate() {
            *v = t.powi(p as i32);
        }
        row[N] = ((i as f64 + t) * h).tanh();
    }
    for col in 0..N {
        let pivot = (col..N)
            .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
            .expect("rows remain");
        m.swap(col, pivot);
        let p = m[col];
        for (r, row) in m.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / p[col];
                for (x, y) in row[col..].iter_mut().zip(&p[col..]) {
                    *x -= f * y;
                }
            }
        }
    }
    std::array::from_fn(|k| m[k][N] / m[k][k])
}

/// The C evaluation of the table, in the order of operations of the generated code
/// (f32 Horner), for tests on the Rust side.
pub fn eval_f32(table: &[[f64; COEFFICIENTS]], x: f32) -> f32 {
    let a = x.abs();
    let r = if a.is_nan() {
        a
    } else if a >= RANGE as f32 {
        1.0
    } else if a < FIRST {
        a - a * (a * a) * (1.0 / 3.0)
    } else {
        let u = a * STEPS_PER_UNIT as f32;
        let i = u as usize;
        let t = u - i as f32;
        let c = table[i].map(|v| v as f32);
        c[0] + t * (c[1] + t * c[2])
    };
    if x.is_sign_negative() {
        -r
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_within_a_few_float_ulps_of_tanh() {
        let t = table();
        let mut worst: f64 = 0.0;
        for k in 0..=200_000 {
            let x = -11.0 + 22.0 * k as f64 / 200_000.0;
            let got = f64::from(eval_f32(&t, x as f32));
            let want = (f64::from(x as f32)).tanh();
            worst = worst.max((got - want).abs());
        }
        assert!(worst < 4e-7, "max error {worst:e}");
    }

    #[test]
    fn it_is_odd_and_saturates() {
        let t = table();
        for x in [0.1f32, 0.7, 2.3, 5.0, 9.99] {
            assert_eq!(eval_f32(&t, -x), -eval_f32(&t, x));
        }
        assert_eq!(eval_f32(&t, 0.0), 0.0);
        assert_eq!(eval_f32(&t, 10.0), 1.0);
        assert_eq!(eval_f32(&t, -1e30), -1.0);
        assert!(eval_f32(&t, f32::NAN).is_nan());
    }
}
