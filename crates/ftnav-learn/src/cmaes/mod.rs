//! CMA-ES with an ask/tell interface, separable and full-covariance modes and
//! a serializable state that resumes bit-exactly.
//!
//! The optimiser **minimises**: [`Cmaes::tell`] ranks candidates by ascending
//! fitness, so to maximise a return pass its negation.
//!
//! ```
//! use ftnav_learn::cmaes::{Cmaes, CmaesOptions, Mode, Termination};
//! let opts = CmaesOptions { mode: Mode::Full, sigma0: 0.5, target_fitness: Some(1e-10), ..CmaesOptions::new(4) };
//! let mut es = Cmaes::new(opts, &[1.0; 4])?;
//! let n = es.dim();
//! let mut fitness = vec![0.0; es.lambda()];
//! while es.termination().is_none() {
//!     let population = es.ask(); // λ rows of length n
//!     for (f, x) in fitness.iter_mut().zip(population.chunks_exact(n)) {
//!         *f = x.iter().map(|v| v * v).sum();
//!     }
//!     es.tell(&fitness)?;
//! }
//! assert_eq!(es.termination(), Some(Termination::TargetFitness));
//! let (_best_x, best_f) = es.best().expect("at least one generation was told");
//! assert!(best_f <= 1e-10);
//! # Ok::<(), ftnav_learn::cmaes::CmaesError>(())
//! ```
//!
//! Which file holds which phase:
//!
//! | file | phase |
//! |---|---|
//! | `options.rs` | [`CmaesOptions`], [`Mode`], validation |
//! | `params.rs` | [`StrategyParams`]: weights and learning rates (Hansen's 2016 tutorial) |
//! | `rng.rs` | ChaCha8 random source and its exact save/restore |
//! | `mod.rs` | [`Cmaes`]: sampling (`ask`), selection, recombination, paths, step size (`tell`) |
//! | `sep.rs` | diagonal covariance: sampling and update (sep-CMA-ES, Ros & Hansen 2008) |
//! | `full.rs` | full covariance: y = B D z, in-place rank-one + rank-μ update, lazy eigendecomposition |
//! | `termination.rs` | [`Termination`] criteria and fitness history |
//! | `state.rs` | serde of the whole state, resume |
//! | [`timing`] | [`timing::seconds_per_generation`], the optimizer cost reported by `ftnav bench` (a user of [`Cmaes`], not re-exported) |
//! | `error.rs` | [`CmaesError`] |
//!
//! Deviations from the tutorial: positive recombination weights only (no
//! active CMA), c_m = 1, no bounds or restarts; eigenvalues below 1e-20 × the
//! largest are clamped before taking square roots. Options beyond it: initial
//! per-coordinate scales ([`CmaesOptions::initial_stds`], pycma's `CMA_stds`)
//! and mirrored sampling with pairwise selection ([`CmaesOptions::mirrored`]).

mod error;
mod full;
mod options;
mod params;
mod rng;
mod sep;
mod state;
mod termination;
pub mod timing;

#[cfg(test)]
mod tests;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub use error::CmaesError;
pub use options::{default_lambda, CmaesOptions, Mode};
pub use params::StrategyParams;
pub use termination::Termination;

use full::FullCovariance;
use rng::{fill_standard_normal, RngState};
use sep::SepCovariance;
use termination::FitnessHistory;

/// A CMA-ES optimiser (minimisation). See the [module docs](self) for a full loop.
///
/// One generation is `ask()` → evaluate the λ candidates → `tell(&fitness)`.
/// A second phase (fine-tuning) is a new optimiser: [`Cmaes::fine_tune`] or
/// [`Cmaes::new`] with another `x0` and `sigma0`.
#[derive(Debug)]
pub struct Cmaes {
    /// Everything that is serialized.
    core: Core,
    /// Derived from the options; recomputed on resume.
    params: StrategyParams,
    /// Generations between eigendecompositions (full mode).
    eigen_gap: u64,
    /// The live random generator.
    rng: ChaCha8Rng,
    /// Generator state before the pending population was drawn.
    sample_start: RngState,
    /// Buffers reused every generation (never serialized).
    work: Work,
}

