//! Separable (diagonal) covariance: sampling and update of sep-CMA-ES
//! (Ros & Hansen 2008). Everything is O(n λ) per generation and plain scalar
//! Rust, so results are bit-identical on every machine.

use serde::{Deserialize, Serialize};

/// Diagonal covariance C = diag(c), with the standard deviations d = √c kept
/// in step (the diagonal analogue of C = B D² Bᵀ with B = I).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SepCovariance {
    /// Variances c_i (the diagonal of C).
    c: Vec<f64>,
    /// Standard deviations d_i = √c_i, used for sampling.
    d: Vec<f64>,
}

impl SepCovariance {
    /// C = I.
    pub(crate) fn identity(n: usize) -> Self {
        Self {
            c: vec![1.0; n],
            d: vec![1.0; n],
        }
    }

    /// C = diag(s²) for standard deviations `s`.
    pub(crate) fn diagonal(s: &[f64]) -> Self {
        Self {
            c: s.iter().map(|v| v * v).collect(),
            d: s.to_vec(),
        }
    }

    /// Dimension n.
    pub(crate) fn dim(&self) -> usize {
        self.c.len()
    }

    /// Checks that a deserialized state is consistent.
    pub(crate) fn check(&self, n: usize) -> Result<(), String> {
        if self.c.len() != n || self.d.len() != n {
            return Err(format!(
                "separable covariance of length {} / {}, expected {n}",
                self.c.len(),
                self.d.len()
            ));
        }
        if self.c.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err("separable covariance has a negative or non-finite variance".into());
        }
        Ok(())
    }

    /// y_k = D z_k for every candidate (rows of length n in `z` and `y`).
    pub(crate) fn sample(&self, z: &[f64], y: &mut [f64]) {
        let n = self.dim();
        for (zk, yk) in z.chunks_exact(n).zip(y.chunks_exact_mut(n)) {
            for ((yi, zi), di) in yk.iter_mut().zip(zk).zip(&self.d) {
                *yi = di * zi;
            }
        }
    }

    /// C^{-1/2} ⟨y⟩_w, which equals ⟨z⟩_w because y = D z with the current D.
    pub(crate) fn whiten(&self, zw: &[f64], out: &mut [f64]) {
        out.copy_from_slice(zw);
    }

    /// c_i ← a c_i + c1 p_c,i² + Σ_k coef_k y_k,i², then d = √c.
    /// `selected` holds (c_mu w_k, candidate index) pairs.
    pub(crate) fn update(
        &mut self,
        a: f64,
        c1: f64,
        pc: &[f64],
        selected: &[(f64, usize)],
        y: &[f64],
    ) {
        let n = self.dim();
        for (ci, p) in self.c.iter_mut().zip(pc) {
            *ci = a * *ci + c1 * p * p;
        }
        for &(coef, k) in selected {
            let yk = &y[k * n..(k + 1) * n];
            for (ci, v) in self.c.iter_mut().zip(yk) {
                *ci += coef * v * v;
            }
        }
        for (di, ci) in self.d.iter_mut().zip(&self.c) {
            *di = ci.sqrt();
        }
    }

    /// Diagonal element C_ii.
    pub(crate) fn variance(&self, i: usize) -> f64 {
        self.c[i]
    }

    /// (min, max) of the axis lengths d_i.
    pub(crate) fn axis_range(&self) -> (f64, f64) {
        min_max(&self.d)
    }
}

/// (min, max) of a non-empty slice; NaN propagates as (NaN, NaN) via `f64::min/max` rules.
pub(crate) fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_scales_by_standard_deviation() {
        let mut cov = SepCovariance::identity(2);
        cov.c = vec![4.0, 9.0];
        cov.d = vec![2.0, 3.0];
        let z = [1.0, 1.0, -0.5, 2.0];
        let mut y = [0.0; 4];
        cov.sample(&z, &mut y);
        assert_eq!(y, [2.0, 3.0, -1.0, 6.0]);
    }

    #[test]
    fn update_is_the_diagonal_of_the_full_update() {
        let mut cov = SepCovariance::identity(3);
        let pc = [1.0, -2.0, 0.5];
        let y = [1.0, 2.0, 3.0, -1.0, 0.0, 4.0];
        cov.update(0.5, 0.1, &pc, &[(0.2, 1), (0.3, 0)], &y);
        let expect = [
            0.5 + 0.1 * 1.0 + 0.2 * 1.0 + 0.3 * 1.0,
            0.5 + 0.1 * 4.0 + 0.0 + 0.3 * 4.0,
            0.5 + 0.1 * 0.25 + 0.2 * 16.0 + 0.3 * 9.0,
        ];
        for (i, want) in expect.iter().enumerate() {
            assert!((cov.variance(i) - want).abs() < 1e-15);
            assert_eq!(cov.d[i], want.sqrt());
        }
        let (lo, hi) = cov.axis_range();
        assert_eq!((lo, hi), (expect[0].sqrt(), expect[2].sqrt()));
    }

    #[test]
    fn check_rejects_wrong_lengths_and_negative_variances() {
        let cov = SepCovariance::identity(3);
        assert!(cov.check(3).is_ok());
        assert!(cov.check(4).is_err());
        let bad = SepCovariance {
            c: vec![1.0, -1.0, 1.0],
            d: vec![1.0; 3],
        };
        assert!(bad.check(3).is_err());
    }
}
