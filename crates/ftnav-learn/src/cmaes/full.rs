//! Full covariance: sampling y = B D z for the whole population as one matrix
//! product, the in-place rank-one + rank-μ update of the lower triangle of C,
//! and the lazy eigendecomposition C = B D² Bᵀ.
//!
//! Only the lower triangle of C (column-major, n × n storage) is ever written
//! or read, so C is exactly symmetric by construction; faer's self-adjoint
//! eigensolver reads the lower triangle too. All faer calls use `Par::Seq`, so
//! results do not depend on the thread count (faer picks SIMD kernels at run
//! time, so bit-identity is guaranteed on one machine, not across CPU families).

use faer::diag::DiagMut;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::{Accum, MatMut, MatRef, Par};
use serde::{Deserialize, Serialize};

use super::sep::min_max;

/// Eigenvalues below `max eigenvalue × EIGEN_FLOOR` are clamped to that value
/// before taking square roots (guards against round-off making C indefinite).
const EIGEN_FLOOR: f64 = 1e-20;

/// Full covariance matrix with its last eigendecomposition.
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct FullCovariance {
    /// Dimension n.
    n: usize,
    /// C, column-major n × n; only the lower triangle (i ≥ j) is meaningful.
    /// Serialized as the packed lower triangle, column by column.
    #[serde(with = "packed_lower")]
    c: Vec<f64>,
    /// Eigenvectors B (column-major n × n) of C at `eigen_generation`.
    b: Vec<f64>,
    /// Axis lengths D = √eigenvalues, matching the columns of `b`.
    d: Vec<f64>,
    /// Generation at which `b` and `d` were computed.
    eigen_generation: u64,
    /// Buffers reused across generations; rebuilt after deserialization.
    #[serde(skip)]
    scratch: Option<Scratch>,
}

/// Per-run work memory of full mode (never serialized).
struct Scratch {
    /// D z for the whole population (n × λ).
    dz: Vec<f64>,
    /// Eigenvector output, swapped with `b` on success.
    b_new: Vec<f64>,
    /// Eigenvalue output.
    eig: Vec<f64>,
    /// [c1 p_c, coef_k y_k] of the covariance update, n × (μ + 1).
    scaled: Vec<f64>,
    /// [p_c, y_k] of the covariance update, n × (μ + 1).
    plain: Vec<f64>,
    /// Work memory of the eigensolver.
    mem: MemBuffer,
}

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scratch")
            .field("dz_len", &self.dz.len())
            .finish_non_exhaustive()
    }
}

impl Scratch {
    /// The scratch in `slot`, built on first use.
    fn ensure(slot: &mut Option<Scratch>, n: usize) -> &mut Scratch {
        slot.get_or_insert_with(|| Scratch::new(n))
    }

    fn new(n: usize) -> Self {
        let req = evd::self_adjoint_evd_scratch::<f64>(
            n,
            ComputeEigenvectors::Yes,
            Par::Seq,
            Default::default(),
        );
        Self {
            dz: Vec::new(),
            b_new: vec![0.0; n * n],
            eig: vec![0.0; n],
            scaled: Vec::new(),
            plain: Vec::new(),
            mem: MemBuffer::new(req),
        }
    }
}

