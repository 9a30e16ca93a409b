//! The generated C's tanh: a table of cubics, one per interval of 1/16 on [0, 10).
//!
//! `tanhf` from avr-libc costs about 3,100 cycles on the ATmega328P, and the
//! fault-tolerant policy evaluates 80 of them per policy step (a quarter of its time). The
//! table version costs about a third of that. Each interval's cubic (in the position
//! t ∈ [0, 1) within the interval) interpolates tanh at the four Chebyshev nodes of the
//! interval, in f64; its coefficients are then rounded to `float`. Beyond 10,
//! tanh(x) rounds to ±1 in `float`. The error, measured against `tanh` in f64 and glibc's
//! `tanhf` on the compiled C, is reported by the export checks and in docs/RESULTS.md.

/// Table intervals per unit of x (the interval width is its inverse, exact in binary).
/// A power of two: the generated code forms STEPS_PER_UNIT · |x| by adding its log2 to the
/// exponent.
pub const STEPS_PER_UNIT: usize = 16;
/// |x| from which tanh is ±1.
pub const RANGE: usize = 10;

/// Below this |x| (2^-12) tanh(x) rounds to x in `float`, and the generated code returns x.
pub const SMALL: f32 = 1.0 / 4096.0;

/// The cubic of every interval, `[c0, c1, c2, c3]` with tanh((i + t) / 16) ≈
/// c0 + t (c1 + t (c2 + t c3)).
/// The first interval's constant is set to 0 (it is about 2e-9 from the fit), so that
/// tanh(0) = 0 exactly.
pub fn table() -> Vec<[f64; 4]> {
    let mut t: Vec<[f64; 4]> = (0..RANGE * STEPS_PER_UNIT).map(interval_cubic).collect();
    t[0][0] = 0.0;
    t
}

fn interval_cubic(i: usize) -> [f64; 4] {
    let h = 1.0 / STEPS_PER_UNIT as f64;
    // Chebyshev nodes of [0, 1].
    let nodes: [f64; 4] = std::array::from_fn(|k| {
        0.5 - 0.5 * ((2 * k + 1) as f64 * std::f64::consts::PI / 8.0).cos()
    });
    // Vandermonde system a · [1, t, t², t³] = tanh(x(t)), solved by Gaussian elimination.
    let mut m = [[0.0f64; 5]; 4];
    for (row, &t) in m.iter_mut().zip(&nodes) {
        *row = [1.0, t, t * t, t * t * t, ((i as f64 + t) * h).tanh()];
    }
    for col in 0..4 {
        let pivot = (col..4)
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
    std::array::from_fn(|k| m[k][4] / m[k][k])
}

/// The C evaluation of the table, in the order of operations of the generated code
/// (f32 Horner), for tests on the Rust side.
pub fn eval_f32(table: &[[f64; 4]], x: f32) -> f32 {
    let a = x.abs();
    let r = if a.is_nan() {
        a
    } else if a >= RANGE as f32 {
        1.0
    } else if a < SMALL {
        a
    } else {
        let u = a * STEPS_PER_UNIT as f32;
        let i = u as usize;
        let t = u - i as f32;
        let c = table[i].map(|v| v as f32);
        c[0] + t * (c[1] + t * (c[2] + t * c[3]))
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
        assert!(worst < 2e-7, "max error {worst:e}");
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
