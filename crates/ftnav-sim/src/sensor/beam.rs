//! The beam noise model of the readings (Thrun, Burgard & Fox, *Probabilistic Robotics*,
//! §6.3): [`BeamNoiseConfig`] and its sampler.

use crate::check::{check_positive, check_range, ConfigError};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Parameters of the beam model: the mixture weights and the shapes of its parts.
///
/// The defaults describe a cheap ultrasonic ranger seeing smooth walls: readings are mostly
/// good to a few centimetres, with 3 % outliers (raise them to study robustness: the
/// `ftnav reproduce` report sweeps the outlier rate); the usual failure is a missed echo
/// (specular reflection off a wall met at a grazing angle), which reads as maximum range;
/// rarer are early echoes
/// (cross-talk, clutter the map does not hold), concentrated near the sensor, and
/// spurious readings anywhere.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeamNoiseConfig {
    /// Whether readings are corrupted at all; when off, the reading is the true range.
    /// Default `true`.
    pub enabled: bool,
    /// Weight of a correct reading: a Gaussian around the true range, truncated to
    /// [0, max range]. Default 0.97.
    pub w_hit: f64,
    /// Weight of an unexpectedly short reading: exponential, truncated to [0, true range].
    /// Default 0.01.
    pub w_short: f64,
    /// Weight of a missed echo, read as the maximum range. Default 0.01.
    pub w_max: f64,
    /// Weight of a uniform random reading in [0, max range]. Default 0.01.
    pub w_rand: f64,
    /// Standard deviation of a correct reading (metres), in [0, 10]; 0 makes hits exact.
    /// Default 0.03 (a few centimetres: ranging jitter plus the spread of the echo over the
    /// beam's width).
    pub sigma_hit: f64,
    /// Rate of the short-reading exponential (per metre), in (0, 100]. Default 1.0: early
    /// echoes are most likely within the first metre or so.
    pub lambda_short: f64,
}

impl Default for BeamNoiseConfig {
    fn default() -> Self {
        BeamNoiseConfig {
            enabled: true,
            w_hit: 0.97,
            w_short: 0.01,
            w_max: 0.01,
            w_rand: 0.01,
            sigma_hit: 0.03,
            lambda_short: 1.0,
        }
    }
}

impl BeamNoiseConfig {
    /// Noise switched off: readings are the true ranges.
    pub fn disabled() -> Self {
        BeamNoiseConfig {
            enabled: false,
            ..Self::default()
        }
    }

    /// Checks every field: weights in [0, 1] summing to 1 within 1e-9 (a sum error is
    /// reported against `w_hit`), `sigma_hit` in [0, 10], `lambda_short` in (0, 100].
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("w_hit", self.w_hit, 0.0, 1.0)?;
        check_range("w_short", self.w_short, 0.0, 1.0)?;
        check_range("w_max", self.w_max, 0.0, 1.0)?;
        check_range("w_rand", self.w_rand, 0.0, 1.0)?;
        let sum = self.weight_sum();
        if (sum - 1.0).abs() > 1e-9 {
            return Err(ConfigError::invalid(
                "w_hit",
                format!("w_hit + w_short + w_max + w_rand must sum to 1, got {sum}"),
            ));
        }
        check_range("sigma_hit", self.sigma_hit, 0.0, 10.0)?;
        check_positive("lambda_short", self.lambda_short, 100.0)
    }

    fn weight_sum(&self) -> f64 {
        self.w_hit + self.w_short + self.w_max + self.w_rand
    }

    /// A noisy reading in [0, `max_range`] (`max_range` > 0) for the true range
    /// `true_range` (clamped into [0, `max_range`] first): the beam model of *Probabilistic
    /// Robotics* (§6.3).
    ///
    /// One of four parts is picked with probabilities proportional to the weights: a
    /// Gaussian hit around the true range, a short reading, the maximum range, or a uniform
    /// reading. One uniform draw picks the part and, rescaled, also serves as the draw of
    /// the short and uniform parts; a hit takes one more (standard normal) draw per try,
    /// re-drawn while it falls outside [0, max range] (rare, except within a few σ of either
    /// end, where at most about half the tries are re-drawn). So a reading costs one or two
    /// draws and is a pure function of the stream. Returns the true range, drawing nothing,
    /// when disabled.
    #[inline]
    pub fn sample(&self, true_range: f64, max_range: f64, rng: &mut impl Rng) -> f64 {
        let z = true_range.clamp(0.0, max_range);
        let sum = self.weight_sum();
        if !self.enabled || sum.is_nan() || sum <= 0.0 {
            return z;
        }
        let c_short = self.w_hit + self.w_short;
        let c_max = c_short + self.w_max;
        let u = rng.random::<f64>() * sum;
        if u < self.w_hit {
            self.sample_hit(z, max_range, rng)
        } else if u < c_short {
            let v = (u - self.w_hit) / self.w_short;
            // Inverse CDF of the exponential truncated to [0, z].
            let mass = -(-self.lambda_short * z).exp_m1();
            (-(-v * mass).ln_1p() / self.lambda_short).clamp(0.0, z)
        } else if u < c_max {
            max_range
        } else {
            // (0/0 only if rounding lands on a zero-weight part; max/min then pick 0.)
            let v = (u - c_max) / self.w_rand;
            (v * max_range).max(0.0).min(max_range)
        }
    }

    /// A Gaussian around `z`, truncated to [0, `max_range`] by re-drawing.
    fn sample_hit(&self, z: f64, max_range: f64, rng: &mut impl Rng) -> f64 {
        let mut x = z;
        for _ in 0..MAX_HIT_TRIES {
            let n: f64 = rng.sample(StandardNormal);
            x = z + self.sigma_hit * n;
            if (0.0..=max_range).contains(&x) {
                return x;
            }
        }
        x.clamp(0.0, max_range)
    }
}

