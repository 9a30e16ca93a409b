//! User-facing configuration of the optimiser and its validation.

use ftnav_sim::names::{by_name, UnknownName};
use serde::{Deserialize, Serialize};
use std::str::FromStr;

use super::error::CmaesError;

/// Shape of the covariance matrix the optimiser adapts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// sep-CMA-ES (Ros & Hansen 2008): a diagonal covariance, O(n λ) time and
    /// O(n) memory per generation, learning rates `c1`, `c_mu` scaled by
    /// `(n + 2) / 3`. The default, meant for neural-network weights.
    #[default]
    Separable,
    /// Full covariance matrix with rank-one and rank-μ updates and a lazy
    /// eigendecomposition (the tutorial's algorithm). O(n² λ) time and O(n²)
    /// memory per generation plus an O(n³) eigendecomposition every few
    /// generations.
    Full,
}

impl Mode {
    /// Both modes, the default first.
    pub const ALL: [Mode; 2] = [Mode::Separable, Mode::Full];

    /// The modes' short names (on the command line: `sep`, `full`), in [`Mode::ALL`]
    /// order.
    pub const NAMES: [&'static str; 2] = ["sep", "full"];

    /// The mode's short name.
    pub fn name(self) -> &'static str {
        Mode::NAMES[self as usize]
    }
}

impl FromStr for Mode {
    type Err = UnknownName;

    /// The mode of a short name in [`Mode::NAMES`].
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        by_name("optimizer", &Mode::NAMES, &Mode::ALL, name)
    }
}

/// Options of one CMA-ES run. Build with [`CmaesOptions::new`] and struct-update
/// syntax, then hand to [`Cmaes::new`](super::Cmaes::new), which validates them.
///
/// ```
/// use ftnav_learn::cmaes::{CmaesOptions, Mode};
/// let opts = CmaesOptions { mode: Mode::Full, seed: 7, ..CmaesOptions::new(10) };
/// assert_eq!(opts.sigma0, 0.1);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmaesOptions {
    /// Search-space dimension n (≥ 1). No default: [`CmaesOptions::new`] takes it.
    pub dim: usize,
    /// Covariance model. Default: [`Mode::Separable`].
    pub mode: Mode,
    /// Initial step size σ0 (> 0, finite). Default: 0.1, the paper's value for
    /// network weights.
    pub sigma0: f64,
    /// Population size λ (≥ 2). Default: `None`, meaning the tutorial's
    /// `4 + ⌊3 ln n⌋`; the paper's training uses `Some(16)`.
    pub population: Option<usize>,
    /// Seed of the ChaCha8 generator that draws every sample. Default: 0.
    pub seed: u64,
    /// Stop after this many generations. Default: `None` (no limit).
    pub max_generations: Option<u64>,
    /// Stop after this many fitness evaluations. Default: `None` (no limit).
    pub max_evaluations: Option<u64>,
    /// Stop once the best fitness is ≤ this value (finite). Default: `None`.
    pub target_fitness: Option<f64>,
    /// Stop when the range of the best fitness over the last
    /// `10 + ⌈30 n / λ⌉` generations and of the current generation's values is
    /// below this (≥ 0). Default: 1e-12.
    pub tol_fun: f64,
    /// Stop when σ·|p_c,i| and σ·√C_ii are below this for every i (≥ 0).
    /// Default: 1e-11.
    pub tol_x: f64,
    /// Stop when the condition number of C exceeds this (> 1). Default: 1e14.
    pub max_condition: f64,
    /// Full mode only: generations between two eigendecompositions (≥ 1).
    /// Default: `None`, meaning the tutorial's `max(1, ⌊1 / (10 n (c1 + c_mu))⌋)`.
    pub eigen_gap: Option<u64>,
    /// Initial standard deviation of each coordinate relative to σ0 (pycma's
    /// `CMA_stds`): the run starts with C = diag(s²) instead of I, so
    /// coordinate i is first sampled with standard deviation σ0·s_i. Length
    /// `dim`, every value finite and > 0. Default: `None` (C = I).
    #[serde(default)]
    pub initial_stds: Option<Vec<f64>>,
    /// Mirrored sampling with pairwise selection (Auger, Brockhoff & Hansen 2011):
    /// candidates come in pairs m ± σ y, and only the better of each pair can be
    /// selected (μ = λ/2, so exactly the pair winners are recombined, best first).
    /// Under common random numbers the two members of a pair see the same noise, so
    /// their comparison is a low-noise directional test. Needs an even λ. Default: false.
    #[serde(default)]
    pub mirrored: bool,
}

impl CmaesOptions {
    /// Default options for an `dim`-dimensional problem (see each field's doc).
    pub fn new(dim: usize) -> Self {
        Self {
            dim,
            mode: Mode::Separable,
            sigma0: 0.1,
            population: None,
            seed: 0,
            max_generations: None,
            max_evaluations: None,
            target_fitness: None,
            tol_fun: 1e-12,
            tol_x: 1e-11,
            max_condition: 1e14,
            eigen_gap: None,
            initial_stds: None,
            mirrored: false,
        }
    }

