//! The optimizer's own cost per generation, as reported by `ftnav bench`.

use std::time::Instant;

use super::{Cmaes, CmaesOptions, Mode};

/// Population size used by [`seconds_per_generation`]: the paper's λ = 16.
pub const TIMING_POPULATION: usize = 16;

/// Mean wall-clock seconds of one `ask` + `tell` (fitness evaluation excluded)
/// for a `dim`-dimensional problem in `mode` with λ = 16, σ0 = 0.1, x0 = 0,
/// seed 0, and the fitness of each candidate set to its first coordinate.
///
/// Two generations are run untimed first; then `generations` (at least 1)
/// are timed. In full mode the count is rounded up to a multiple of the
/// eigendecomposition gap so that the mean includes the eigendecompositions in
/// their true proportion. `dim` is raised to at least 1. Returns NaN if the
/// optimiser fails (e.g. the eigensolver does not converge).
pub fn seconds_per_generation(mode: Mode, dim: usize, generations: usize) -> f64 {
    let dim = dim.max(1);
    let options = CmaesOptions {
        mode,
        population: Some(TIMING_POPULATION),
        ..CmaesOptions::new(dim)
    };
    let Ok(mut es) = Cmaes::new(options, &vec![0.0; dim]) else {
        return f64::NAN;
    };
    let mut fitness = vec![0.0; es.lambda()];
    for _ in 0..2 {
        if generation(&mut es, &mut fitness).is_err() {
            return f64::NAN;
        }
    }
    let gap = es.eigen_gap() as usize;
    let count = generations.max(1).div_ceil(gap) * gap;
    let start = Instant::now();
    for _ in 0..count {
        if generation(&mut es, &mut fitness).is_err() {
            return f64::NAN;
        }
    }
    start.elapsed().as_secs_f64() / count as f64
}

/// One ask/tell with fitness = first coordinate.
fn generation(es: &mut Cmaes, fitness: &mut [f64]) -> Result<(), super::CmaesError> {
    let n = es.dim();
    for (f, x) in fitness.iter_mut().zip(es.ask().chunks_exact(n)) {
        *f = x[0];
    }
    es.tell(fitness)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_a_positive_finite_time() {
        for mode in [Mode::Separable, Mode::Full] {
            let s = seconds_per_generation(mode, 20, 5);
            assert!(s.is_finite() && s > 0.0, "{mode:?}: {s}");
        }
        assert!(seconds_per_generation(Mode::Separable, 0, 0).is_finite());
    }
}