/// The serialized part of the state.
#[derive(Debug, Serialize, Deserialize)]
struct Core {
    options: CmaesOptions,
    mean: Vec<f64>,
    sigma: f64,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    generation: u64,
    evaluations: u64,
    best: Option<Best>,
    /// A population was drawn by `ask` and awaits `tell`.
    pending: bool,
    history: FitnessHistory,
    cov: Covariance,
}

/// Best candidate seen so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Best {
    x: Vec<f64>,
    fitness: f64,
}

/// The covariance model of either mode.
#[derive(Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Covariance {
    Separable(SepCovariance),
    Full(FullCovariance),
}

/// Per-generation buffers, all allocated once.
#[derive(Debug)]
struct Work {
    /// z_k ~ N(0, I), λ rows of length n.
    z: Vec<f64>,
    /// y_k = B D z_k.
    y: Vec<f64>,
    /// x_k = m + σ y_k, what `ask` returns.
    x: Vec<f64>,
    /// Candidate indices sorted by fitness.
    order: Vec<usize>,
    /// (c_mu w_i, candidate) for the μ best.
    selected: Vec<(f64, usize)>,
    /// ⟨z⟩_w.
    zw: Vec<f64>,
    /// ⟨y⟩_w.
    yw: Vec<f64>,
    /// C^{-1/2} ⟨y⟩_w.
    whitened: Vec<f64>,
}

impl Work {
    fn new(n: usize, lambda: usize, mu: usize) -> Self {
        Self {
            z: vec![0.0; n * lambda],
            y: vec![0.0; n * lambda],
            x: vec![0.0; n * lambda],
            order: (0..lambda).collect(),
            selected: Vec::with_capacity(mu),
            zw: vec![0.0; n],
            yw: vec![0.0; n],
            whitened: vec![0.0; n],
        }
    }
}

