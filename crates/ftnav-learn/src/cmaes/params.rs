//! Strategy parameters (weights and learning rates) derived from n, λ and the mode.
//!
//! Defaults follow Hansen, "The CMA Evolution Strategy: A Tutorial" (2016),
//! Table 1, with positive recombination weights only (μ = ⌊λ/2⌋, c_m = 1,
//! α_cov = 2). Separable mode scales `c1` and `c_mu` by `(n + 2) / 3` as in
//! Ros & Hansen (2008).

use serde::Serialize;

use super::options::Mode;

/// The numbers that drive one CMA-ES run. All derived deterministically from
/// (n, λ, mode), so they are recomputed rather than stored on resume.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrategyParams {
    /// Search-space dimension n.
    pub dim: usize,
    /// Population size λ.
    pub lambda: usize,
    /// Number of parents μ = ⌊λ/2⌋.
    pub mu: usize,
    /// Recombination weights w_1 ≥ … ≥ w_μ > 0, summing to 1.
    pub weights: Vec<f64>,
    /// Variance-effective selection mass μ_eff = 1 / Σ w_i².
    pub mu_eff: f64,
    /// Learning rate of the step-size path, c_σ = (μ_eff + 2) / (n + μ_eff + 5).
    pub c_sigma: f64,
    /// Step-size damping d_σ = 1 + 2 max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ.
    pub d_sigma: f64,
    /// Learning rate of the covariance path, c_c = (4 + μ_eff/n) / (n + 4 + 2 μ_eff/n).
    pub c_c: f64,
    /// Rank-one learning rate c_1 = 2 / ((n + 1.3)² + μ_eff) (× (n+2)/3 in separable mode).
    pub c1: f64,
    /// Rank-μ learning rate c_μ = min(1 − c_1, 2 (μ_eff − 2 + 1/μ_eff) / ((n + 2)² + μ_eff))
    /// (the second term × (n+2)/3 in separable mode).
    pub c_mu: f64,
    /// E‖N(0, I)‖ ≈ √n (1 − 1/(4n) + 1/(21 n²)).
    pub chi_n: f64,
}

impl StrategyParams {
    /// Default parameters for dimension `dim ≥ 1`, population `lambda ≥ 2` and `mode`.
    pub fn new(dim: usize, lambda: usize, mode: Mode) -> Self {
        let n = dim as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();

        let c_sigma = (mu_eff + 2.0) / (n + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (n + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / n) / (n + 4.0 + 2.0 * mu_eff / n);
        let alpha_cov = 2.0;
        let scale = match mode {
            Mode::Full => 1.0,
            Mode::Separable => (n + 2.0) / 3.0,
        };
        let c1 = (scale * alpha_cov / ((n + 1.3).powi(2) + mu_eff)).min(1.0);
        let c_mu_raw = alpha_cov * (mu_eff - 2.0 + 1.0 / mu_eff)
            / ((n + 2.0).powi(2) + alpha_cov * mu_eff / 2.0);
        let c_mu = (scale * c_mu_raw).min(1.0 - c1);
        let chi_n = n.sqrt() * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
        Self {
            dim,
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c1,
            c_mu,
            chi_n,
        }
    }

    /// The tutorial's lazy eigendecomposition gap in generations,
    /// `max(1, ⌊1 / (10 n (c1 + c_mu))⌋)`.
    pub fn default_eigen_gap(&self) -> u64 {
        let gap = 1.0 / (10.0 * self.dim as f64 * (self.c1 + self.c_mu));
        if gap.is_finite() && gap >= 1.0 {
            gap.floor() as u64
        } else {
            1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1e-300)
    }

    #[test]
    fn weights_are_positive_decreasing_and_sum_to_one() {
        for lambda in [2, 3, 10, 16, 25] {
            let p = StrategyParams::new(10, lambda, Mode::Full);
            assert_eq!(p.mu, lambda / 2);
            assert_eq!(p.weights.len(), p.mu);
            assert!(close(p.weights.iter().sum::<f64>(), 1.0, 1e-14));
            assert!(p.weights.iter().all(|&w| w > 0.0));
            assert!(p.weights.windows(2).all(|w| w[0] > w[1]));
            assert!(p.mu_eff >= 1.0 && p.mu_eff <= p.mu as f64 + 1e-12);
        }
    }

    #[test]
    fn matches_tutorial_formulas_for_n10_lambda10() {
        // The tutorial formulas evaluated by hand for n = 10, λ = 10.
        let p = StrategyParams::new(10, 10, Mode::Full);
        assert!(
            close(p.mu_eff, 3.167_299_281_410_701_7, 1e-12),
            "{}",
            p.mu_eff
        );
        assert!(close(
            p.c_sigma,
            5.167_299_281_410_702 / 18.167_299_281_410_702,
            1e-12
        ));
        assert!(close(p.c1, 2.0 / (11.3f64.powi(2) + p.mu_eff), 1e-14));
        let cmu = 2.0 * (p.mu_eff - 2.0 + 1.0 / p.mu_eff) / (144.0 + p.mu_eff);
        assert!(close(p.c_mu, cmu, 1e-14));
        assert!(close(
            p.chi_n,
            10f64.sqrt() * (1.0 - 0.025 + 1.0 / 2100.0),
            1e-14
        ));
        assert_eq!(p.d_sigma, 1.0 + p.c_sigma);
    }

    #[test]
    fn separable_scales_learning_rates() {
        let full = StrategyParams::new(100, 16, Mode::Full);
        let sep = StrategyParams::new(100, 16, Mode::Separable);
        assert!(close(sep.c1, full.c1 * 34.0, 1e-14));
        assert!(close(sep.c_mu, full.c_mu * 34.0, 1e-14));
        assert_eq!(sep.c_sigma, full.c_sigma);
        assert_eq!(sep.c_c, full.c_c);
    }

    #[test]
    fn learning_rates_stay_in_unit_interval() {
        for dim in [1, 2, 3, 5, 10, 1122, 2500] {
            for mode in [Mode::Full, Mode::Separable] {
                let p = StrategyParams::new(dim, 16, mode);
                assert!(p.c1 > 0.0 && p.c_mu >= 0.0 && p.c1 + p.c_mu <= 1.0, "{p:?}");
                assert!(p.c_sigma > 0.0 && p.c_sigma < 1.0);
                assert!(p.c_c > 0.0 && p.c_c <= 1.0);
            }
        }
    }

    #[test]
    fn eigen_gap_grows_with_dimension() {
        let small = StrategyParams::new(10, 10, Mode::Full).default_eigen_gap();
        let big = StrategyParams::new(1122, 16, Mode::Full).default_eigen_gap();
        assert!(small >= 1 && big > small, "{small} {big}");
    }
}