impl FullCovariance {
    /// C = B = I, D = 1.
    pub(crate) fn identity(n: usize) -> Self {
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            c[i * n + i] = 1.0;
        }
        Self {
            n,
            b: c.clone(),
            c,
            d: vec![1.0; n],
            eigen_generation: 0,
            scratch: None,
        }
    }

    /// C = diag(s²) for standard deviations `s`: B = I, D = s.
    pub(crate) fn diagonal(s: &[f64]) -> Self {
        let mut cov = Self::identity(s.len());
        let n = cov.n;
        for (i, v) in s.iter().enumerate() {
            cov.c[i * n + i] = v * v;
        }
        cov.d.copy_from_slice(s);
        cov
    }

    /// Checks that a deserialized state is consistent.
    pub(crate) fn check(&self, n: usize) -> Result<(), String> {
        if self.n != n || self.c.len() != n * n || self.b.len() != n * n || self.d.len() != n {
            return Err(format!("full covariance does not have dimension {n}"));
        }
        if self.d.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err("full covariance has a non-positive or non-finite axis length".into());
        }
        Ok(())
    }

    /// Generation of the last eigendecomposition.
    pub(crate) fn eigen_generation(&self) -> u64 {
        self.eigen_generation
    }

    /// Y = B D Z for the whole population (columns of length n in `z`, `y`).
    pub(crate) fn sample(&mut self, z: &[f64], y: &mut [f64]) {
        let n = self.n;
        let lambda = z.len() / n;
        let s = Scratch::ensure(&mut self.scratch, n);
        s.dz.resize(n * lambda, 0.0);
        for (dzk, zk) in s.dz.chunks_exact_mut(n).zip(z.chunks_exact(n)) {
            for ((o, zi), di) in dzk.iter_mut().zip(zk).zip(&self.d) {
                *o = di * zi;
            }
        }
        let dz = MatRef::from_column_major_slice(&s.dz, n, lambda);
        let b = MatRef::from_column_major_slice(&self.b, n, n);
        let out = MatMut::from_column_major_slice_mut(y, n, lambda);
        matmul(out, Accum::Replace, b, dz, 1.0, Par::Seq);
    }

    /// C^{-1/2} ⟨y⟩_w = B ⟨z⟩_w (exact in real arithmetic because y = B D z
    /// with the current B, D).
    pub(crate) fn whiten(&self, zw: &[f64], out: &mut [f64]) {
        let n = self.n;
        let b = MatRef::from_column_major_slice(&self.b, n, n);
        let v = MatRef::from_column_major_slice(zw, n, 1);
        let o = MatMut::from_column_major_slice_mut(out, n, 1);
        matmul(o, Accum::Replace, b, v, 1.0, Par::Seq);
    }

    /// Lower triangle of C ← a C + c1 p_c p_cᵀ + Σ_k coef_k y_k y_kᵀ, in place.
    /// `selected` holds (c_mu w_k, candidate index) pairs. The sum of outer
    /// products is one lower-triangular product V Uᵀ with V = [c1 p_c, coef_k y_k]
    /// and U = [p_c, y_k], n × (μ + 1).
    pub(crate) fn update(
        &mut self,
        a: f64,
        c1: f64,
        pc: &[f64],
        selected: &[(f64, usize)],
        y: &[f64],
    ) {
        let n = self.n;
        let s = Scratch::ensure(&mut self.scratch, n);
        let cols = selected.len() + 1;
        s.scaled.resize(n * cols, 0.0);
        s.plain.resize(n * cols, 0.0);
        let sources = std::iter::once((c1, pc)).chain(
            selected
                .iter()
                .map(|&(coef, k)| (coef, &y[k * n..(k + 1) * n])),
        );
        for ((coef, src), (v, u)) in sources.zip(
            s.scaled
                .chunks_exact_mut(n)
                .zip(s.plain.chunks_exact_mut(n)),
        ) {
            u.copy_from_slice(src);
            for (vi, si) in v.iter_mut().zip(src) {
                *vi = coef * si;
            }
        }
        for (j, column) in self.c.chunks_exact_mut(n).enumerate() {
            for ci in &mut column[j..] {
                *ci *= a;
            }
        }
        let dst = MatMut::from_column_major_slice_mut(&mut self.c, n, n);
        let lhs = MatRef::from_column_major_slice(&s.scaled, n, cols);
        let rhs = MatRef::from_column_major_slice(&s.plain, n, cols).transpose();
        triangular::matmul(
            dst,
            BlockStructure::TriangularLower,
            Accum::Add,
            lhs,
            BlockStructure::Rectangular,
            rhs,
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
    }

    /// Recomputes B and D from C. On failure B and D are left unchanged.
    pub(crate) fn decompose(&mut self, generation: u64) -> Result<(), &'static str> {
        let n = self.n;
        let s = Scratch::ensure(&mut self.scratch, n);
        let a = MatRef::from_column_major_slice(&self.c, n, n);
        let u = MatMut::from_column_major_slice_mut(&mut s.b_new, n, n);
        let stack = MemStack::new(&mut s.mem);
        evd::self_adjoint_evd(
            a,
            DiagMut::from_slice_mut(&mut s.eig),
            Some(u),
            Par::Seq,
            stack,
            Default::default(),
        )
        .map_err(|_| "the eigensolver did not converge")?;
        let (_, top) = min_max(&s.eig);
        if !(top.is_finite() && top > 0.0) || s.eig.iter().any(|e| e.is_nan()) {
            return Err("the spectrum is not positive and finite");
        }
        let floor = top * EIGEN_FLOOR;
        for (di, &e) in self.d.iter_mut().zip(&s.eig) {
            *di = e.max(floor).sqrt();
        }
        std::mem::swap(&mut self.b, &mut s.b_new);
        self.eigen_generation = generation;
        Ok(())
    }

    /// Diagonal element C_ii of the current C.
    pub(crate) fn variance(&self, i: usize) -> f64 {
        self.c[i * self.n + i]
    }

    /// (min, max) of the axis lengths D of the last decomposition.
    pub(crate) fn axis_range(&self) -> (f64, f64) {
        min_max(&self.d)
    }
}

