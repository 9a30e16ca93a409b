use super::fault_tolerant::{fold_fusion, FOLDED_INPUTS, MASKS};
use super::layers::layers;
use super::*;
use ftnav_learn::policy::fault_tolerant::FUSION_LAYERS;
use ftnav_learn::policy::fault_tolerant::READINGS;
use ftnav_learn::policy::simple::MAX_COMMAND;

#[test]
fn the_layers_cover_every_parameter_once() {
    for arch in [Architecture::Simple, Architecture::FaultTolerant] {
        let nets = networks(arch);
        let mut at = 0;
        for l in nets.iter().flatten() {
            assert_eq!(l.offset, at, "{}", l.name);
            at += l.inputs * l.outputs + l.outputs;
        }
        assert_eq!(at, arch.parameter_count());
    }
}

#[test]
fn the_folded_fusion_layer_sums_to_the_same_value() {
    let (layer, _) = layers("fusion", &FUSION_LAYERS, 0, true);
    let n = Architecture::FaultTolerant.parameter_count();
    // Deterministic pseudo-random weights and readings in [-1, 1).
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    let weights: Vec<f64> = (0..n).map(|_| next()).collect();
    let f = fold_fusion(&layer[0], &weights);
    let (n_in, n_out) = (layer[0].inputs, layer[0].outputs);
    for trial in 0..20 {
        // Readings o_0..o_3, encoders, compass; masks vary by trial and reading.
        let o: Vec<[f64; 3]> = (0..=READINGS)
            .map(|_| [next().abs(), next().abs(), next().abs()])
            .collect();
        let other: Vec<[f64; 4]> = (0..READINGS)
            .map(|_| [next(), next(), 50.0 * next(), 50.0 * next()])
            .collect();
        let masks: Vec<usize> = (0..READINGS).map(|k| (trial + 3 * k) % MASKS).collect();
        let mut x = Vec::with_capacity(n_in);
        for k in 0..READINGS {
            for i in 0..3 {
                x.push(f64::from(masks[k] >> i & 1 == 1));
            }
            x.extend(o[k + 1]);
            x.extend((0..3).map(|i| o[k + 1][i] - o[k][i]));
            x.extend([other[k][0], other[k][1]]);
            x.extend([other[k][2] / MAX_COMMAND, other[k][3] / MAX_COMMAND]);
        }
        for unit in 0..n_out {
            let row = &weights[unit * n_in..(unit + 1) * n_in];
            let want: f64 =
                row.iter().zip(&x).map(|(w, v)| w * v).sum::<f64>() + weights[n_in * n_out + unit];
            let mut got: f64 = (0..3).map(|i| f.reference[unit * 3 + i] * o[0][i]).sum();
            for k in 0..READINGS {
                got += f.constant[(k * MASKS + masks[k]) * n_out + unit];
                let w = &f.reading[(k * n_out + unit) * FOLDED_INPUTS..][..FOLDED_INPUTS];
                let r = [
                    o[k + 1][0],
                    o[k + 1][1],
                    o[k + 1][2],
                    other[k][0],
                    other[k][1],
                    other[k][2],
                    other[k][3],
                ];
                got += w.iter().zip(&r).map(|(w, v)| w * v).sum::<f64>();
            }
            assert!((got - want).abs() < 1e-12, "unit {unit}: {got} vs {want}");
        }
    }
}

#[test]
fn only_hidden_layers_and_the_fused_state_use_tanh() {
    let nets = networks(Architecture::FaultTolerant);
    let flags: Vec<Vec<bool>> = nets
        .iter()
        .map(|n| n.iter().map(|l| l.tanh).collect())
        .collect();
    assert_eq!(flags, [[true, true], [true, false], [true, false]]);
    let simple = networks(Architecture::Simple);
    let flags: Vec<bool> = simple[0].iter().map(|l| l.tanh).collect();
    assert_eq!(flags, [true, true, true, false]);
}
