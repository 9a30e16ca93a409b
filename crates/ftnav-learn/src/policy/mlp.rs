//! A small dense network over a flat parameter vector: tanh hidden layers, linear output.
//!
//! Layout of the parameters, layer after layer: the weights row-major (`out × in`), then
//! the `out` biases. The forward pass reuses two buffers, so it allocates nothing.

use serde::{Deserialize, Serialize};

/// The shape of a network: its layer widths, input first.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MlpShape {
    /// Widths of every layer, input first, output last (at least two entries).
    pub layers: Vec<usize>,
}

impl MlpShape {
    /// A shape from its layer widths.
    pub fn new(layers: &[usize]) -> Self {
        assert!(
            layers.len() >= 2,
            "a network needs an input and an output layer"
        );
        MlpShape {
            layers: layers.to_vec(),
        }
    }

    /// Number of parameters (weights and biases).
    pub fn parameter_count(&self) -> usize {
        self.layers.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Relative initial search scale of every parameter, in the flat layout: a weight of a
    /// layer with fan-in k gets `gain / √k`, divided for the first layer by the reference
    /// magnitude `input_scales[j]` of the input j it multiplies; a bias gets 1.
    ///
    /// With these scales a random perturbation changes every layer's pre-activations by
    /// about `gain` × the step size, whatever the layer's width and the inputs' units.
    pub fn search_scales(&self, gain: f64, input_scales: &[f64]) -> Vec<f64> {
        assert_eq!(input_scales.len(), self.inputs(), "one scale per input");
        let mut out = Vec::with_capacity(self.parameter_count());
        for (l, w) in self.layers.windows(2).enumerate() {
            let (n_in, n_out) = (w[0], w[1]);
            let base = gain / (n_in as f64).sqrt();
            for _ in 0..n_out {
                if l == 0 {
                    out.extend(input_scales.iter().map(|s| base / s));
                } else {
                    out.extend(std::iter::repeat_n(base, n_in));
                }
            }
            out.extend(std::iter::repeat_n(1.0, n_out));
        }
        out
    }

    /// Input width.
    pub fn inputs(&self) -> usize {
        self.layers[0]
    }

    /// Output width.
    pub fn outputs(&self) -> usize {
        *self.layers.last().expect("at least two layers")
    }
}

/// Scratch buffers for [`forward`].
#[derive(Clone, Debug, Default)]
pub struct MlpScratch {
    a: Vec<f64>,
    b: Vec<f64>,
}

/// Rows of a layer whose sums run together (see [`dense_layer`]).
const ROWS_TOGETHER: usize = 4;

/// One dense layer, `out[o] = act(Σ_i weights[o·n + i] · x[i] + biases[o])` with
/// `act = tanh` when `activate` (else the identity), `n = x.len()`.
///
/// Every row's sum adds its products in the order of `x`, from the starting value of
/// `f64`'s `Sum`, exactly as `row.iter().zip(x).map(|(w, x)| w * x).sum()` does, so the
/// outputs are bit for bit those of that expression. Four rows are summed side by side:
/// each sum is a chain of dependent additions, and four independent chains keep the
/// floating-point adder busy where one would wait on each addition's latency.
#[inline]
fn dense_layer(weights: &[f64], biases: &[f64], x: &[f64], out: &mut [f64], activate: bool) {
    let n_in = x.len();
    debug_assert_eq!(weights.len(), n_in * out.len());
    debug_assert_eq!(biases.len(), out.len());
    let start: f64 = std::iter::empty::<f64>().sum();
    let finish = |s: f64, bias: f64| {
        let v = s + bias;
        if activate {
            v.tanh()
        } else {
            v
        }
    };
    let blocks = weights.chunks_exact(n_in * ROWS_TOGETHER);
    let rest = blocks.remainder();
    let mut o = 0;
    for block in blocks {
        let (r0, block) = block.split_at(n_in);
        let (r1, block) = block.split_at(n_in);
        let (r2, r3) = block.split_at(n_in);
        let mut s = [start; ROWS_TOGETHER];
        for ((((w0, w1), w2), w3), xi) in r0.iter().zip(r1).zip(r2).zip(r3).zip(x) {
            s[0] += w0 * xi;
            s[1] += w1 * xi;
            s[2] += w2 * xi;
            s[3] += w3 * xi;
        }
        for (k, sum) in s.into_iter().enumerate() {
            out[o + k] = finish(sum, biases[o + k]);
        }
        o += ROWS_TOGETHER;
    }
    for row in rest.chunks_exact(n_in) {
        let sum = row.iter().zip(x).fold(start, |acc, (w, xi)| acc + w * xi);
        out[o] = finish(sum, biases[o]);
        o += 1;
    }
}

/// Runs the network `shape` with parameters `params` on `input`; returns the output layer
/// (a slice of the scratch space).
pub fn forward<'s>(
    shape: &MlpShape,
    params: &[f64],
    input: &[f64],
    scratch: &'s mut MlpScratch,
) -> &'s [f64] {
    debug_assert_eq!(params.len(), shape.parameter_count());
    debug_assert_eq!(input.len(), shape.inputs());
    let widest = shape.layers.iter().copied().max().unwrap_or(0);
    scratch.a.resize(widest, 0.0);
    scratch.b.resize(widest, 0.0);
    scratch.a[..input.len()].copy_from_slice(input);
    let mut offset = 0;
    let last = shape.layers.len() - 2;
    for (l, w) in shape.layers.windows(2).enumerate() {
        let (n_in, n_out) = (w[0], w[1]);
        let weights = &params[offset..offset + n_in * n_out];
        let biases = &params[offset + n_in * n_out..offset + n_in * n_out + n_out];
        offset += n_in * n_out + n_out;
        dense_layer(
            weights,
            biases,
            &scratch.a[..n_in],
            &mut scratch.b[..n_out],
            l != last,
        );
        std::mem::swap(&mut scratch.a, &mut scratch.b);
    }
    &scratch.a[..shape.outputs()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A value of a weight, an input or a bias, signed zeros included.
    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -3.0..3.0f64,
            1 => Just(0.0),
            1 => Just(-0.0),
        ]
    }

    proptest! {
        #[test]
        fn dense_layer_is_bit_for_bit_the_sequential_sum(
            (n_in, n_out, weights, biases, x) in (1usize..40, 1usize..40).prop_flat_map(|(n_in, n_out)| (
                Just(n_in),
                Just(n_out),
                prop::collection::vec(value(), n_in * n_out),
                prop::collection::vec(value(), n_out),
                prop::collection::vec(value(), n_in),
            )),
            activate in any::<bool>(),
        ) {
            let mut out = vec![f64::NAN; n_out];
            dense_layer(&weights, &biases, &x, &mut out, activate);
            for (o, (row, bias)) in weights.chunks_exact(n_in).zip(&biases).enumerate() {
                let s: f64 = row.iter().zip(&x).map(|(w, x)| w * x).sum::<f64>() + bias;
                let want = if activate { s.tanh() } else { s };
                prop_assert_eq!(out[o].to_bits(), want.to_bits(), "row {}", o);
            }
        }
    }

    #[test]
    fn the_simple_policy_network_has_1122_parameters() {
        assert_eq!(MlpShape::new(&[8, 32, 16, 16, 2]).parameter_count(), 1122);
    }

    #[test]
    fn forward_matches_a_hand_computation() {
        // 2 → 2 (tanh) → 1 (linear).
        let shape = MlpShape::new(&[2, 2, 1]);
        // Layer 1: W = [[1, 2], [−1, 0.5]], b = [0.1, −0.2]; layer 2: W = [[2, −1]], b = [0.3].
        let params = [1.0, 2.0, -1.0, 0.5, 0.1, -0.2, 2.0, -1.0, 0.3];
        let x = [0.5, -0.25];
        let h1 = (1.0f64 * 0.5 + 2.0 * -0.25 + 0.1).tanh();
        let h2 = (-0.5f64 + 0.5 * -0.25 - 0.2).tanh();
        let want = 2.0 * h1 - h2 + 0.3;
        let mut s = MlpScratch::default();
        let out = forward(&shape, &params, &x, &mut s);
        assert!((out[0] - want).abs() < 1e-15);
    }

    #[test]
    fn search_scales_follow_fan_in_and_input_magnitude() {
        // 2 → 3 → 1: six first-layer weights (fan-in 2), three biases, three weights
        // (fan-in 3), one bias.
        let shape = MlpShape::new(&[2, 3, 1]);
        let s = shape.search_scales(2.0, &[0.5, 1.0]);
        assert_eq!(s.len(), shape.parameter_count());
        let first = 2.0 / 2f64.sqrt();
        for row in 0..3 {
            assert_eq!(s[2 * row], first / 0.5);
            assert_eq!(s[2 * row + 1], first);
        }
        assert_eq!(&s[6..9], &[1.0; 3]);
        assert_eq!(&s[9..12], &[2.0 / 3f64.sqrt(); 3]);
        assert_eq!(s[12], 1.0);
    }

    #[test]
    fn zero_parameters_give_zero_output() {
        let shape = MlpShape::new(&[8, 32, 16, 16, 2]);
        let params = vec![0.0; shape.parameter_count()];
        let mut s = MlpScratch::default();
        assert_eq!(forward(&shape, &params, &[0.3; 8], &mut s), &[0.0, 0.0]);
    }
}