/// Serde helpers storing an n × n column-major matrix as its packed lower
/// triangle (n (n + 1) / 2 numbers); the upper triangle comes back as zeros.
mod packed_lower {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer, Serializer};

    pub(super) fn serialize<S: Serializer>(c: &[f64], ser: S) -> Result<S::Ok, S::Error> {
        let n = side(c.len() as u128, 1.0, |m| m * m).unwrap_or(0);
        ser.collect_seq((0..n).flat_map(|j| c[j * n + j..(j + 1) * n].iter()))
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(de: D) -> Result<Vec<f64>, D::Error> {
        let packed = Vec::<f64>::deserialize(de)?;
        let n = side(packed.len() as u128, 2.0, |m| m * (m + 1) / 2).ok_or_else(|| {
            D::Error::custom("packed covariance length is not a triangular number")
        })?;
        let mut c = vec![0.0; n * n];
        let mut rest = packed.as_slice();
        for j in 0..n {
            let (col, tail) = rest.split_at(n - j);
            c[j * n + j..(j + 1) * n].copy_from_slice(col);
            rest = tail;
        }
        Ok(c)
    }

    /// The m with `size(m) == len`, if any, where `size(m) ≈ m² / scale`.
    fn side(len: u128, scale: f64, size: impl Fn(u128) -> u128) -> Option<usize> {
        let guess = (scale * len as f64).sqrt() as u128;
        (guess.saturating_sub(2)..=guess + 2)
            .find(|&m| size(m) == len)
            .and_then(|m| usize::try_from(m).ok())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lower(c: &FullCovariance, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        c.c[j * c.n + i]
    }

    #[test]
    fn update_matches_dense_formula_on_lower_triangle() {
        let n = 3;
        let mut cov = FullCovariance::identity(n);
        let pc = [1.0, -2.0, 0.5];
        let y = [1.0, 2.0, 3.0, -1.0, 0.0, 4.0];
        let sel = [(0.2, 1), (0.3, 0)];
        cov.update(0.5, 0.1, &pc, &sel, &y);
        for i in 0..n {
            for j in 0..n {
                let eye = if i == j { 1.0 } else { 0.0 };
                let mut want = 0.5 * eye + 0.1 * pc[i] * pc[j];
                for &(coef, k) in &sel {
                    want += coef * y[k * n + i] * y[k * n + j];
                }
                assert!((lower(&cov, i, j) - want).abs() < 1e-15, "({i},{j})");
            }
        }
        // The upper triangle is never written.
        assert_eq!(cov.c[n], 0.0);
    }

    #[test]
    fn decomposition_reproduces_c_and_sampling_uses_it() {
        let n = 4;
        let mut cov = FullCovariance::identity(n);
        let pc = [1.0, -2.0, 0.5, 3.0];
        let y = [1.0, 2.0, 3.0, -1.0, 0.0, 4.0, 1.0, 1.0];
        cov.update(0.7, 0.2, &pc, &[(0.1, 0), (0.05, 1)], &y);
        cov.decompose(5).unwrap();
        assert_eq!(cov.eigen_generation(), 5);
        // B D² Bᵀ == C.
        for i in 0..n {
            for j in 0..n {
                let v: f64 = (0..n)
                    .map(|k| cov.b[k * n + i] * cov.d[k] * cov.d[k] * cov.b[k * n + j])
                    .sum();
                assert!((v - lower(&cov, i, j)).abs() < 1e-12, "({i},{j}) {v}");
            }
        }
        // Sampling of unit vectors returns the columns of B D.
        let mut z = vec![0.0; n * 2];
        z[0] = 1.0;
        z[n + 3] = 1.0;
        let mut out = vec![0.0; n * 2];
        cov.sample(&z, &mut out);
        for i in 0..n {
            assert!((out[i] - cov.b[i] * cov.d[0]).abs() < 1e-14);
            assert!((out[n + i] - cov.b[3 * n + i] * cov.d[3]).abs() < 1e-14);
        }
        // Whitening B z.
        let mut w = vec![0.0; n];
        cov.whiten(&z[n..], &mut w);
        for (wi, bi) in w.iter().zip(&cov.b[3 * n..]) {
            assert!((wi - bi).abs() < 1e-15);
        }
    }

    #[test]
    fn packed_serialization_round_trips_lower_triangle() {
        let n = 5;
        let mut cov = FullCovariance::identity(n);
        let pc: Vec<f64> = (0..n).map(|i| i as f64 * 0.3 - 0.4).collect();
        cov.update(0.9, 0.05, &pc, &[], &[]);
        let json = serde_json::to_string(&cov).unwrap();
        let back: FullCovariance = serde_json::from_str(&json).unwrap();
        for j in 0..n {
            for i in j..n {
                assert_eq!(back.c[j * n + i].to_bits(), cov.c[j * n + i].to_bits());
            }
        }
        assert_eq!(back.b, cov.b);
        assert!(back.check(n).is_ok());
        assert!(back.check(n + 1).is_err());
    }

    #[test]
    fn decompose_rejects_zero_matrix() {
        let mut cov = FullCovariance::identity(3);
        cov.update(0.0, 0.0, &[0.0; 3], &[], &[]);
        assert!(cov.decompose(1).is_err());
        // B and D untouched.
        assert_eq!(cov.d, vec![1.0; 3]);
    }
}