    /// The population size λ in effect: `population`, or `4 + ⌊3 ln n⌋`.
    pub fn lambda(&self) -> usize {
        self.population.unwrap_or_else(|| default_lambda(self.dim))
    }

    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), CmaesError> {
        let bad = |field: &'static str, reason: &str| {
            Err(CmaesError::InvalidOption {
                field,
                reason: reason.to_owned(),
            })
        };
        if self.dim == 0 {
            return bad("dim", "must be at least 1");
        }
        if !(self.sigma0.is_finite() && self.sigma0 > 0.0) {
            return bad("sigma0", "must be finite and > 0");
        }
        if matches!(self.population, Some(l) if l < 2) {
            return bad("population", "must be at least 2");
        }
        if matches!(self.target_fitness, Some(t) if !t.is_finite()) {
            return bad("target_fitness", "must be finite");
        }
        if !(self.tol_fun.is_finite() && self.tol_fun >= 0.0) {
            return bad("tol_fun", "must be finite and >= 0");
        }
        if !(self.tol_x.is_finite() && self.tol_x >= 0.0) {
            return bad("tol_x", "must be finite and >= 0");
        }
        if self.max_condition.is_nan() || self.max_condition <= 1.0 {
            return bad("max_condition", "must be > 1 (infinity disables the check)");
        }
        if self.eigen_gap == Some(0) {
            return bad("eigen_gap", "must be at least 1");
        }
        if self.mirrored && self.lambda() % 2 == 1 {
            return bad("population", "must be even with mirrored sampling");
        }
        if let Some(s) = &self.initial_stds {
            if s.len() != self.dim {
                return bad("initial_stds", "must have one value per dimension");
            }
            if s.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return bad("initial_stds", "every value must be finite and > 0");
            }
        }
        if self.mode == Mode::Full && self.dim.checked_mul(self.dim).is_none() {
            return bad("dim", "too large for a full covariance matrix");
        }
        Ok(())
    }
}

/// The tutorial's default population size `4 + ⌊3 ln n⌋`.
pub fn default_lambda(dim: usize) -> usize {
    4 + (3.0 * (dim.max(1) as f64).ln()).floor() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(opts: &CmaesOptions) -> &'static str {
        match opts.validate() {
            Err(CmaesError::InvalidOption { field, .. }) => field,
            other => panic!("expected an invalid option, got {other:?}"),
        }
    }

    #[test]
    fn defaults_are_valid() {
        assert_eq!(CmaesOptions::new(1).validate(), Ok(()));
        assert_eq!(CmaesOptions::new(2500).validate(), Ok(()));
    }

    #[test]
    fn each_invalid_value_names_its_field() {
        let base = CmaesOptions::new(10);
        let cases: Vec<(CmaesOptions, &str)> = vec![
            (
                CmaesOptions {
                    dim: 0,
                    ..base.clone()
                },
                "dim",
            ),
            (
                CmaesOptions {
                    sigma0: 0.0,
                    ..base.clone()
                },
                "sigma0",
            ),
            (
                CmaesOptions {
                    sigma0: -1.0,
                    ..base.clone()
                },
                "sigma0",
            ),
            (
                CmaesOptions {
                    sigma0: f64::NAN,
                    ..base.clone()
                },
                "sigma0",
            ),
            (
                CmaesOptions {
                    sigma0: f64::INFINITY,
                    ..base.clone()
                },
                "sigma0",
            ),
            (
                CmaesOptions {
                    population: Some(1),
                    ..base.clone()
                },
                "population",
            ),
            (
                CmaesOptions {
                    target_fitness: Some(f64::NAN),
                    ..base.clone()
                },
                "target_fitness",
            ),
            (
                CmaesOptions {
                    tol_fun: -1.0,
                    ..base.clone()
                },
                "tol_fun",
            ),
            (
                CmaesOptions {
                    tol_x: f64::NAN,
                    ..base.clone()
                },
                "tol_x",
            ),
            (
                CmaesOptions {
                    max_condition: 1.0,
                    ..base.clone()
                },
                "max_condition",
            ),
            (
                CmaesOptions {
                    max_condition: f64::NAN,
                    ..base.clone()
                },
                "max_condition",
            ),
            (
                CmaesOptions {
                    eigen_gap: Some(0),
                    ..base.clone()
                },
                "eigen_gap",
            ),
        ];
        for (opts, field) in &cases {
            assert_eq!(field_of(opts), *field, "{opts:?}");
            let msg = opts.validate().unwrap_err().to_string();
            assert!(msg.contains(field), "message `{msg}` should name `{field}`");
        }
    }

    #[test]
    fn default_lambda_matches_tutorial() {
        assert_eq!(default_lambda(1), 4);
        assert_eq!(default_lambda(10), 10);
        assert_eq!(default_lambda(1122), 25);
        assert_eq!(CmaesOptions::new(10).lambda(), 10);
        let opts = CmaesOptions {
            population: Some(16),
            ..CmaesOptions::new(10)
        };
        assert_eq!(opts.lambda(), 16);
    }

    #[test]
    fn options_round_trip_through_json() {
        let opts = CmaesOptions {
            mode: Mode::Full,
            population: Some(16),
            target_fitness: Some(-3.5),
            ..CmaesOptions::new(7)
        };
        let json = serde_json::to_string(&opts).unwrap();
        assert!(json.contains("\"full\""));
        let back: CmaesOptions = serde_json::from_str(&json).unwrap();
        assert_eq!(back, opts);
    }
}
