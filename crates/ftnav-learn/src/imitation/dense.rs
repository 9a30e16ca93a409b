//! Gradients of the policies' dense networks, for supervised cloning.
//!
//! The layout and the activations are those of [`crate::policy::mlp::forward`]: per layer
//! the weights row by row (one row per output), then the biases; tanh on the hidden
//! layers, the last layer linear. [`Dense::forward`] keeps every layer's activations so
//! that [`Dense::backward`] can run the chain rule back through them.

use crate::policy::mlp::MlpShape;

/// A dense network's shape with the offsets of its layers in the flat parameters.
#[derive(Clone, Debug)]
pub struct Dense {
    layers: Vec<usize>,
    offsets: Vec<usize>,
}

impl Dense {
    /// The network of `shape`.
    pub fn new(shape: &MlpShape) -> Self {
        let mut offsets = Vec::with_capacity(shape.layers.len() - 1);
        let mut offset = 0;
        for w in shape.layers.windows(2) {
            offsets.push(offset);
            offset += w[0] * w[1] + w[1];
        }
        Dense {
            layers: shape.layers.clone(),
            offsets,
        }
    }

    /// Number of parameters.
    pub fn parameter_count(&self) -> usize {
        self.layers.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Writes the activations of every layer into `acts` (input first; the output last,
    /// linear) and returns the output.
    pub fn forward<'a>(
        &self,
        params: &[f64],
        input: &[f64],
        acts: &'a mut Vec<Vec<f64>>,
    ) -> &'a [f64] {
        debug_assert_eq!(params.len(), self.parameter_count());
        acts.resize(self.layers.len(), Vec::new());
        acts[0].clear();
        acts[0].extend_from_slice(input);
        let last = self.layers.len() - 2;
        for l in 0..self.layers.len() - 1 {
            let (n_in, n_out) = (self.layers[l], self.layers[l + 1]);
            let off = self.offsets[l];
            let (done, rest) = acts.split_at_mut(l + 1);
            let x = &done[l];
            let out = &mut rest[0];
            out.clear();
            for o in 0..n_out {
                let row = &params[off + o * n_in..off + (o + 1) * n_in];
                let s = row.iter().zip(x).map(|(w, x)| w * x).sum::<f64>()
                    + params[off + n_in * n_out + o];
                out.push(if l == last { s } else { s.tanh() });
            }
        }
        &acts[self.layers.len() - 1]
    }

    /// Adds the gradient of a loss with output gradient `grad_out` (at the activations of
    /// the last [`Dense::forward`]) to `grad`, and writes the gradient with respect to the
    /// input into `grad_in`.
    pub fn backward(
        &self,
        params: &[f64],
        acts: &[Vec<f64>],
        grad_out: &[f64],
        grad: &mut [f64],
        grad_in: &mut Vec<f64>,
    ) {
        let layers = self.layers.len() - 1;
        let mut delta = grad_out.to_vec();
        for l in (0..layers).rev() {
            let (n_in, n_out) = (self.layers[l], self.layers[l + 1]);
            if l != layers - 1 {
                for (d, a) in delta.iter_mut().zip(&acts[l + 1]) {
                    *d *= 1.0 - a * a;
                }
            }
            let off = self.offsets[l];
            let x = &acts[l];
            let mut back = vec![0.0; n_in];
            for (o, &d) in delta.iter().enumerate().take(n_out) {
                if d == 0.0 {
                    continue;
                }
                let row = off + o * n_in;
                for i in 0..n_in {
                    grad[row + i] += d * x[i];
                    back[i] += d * params[row + i];
                }
                grad[off + n_in * n_out + o] += d;
            }
            delta = back;
        }
        *grad_in = delta;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::mlp::{forward, MlpScratch};

    fn params(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| ((i * 37 % 23) as f64 - 11.0) / 13.0)
            .collect()
    }

    #[test]
    fn forward_matches_the_policies_network() {
        let shape = MlpShape::new(&[5, 4, 3, 2]);
        let net = Dense::new(&shape);
        let p = params(net.parameter_count());
        let x = [0.3, -0.2, 0.9, 0.0, -1.1];
        let mut acts = Vec::new();
        let mut scratch = MlpScratch::default();
        let want = forward(&shape, &p, &x, &mut scratch).to_vec();
        assert_eq!(net.forward(&p, &x, &mut acts), &want[..]);
    }

    #[test]
    fn backward_matches_finite_differences() {
        let shape = MlpShape::new(&[3, 4, 2]);
        let net = Dense::new(&shape);
        let p = params(net.parameter_count());
        let x = [0.5, -0.7, 0.2];
        // Loss: 0.5 Σ (y − t)².
        let t = [0.1, -0.4];
        let loss = |p: &[f64], x: &[f64]| {
            let mut acts = Vec::new();
            let y = net.forward(p, x, &mut acts).to_vec();
            0.5 * y
                .iter()
                .zip(&t)
                .map(|(y, t)| (y - t) * (y - t))
                .sum::<f64>()
        };
        let mut acts = Vec::new();
        let y = net.forward(&p, &x, &mut acts).to_vec();
        let gy: Vec<f64> = y.iter().zip(&t).map(|(y, t)| y - t).collect();
        let mut g = vec![0.0; p.len()];
        let mut gx = Vec::new();
        net.backward(&p, &acts, &gy, &mut g, &mut gx);
        let h = 1e-6;
        for i in 0..p.len() {
            let (mut a, mut b) = (p.clone(), p.clone());
            a[i] += h;
            b[i] -= h;
            let numeric = (loss(&a, &x) - loss(&b, &x)) / (2.0 * h);
            assert!(
                (numeric - g[i]).abs() < 1e-7,
                "parameter {i}: {numeric} vs {}",
                g[i]
            );
        }
        for i in 0..x.len() {
            let (mut a, mut b) = (x, x);
            a[i] += h;
            b[i] -= h;
            let numeric = (loss(&p, &a) - loss(&p, &b)) / (2.0 * h);
            assert!((numeric - gx[i]).abs() < 1e-7, "input {i}");
        }
    }
}