/// Hit tries before a Gaussian reading outside [0, max] is clamped instead of re-drawn.
/// Each try lands inside with probability at least 1/2 while σ is small against the max
/// range, so the clamp is practically never reached.
const MAX_HIT_TRIES: usize = 64;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SimRng;
    use rand::SeedableRng;

    fn model(w: [f64; 4], sigma_hit: f64, lambda_short: f64) -> BeamNoiseConfig {
        let cfg = BeamNoiseConfig {
            enabled: true,
            w_hit: w[0],
            w_short: w[1],
            w_max: w[2],
            w_rand: w[3],
            sigma_hit,
            lambda_short,
        };
        cfg.validate().unwrap();
        cfg
    }

    #[test]
    fn pure_parts_of_the_mixture() {
        let mut rng = SimRng::seed_from_u64(1);
        let hit = model([1.0, 0.0, 0.0, 0.0], 1e-12, 1.0);
        let max = model([0.0, 0.0, 1.0, 0.0], 0.03, 1.0);
        for z in [0.0, 0.7, 2.5, 4.0] {
            assert!((hit.sample(z, 4.0, &mut rng) - z).abs() < 1e-9);
            assert_eq!(max.sample(z, 4.0, &mut rng), 4.0);
        }
        let off = BeamNoiseConfig::disabled();
        assert_eq!(off.sample(1.234, 4.0, &mut rng), 1.234);
        assert_eq!(off.sample(7.0, 4.0, &mut rng), 4.0);
    }

    #[test]
    fn mixture_proportions_match_the_weights() {
        let (w, z, max, sigma, lambda) = ([0.5, 0.2, 0.2, 0.1], 3.0, 4.0, 0.01, 2.0);
        let m = model(w, sigma, lambda);
        let mut rng = SimRng::seed_from_u64(42);
        let n = 100_000;
        let (lo, hi) = (z - 5.0 * sigma, z + 5.0 * sigma);
        let mut counts = [0usize; 4]; // below lo, in [lo, hi], above hi and below max, at max
        for _ in 0..n {
            let x = m.sample(z, max, &mut rng);
            assert!((0.0..=max).contains(&x));
            counts[match x {
                x if x == max => 3,
                x if x < lo => 0,
                x if x <= hi => 1,
                _ => 2,
            }] += 1;
        }
        // Truncated exponential on [0, z]: P(x < lo) = (1 − e^{−λ lo}) / (1 − e^{−λ z}).
        let short_below = (1.0 - (-lambda * lo).exp()) / (1.0 - (-lambda * z).exp());
        let expected = [
            w[1] * short_below + w[3] * lo / max,
            w[0] + w[1] * (1.0 - short_below) + w[3] * (hi - lo) / max,
            w[3] * (max - hi) / max,
            w[2],
        ];
        for i in 0..4 {
            let got = counts[i] as f64 / n as f64;
            assert!(
                (got - expected[i]).abs() < 0.006,
                "bin {i}: {got} vs {}",
                expected[i]
            );
        }
    }

    #[test]
    fn hits_at_max_range_are_truncated_half_normals() {
        // Truncating N(max, σ) to [0, max] leaves a half-normal with mean max − σ √(2/π).
        let m = model([1.0, 0.0, 0.0, 0.0], 0.1, 1.0);
        let mut rng = SimRng::seed_from_u64(3);
        let n = 100_000;
        let mean = (0..n).map(|_| m.sample(4.0, 4.0, &mut rng)).sum::<f64>() / n as f64;
        let expected = 4.0 - 0.1 * (2.0 / std::f64::consts::PI).sqrt();
        assert!((mean - expected).abs() < 0.002, "{mean} vs {expected}");
    }

    #[test]
    fn samples_stay_in_range_and_are_reproducible() {
        let models = [BeamNoiseConfig::default(), model([0.25; 4], 2.0, 0.1)];
        for m in models {
            let mut a = SimRng::seed_from_u64(9);
            let mut b = SimRng::seed_from_u64(9);
            for i in 0..20_000 {
                let z = [0.0, 0.01, 2.0, 3.99, 4.0][i % 5];
                let x = m.sample(z, 4.0, &mut a);
                assert!((0.0..=4.0).contains(&x), "{x}");
                assert_eq!(x, m.sample(z, 4.0, &mut b));
            }
        }
    }
}