impl Cmaes {
    /// Validates `options` and starts a run at mean `x0` (length `dim`, finite)
    /// with step size `sigma0` and C = I (or diag(s²) with
    /// [`CmaesOptions::initial_stds`]).
    pub fn new(options: CmaesOptions, x0: &[f64]) -> Result<Self, CmaesError> {
        options.validate()?;
        let n = options.dim;
        if x0.len() != n {
            return Err(CmaesError::LengthMismatch {
                what: "x0",
                expected: n,
                got: x0.len(),
            });
        }
        if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(CmaesError::NonFiniteX0 { index, value });
        }
        let lambda = options.lambda();
        let cov = match (options.mode, &options.initial_stds) {
            (Mode::Separable, None) => Covariance::Separable(SepCovariance::identity(n)),
            (Mode::Separable, Some(s)) => Covariance::Separable(SepCovariance::diagonal(s)),
            (Mode::Full, None) => Covariance::Full(FullCovariance::identity(n)),
            (Mode::Full, Some(s)) => Covariance::Full(FullCovariance::diagonal(s)),
        };
        let rng = ChaCha8Rng::seed_from_u64(options.seed);
        let core = Core {
            mean: x0.to_vec(),
            sigma: options.sigma0,
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            generation: 0,
            evaluations: 0,
            best: None,
            pending: false,
            history: FitnessHistory::new(n, lambda),
            cov,
            options,
        };
        Ok(Self::assemble(core, rng))
    }

    /// Builds the derived parts around a (validated) core.
    fn assemble(core: Core, rng: ChaCha8Rng) -> Self {
        let opts = &core.options;
        let params = StrategyParams::new(opts.dim, opts.lambda(), opts.mode);
        let eigen_gap = opts.eigen_gap.unwrap_or_else(|| params.default_eigen_gap());
        let work = Work::new(opts.dim, params.lambda, params.mu);
        Self {
            sample_start: RngState::capture(&rng),
            core,
            params,
            eigen_gap,
            rng,
            work,
        }
    }

    /// A fine-tuning phase: a fresh optimiser with the same options but step
    /// size `sigma0` and seed `seed`, started at the best solution so far (the
    /// mean if nothing was told yet). Counters start again at zero.
    pub fn fine_tune(&self, sigma0: f64, seed: u64) -> Result<Self, CmaesError> {
        let x0 = self.core.best.as_ref().map_or(&self.core.mean, |b| &b.x);
        let options = CmaesOptions {
            sigma0,
            seed,
            ..self.core.options.clone()
        };
        Self::new(options, x0)
    }

    /// Draws the next population and returns it as λ rows of length n
    /// (candidate k is `&pop[k * n..(k + 1) * n]`). Calling `ask` again before
    /// [`tell`](Self::tell) returns the same population without drawing.
    pub fn ask(&mut self) -> &[f64] {
        if !self.core.pending {
            self.sample();
            self.core.pending = true;
        }
        &self.work.x
    }

    /// Draws z, y and x for one generation.
    fn sample(&mut self) {
        self.sample_start = RngState::capture(&self.rng);
        let w = &mut self.work;
        fill_standard_normal(&mut self.rng, &mut w.z);
        if self.core.options.mirrored {
            // Every odd candidate is the mirror image of the one before it.
            let n = self.core.mean.len();
            for pair in w.z.chunks_exact_mut(2 * n) {
                let (a, b) = pair.split_at_mut(n);
                for (bi, ai) in b.iter_mut().zip(a.iter()) {
                    *bi = -ai;
                }
            }
        }
        match &mut self.core.cov {
            Covariance::Separable(c) => c.sample(&w.z, &mut w.y),
            Covariance::Full(c) => c.sample(&w.z, &mut w.y),
        }
        let n = self.core.mean.len();
        let sigma = self.core.sigma;
        for (xk, yk) in w.x.chunks_exact_mut(n).zip(w.y.chunks_exact(n)) {
            for ((xi, yi), mi) in xk.iter_mut().zip(yk).zip(&self.core.mean) {
                *xi = mi + sigma * yi;
            }
        }
    }

    /// Reports the fitness of the population returned by the last
    /// [`ask`](Self::ask), in the same order, and updates the distribution.
    ///
    /// **Minimisation**: lower is better. Values must be finite. Ties are
    /// broken by candidate index.
    pub fn tell(&mut self, fitness: &[f64]) -> Result<(), CmaesError> {
        self.check_fitness(fitness)?;
        self.rank(fitness);
        self.recombine();
        self.adapt();
        let g = self.core.generation;
        let lambda = self.params.lambda;
        let order = &self.work.order;
        self.core
            .history
            .push(fitness[order[0]], fitness[order[lambda - 1]]);
        self.core.pending = false;
        if let Covariance::Full(c) = &mut self.core.cov {
            if g - c.eigen_generation() >= self.eigen_gap {
                c.decompose(g)
                    .map_err(|reason| CmaesError::Eigendecomposition {
                        generation: g,
                        reason,
                    })?;
            }
        }
        Ok(())
    }

    fn check_fitness(&self, fitness: &[f64]) -> Result<(), CmaesError> {
        if !self.core.pending {
            return Err(CmaesError::TellWithoutAsk);
        }
        if fitness.len() != self.params.lambda {
            return Err(CmaesError::LengthMismatch {
                what: "fitness",
                expected: self.params.lambda,
                got: fitness.len(),
            });
        }
        match fitness.iter().enumerate().find(|(_, f)| !f.is_finite()) {
            Some((index, &value)) => Err(CmaesError::NonFiniteFitness { index, value }),
            None => Ok(()),
        }
    }

    /// Sorts candidates, counts evaluations, updates the best so far.
    fn rank(&mut self, fitness: &[f64]) {
        let order = &mut self.work.order;
        // Ascending fitness, ties by index. With mirrored sampling, pairwise selection puts
        // the better of each pair (ties: the first) ahead of every loser, each group in
        // that order, so the overall best stays first and the overall worst last.
        let mirrored = self.core.options.mirrored;
        let loses = |k: usize| {
            let mate = k ^ 1;
            mirrored
                && fitness[mate]
                    .total_cmp(&fitness[k])
                    .then(mate.cmp(&k))
                    .is_lt()
        };
        order.sort_unstable_by(|&a, &b| {
            loses(a)
                .cmp(&loses(b))
                .then(fitness[a].total_cmp(&fitness[b]))
                .then(a.cmp(&b))
        });
        self.core.evaluations += fitness.len() as u64;
        let top = order[0];
        let f = fitness[top];
        if self.core.best.as_ref().is_none_or(|b| f < b.fitness) {
            let n = self.core.mean.len();
            let x = &self.work.x[top * n..(top + 1) * n];
            match &mut self.core.best {
                Some(b) => {
                    b.x.copy_from_slice(x);
                    b.fitness = f;
                }
                None => {
                    self.core.best = Some(Best {
                        x: x.to_vec(),
                        fitness: f,
                    })
                }
            }
        }
    }

    /// ⟨z⟩_w, ⟨y⟩_w and the new mean m ← m + σ ⟨y⟩_w.
    fn recombine(&mut self) {
        let n = self.core.mean.len();
        let w = &mut self.work;
        w.zw.fill(0.0);
        w.yw.fill(0.0);
        w.selected.clear();
        for (&weight, &k) in self.params.weights.iter().zip(&w.order) {
            w.selected.push((self.params.c_mu * weight, k));
            let zk = &w.z[k * n..(k + 1) * n];
            let yk = &w.y[k * n..(k + 1) * n];
            for ((zw, yw), (zi, yi)) in w.zw.iter_mut().zip(w.yw.iter_mut()).zip(zk.iter().zip(yk))
            {
                *zw += weight * zi;
                *yw += weight * yi;
            }
        }
        let sigma = self.core.sigma;
        for (m, yw) in self.core.mean.iter_mut().zip(&w.yw) {
            *m += sigma * yw;
        }
    }

    /// Evolution paths, covariance and step size (CSA).
    fn adapt(&mut self) {
        let p = &self.params;
        let w = &mut self.work;
        let core = &mut self.core;
        match &core.cov {
            Covariance::Separable(c) => c.whiten(&w.zw, &mut w.whitened),
            Covariance::Full(c) => c.whiten(&w.zw, &mut w.whitened),
        }
        let cs = p.c_sigma;
        let ks = (cs * (2.0 - cs) * p.mu_eff).sqrt();
        for (ps, v) in core.p_sigma.iter_mut().zip(&w.whitened) {
            *ps = (1.0 - cs) * *ps + ks * v;
        }
        let norm_ps = core.p_sigma.iter().map(|v| v * v).sum::<f64>().sqrt();
        core.generation += 1;
        let g = core.generation as f64;
        let bias = (1.0 - (1.0 - cs).powf(2.0 * g)).sqrt();
        let h_sigma = norm_ps / bias < (1.4 + 2.0 / (p.dim as f64 + 1.0)) * p.chi_n;
        let cc = p.c_c;
        let kc = if h_sigma {
            (cc * (2.0 - cc) * p.mu_eff).sqrt()
        } else {
            0.0
        };
        for (pc, v) in core.p_c.iter_mut().zip(&w.yw) {
            *pc = (1.0 - cc) * *pc + kc * v;
        }
        let delta = if h_sigma { 0.0 } else { cc * (2.0 - cc) };
        // The weights sum to one, so Σ w_j c_mu = c_mu.
        let a = 1.0 + p.c1 * delta - p.c1 - p.c_mu;
        match &mut core.cov {
            Covariance::Separable(c) => c.update(a, p.c1, &core.p_c, &w.selected, &w.y),
            Covariance::Full(c) => c.update(a, p.c1, &core.p_c, &w.selected, &w.y),
        }
        core.sigma *= ((cs / p.d_sigma) * (norm_ps / p.chi_n - 1.0)).exp();
    }

    /// Why the run should stop, if it should (checked in the order of the
    /// [`Termination`] variants, degeneracy first).
    pub fn termination(&self) -> Option<Termination> {
        let core = &self.core;
        let opts = &core.options;
        let (lo, hi) = self.axis_range();
        let sigma = core.sigma;
        if !(sigma.is_finite() && sigma > 0.0 && lo.is_finite() && hi.is_finite())
            || core.mean.iter().any(|m| !m.is_finite())
        {
            return Some(Termination::NumericalDegeneracy);
        }
        if opts.max_generations.is_some_and(|g| core.generation >= g) {
            return Some(Termination::MaxGenerations);
        }
        if opts.max_evaluations.is_some_and(|e| core.evaluations >= e) {
            return Some(Termination::MaxEvaluations);
        }
        if let (Some(t), Some(b)) = (opts.target_fitness, &core.best) {
            if b.fitness <= t {
                return Some(Termination::TargetFitness);
            }
        }
        if core.history.range().is_some_and(|r| r < opts.tol_fun) {
            return Some(Termination::TolFun);
        }
        let tol_x = opts.tol_x;
        let small = (0..core.mean.len())
            .all(|i| sigma * core.p_c[i].abs() < tol_x && sigma * self.variance(i).sqrt() < tol_x);
        if small {
            return Some(Termination::TolX);
        }
        if lo <= 0.0 || (hi / lo).powi(2) > opts.max_condition {
            return Some(Termination::ConditionCov);
        }
        None
    }

    fn axis_range(&self) -> (f64, f64) {
        match &self.core.cov {
            Covariance::Separable(c) => c.axis_range(),
            Covariance::Full(c) => c.axis_range(),
        }
    }

    fn variance(&self, i: usize) -> f64 {
        match &self.core.cov {
            Covariance::Separable(c) => c.variance(i),
            Covariance::Full(c) => c.variance(i),
        }
    }

    /// The pending population (λ rows of length n), if `ask` was called
    /// since the last `tell`.
    pub fn population(&self) -> Option<&[f64]> {
        self.core.pending.then_some(self.work.x.as_slice())
    }

    /// Candidate `i` of the pending population, if any and `i < λ`.
    pub fn candidate(&self, i: usize) -> Option<&[f64]> {
        let n = self.dim();
        self.population()?.get(i * n..(i + 1) * n)
    }

    /// Best solution and its fitness over all generations told so far.
    pub fn best(&self) -> Option<(&[f64], f64)> {
        self.core.best.as_ref().map(|b| (b.x.as_slice(), b.fitness))
    }

    /// Current distribution mean m.
    pub fn mean(&self) -> &[f64] {
        &self.core.mean
    }

    /// Current step size σ.
    pub fn sigma(&self) -> f64 {
        self.core.sigma
    }

    /// Number of completed generations (calls to `tell`).
    pub fn generation(&self) -> u64 {
        self.core.generation
    }

    /// Number of fitness values told so far.
    pub fn evaluations(&self) -> u64 {
        self.core.evaluations
    }

    /// Search-space dimension n.
    pub fn dim(&self) -> usize {
        self.core.options.dim
    }

    /// Population size λ.
    pub fn lambda(&self) -> usize {
        self.params.lambda
    }

    /// The options this run was built with.
    pub fn options(&self) -> &CmaesOptions {
        &self.core.options
    }

    /// The strategy parameters in effect.
    pub fn params(&self) -> &StrategyParams {
        &self.params
    }

    /// Generations between two eigendecompositions (1 in separable mode,
    /// where the diagonal is exact every generation).
    pub fn eigen_gap(&self) -> u64 {
        match self.core.options.mode {
            Mode::Separable => 1,
            Mode::Full => self.eigen_gap,
        }
    }

    /// √(condition number of C): the ratio of the longest to the shortest
    /// principal axis (of the last eigendecomposition in full mode).
    pub fn axis_ratio(&self) -> f64 {
        let (lo, hi) = self.axis_range();
        hi / lo
    }
}
