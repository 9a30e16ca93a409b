//! What both clonings share: the initial weights, and epochs of Adam (Kingma & Ba 2015)
//! over shuffled mini-batches.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Adam's moment estimates.
struct Adam {
    m: Vec<f64>,
    v: Vec<f64>,
    t: i32,
    rate: f64,
}

impl Adam {
    const BETA1: f64 = 0.9;
    const BETA2: f64 = 0.999;
    const EPSILON: f64 = 1e-8;

    fn new(n: usize, rate: f64) -> Self {
        Adam {
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
            rate,
        }
    }

    fn update(&mut self, p: &mut [f64], grad: &[f64], scale: f64) {
        self.t += 1;
        let c1 = 1.0 - Self::BETA1.powi(self.t);
        let c2 = 1.0 - Self::BETA2.powi(self.t);
        for i in 0..p.len() {
            let g = grad[i] * scale;
            self.m[i] = Self::BETA1 * self.m[i] + (1.0 - Self::BETA1) * g;
            self.v[i] = Self::BETA2 * self.v[i] + (1.0 - Self::BETA2) * g * g;
            p[i] -= self.rate * (self.m[i] / c1) / ((self.v[i] / c2).sqrt() + Self::EPSILON);
        }
    }
}

/// Weights uniform in ±1/√fan-in, biases 0, for dense networks of these layer sizes laid
/// out one after the other (the layout of [`crate::policy::mlp::forward`]).
pub(super) fn initial_weights(networks: &[&[usize]], rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut p = Vec::new();
    for layers in networks {
        for w in layers.windows(2) {
            let s = 1.0 / (w[0] as f64).sqrt();
            p.extend((0..w[0] * w[1]).map(|_| rng.random_range(-s..s)));
            p.extend(std::iter::repeat_n(0.0, w[1]));
        }
    }
    p
}

/// `epochs` passes of Adam (step size `rate`, mini-batches of `batch_size`) over
/// `samples` samples in an order shuffled by `rng` each pass. `sample_gradient(k, p,
/// grad)` adds sample `k`'s gradient at `p` to `grad` and says whether the network acts
/// like the demonstrator on it (`None`: the sample has nothing to agree on). Returns the
/// share that agreed in the last pass (measured before each update).
pub(super) fn fit_epochs(
    p: &mut [f64],
    samples: usize,
    (epochs, batch_size, rate): (u32, usize, f64),
    rng: &mut ChaCha8Rng,
    mut sample_gradient: impl FnMut(usize, &[f64], &mut [f64]) -> Option<bool>,
) -> f64 {
    let mut adam = Adam::new(p.len(), rate);
    let mut order: Vec<usize> = (0..samples).collect();
    let mut grad = vec![0.0; p.len()];
    let mut agreement = f64::NAN;
    for _ in 0..epochs {
        for i in (1..order.len()).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        let (mut agreed, mut counted) = (0usize, 0usize);
        for batch in order.chunks(batch_size.max(1)) {
            grad.iter_mut().for_each(|g| *g = 0.0);
            for &k in batch {
                if let Some(a) = sample_gradient(k, p, &mut grad) {
                    agreed += usize::from(a);
                    counted += 1;
                }
            }
            adam.update(p, &grad, 1.0 / batch.len() as f64);
        }
        agreement = agreed as f64 / counted.max(1) as f64;
    }
    agreement
}
