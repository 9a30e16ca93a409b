//! The fault-tolerant policy: the folded first fusion layer and the state machine of four
//! calls per policy step.

use super::layers::{forward_code, ms, widest, Layer};
use crate::literal::c_float;
use ftnav_learn::policy::fault_tolerant::{
    FUSION_LAYERS, MOVEMENT_ACTIONS, MOVE_SECONDS, PERCEPTION_SECONDS, READINGS, READING_VALUES,
    STATE,
};
use ftnav_learn::policy::simple::MAX_COMMAND;
use ftnav_sim::sensor::N_SENSORS;
use std::fmt::Write;

/// Inputs of one reading in the generated fusion layer: o (3, right, front, left), sin θ,
/// cos θ and the two encoder speeds in motor units.
pub(super) const FOLDED_INPUTS: usize = 7;
/// The working masks of three sensors (ξ as bits: right 1, front 2, left 4).
pub(super) const MASKS: usize = 8;

/// The fusion's first layer as the generated code computes it (see [`fault_tolerant_step`]):
/// per reading k, the weights of o_k (with the ∇o weights folded in), sin θ, cos θ and the
/// raw encoder speeds (the 1/50 folded in); the weights of the reference reading o_0; and
/// per reading and working mask the constant part (ξ's weights, and for k = 0 the bias).
/// Every value is computed in f64 from the policy's weights and rounded once to float.
pub(super) struct FoldedFusion {
    /// `[k][unit][7]`, flattened.
    pub(super) reading: Vec<f64>,
    /// `[unit][3]`: −(∇o weights of reading 1), for o_0.
    pub(super) reference: Vec<f64>,
    /// `[k][mask][unit]`, flattened.
    pub(super) constant: Vec<f64>,
}

/// Folds the first fusion layer (39 inputs: per reading ξ1..3, o1..3, ∇o1..3, sin θ,
/// cos θ, vl, vr). Its sum is linear, so with ∇o_k = o_k − o_{k−1}:
/// Σ_k (w_o,k · o_k + w_∇,k · ∇o_k) = −w_∇,1 · o_0 + Σ_k (w_o,k + w_∇,k − w_∇,k+1) · o_k
/// (w_∇,4 = 0); ξ is 0 or 1, so its part is one constant per reading and mask.
pub(super) fn fold_fusion(layer: &Layer, weights: &[f64]) -> FoldedFusion {
    let (n_in, n_out) = (layer.inputs, layer.outputs);
    let w = |unit: usize, k: usize, value: usize| {
        weights[layer.offset + unit * n_in + k * READING_VALUES + value]
    };
    let bias = |unit: usize| weights[layer.offset + n_in * n_out + unit];
    // Offsets of a reading's values: ξ 0..3, o 3..6, ∇o 6..9, sin 9, cos 10, vl 11, vr 12.
    let (xi, o, d, sin, cos, vl, vr) = (0, 3, 6, 9, 10, 11, 12);
    let mut reading = Vec::with_capacity(READINGS * n_out * FOLDED_INPUTS);
    for k in 0..READINGS {
        for unit in 0..n_out {
            for i in 0..N_SENSORS {
                let next = if k + 1 < READINGS {
                    w(unit, k + 1, d + i)
                } else {
                    0.0
                };
                reading.push(w(unit, k, o + i) + w(unit, k, d + i) - next);
            }
            reading.push(w(unit, k, sin));
            reading.push(w(unit, k, cos));
            reading.push(w(unit, k, vl) / MAX_COMMAND);
            reading.push(w(unit, k, vr) / MAX_COMMAND);
        }
    }
    let reference = (0..n_out)
        .flat_map(|unit| (0..N_SENSORS).map(move |i| -w(unit, 0, d + i)))
        .collect();
    let mut constant = Vec::with_capacity(READINGS * MASKS * n_out);
    for k in 0..READINGS {
        for mask in 0..MASKS {
            for unit in 0..n_out {
                let mut c = if k == 0 { bias(unit) } else { 0.0 };
                for i in (0..N_SENSORS).filter(|i| mask >> i & 1 == 1) {
                    c += w(unit, k, xi + i);
                }
                constant.push(c);
            }
        }
    }
    FoldedFusion {
        reading,
        reference,
        constant,
    }
}

/// One flat `float` array in program memory.
fn rom_array(out: &mut String, comment: &str, name: &str, values: &[f64], per_line: usize) {
    let _ = writeln!(out, "/* {comment} */");
    let _ = writeln!(
        out,
        "static const float {name}[{}] FTNAV_ROM = {{",
        values.len()
    );
    for chunk in values.chunks(per_line) {
        let line: Vec<String> = chunk.iter().map(|&v| c_float(v)).collect();
        let _ = writeln!(out, "    {},", line.join(", "));
    }
    out.push_str("};\n\n");
}

/// The arrays of the folded first fusion layer.
pub(super) fn fusion_arrays(out: &mut String, layer: &Layer, weights: &[f64]) {
    let f = fold_fusion(layer, weights);
    let (n, h) = (&layer.name, layer.outputs);
    rom_array(
        out,
        &format!(
            "{n}: {} -> {h}, tanh, folded. Per reading k and unit: the weights of o (right, \
             front, left; the d_o weights folded in), sin, cos, and the encoder speeds in \
             motor units",
            layer.inputs
        ),
        &format!("{n}_reading_w"),
        &f.reading,
        FOLDED_INPUTS,
    );
    rom_array(
        out,
        &format!("{n}: per unit, the weights of the reference reading o_0 (right, front, left)"),
        &format!("{n}_reference_w"),
        &f.reference,
        3,
    );
    rom_array(
        out,
        &format!(
            "{n}: per reading k and working mask (right 1, front 2, left 4) the sum of the \
             working sensors' xi weights for each unit; for k = 0 plus the bias"
        ),
        &format!("{n}_constant"),
        &f.constant,
        8,
    );
}

/// The fault-tolerant policy's state machine.
///
/// The fusion's first layer is folded ([`fold_fusion`]): call 1 starts its sums with the
/// reference reading o_0, calls 2–4 each add their reading's constant (bias and ξ by
/// working mask) and 7 products; ∇o is never formed. This changes the order and rounding
/// of the float sum (not its value in exact arithmetic): 192 multiply-adds and 288
/// additions fewer per policy step.
pub(super) fn fault_tolerant_step(out: &mut String, nets: &[Vec<Layer>]) {
    reset_and_perceive(out, nets);
    fuse_and_move(out, nets);
    step_function(out, nets);
}

/// The movement actions, `ftnav_reset` and `perceive` (the perception network from the
/// previous fused state to this step's three perception commands).
fn reset_and_perceive(out: &mut String, nets: &[Vec<Layer>]) {
    let w = widest(nets);
    let actions: Vec<String> = MOVEMENT_ACTIONS
        .iter()
        .map(|(l, r)| format!("{{{l}, {r}}}"))
        .collect();
    let _ = writeln!(
        out,
        "/* The 8 movement actions (left, right), motor units. */\n\
         static const int8_t MOVEMENT_ACTIONS[8][2] FTNAV_ROM = {{{actions}}};\n\
         \n\
         void ftnav_reset(ftnav_state *s)\n\
         {{\n\
         \x20   uint8_t i;\n\
         \x20   for (i = 0; i < {state}; ++i) s->fused[i] = 0.0f;\n\
         \x20   for (i = 0; i < {fh}; ++i) s->fusion_acc[i] = 0.0f;\n\
         \x20   for (i = 0; i < {pc}; ++i) s->perception[i] = 0;\n\
         \x20   for (i = 0; i < {rd}; ++i) s->perception_margin[i] = 0.0f;\n\
         \x20   s->phase = 0;\n\
         }}\n\
         \n\
         /* Three perception commands from the previous fused state. */\n\
         static void perceive(ftnav_state *s)\n\
         {{\n\
         \x20   float a[{w}], b[{w}], m0, m1;\n\
         \x20   uint8_t k;",
        actions = actions.join(", "),
        state = STATE,
        fh = FUSION_LAYERS[1],
        pc = 2 * READINGS,
        rd = READINGS,
    );
    let y = forward_code(out, &nets[1], "s->fused", "    ");
    let _ = writeln!(
        out,
        "    for (k = 0; k < {rd}; ++k) {{\n\
         \x20       s->perception[2 * k] = (int8_t)to_wheel({y}[2 * k], &m0);\n\
         \x20       s->perception[2 * k + 1] = (int8_t)to_wheel({y}[2 * k + 1], &m1);\n\
         \x20       s->perception_margin[k] = m0 < m1 ? m0 : m1;\n\
         \x20   }}\n\
         }}\n",
        rd = READINGS,
    );
}

/// `fuse_and_move`: the fusion network from the summed first layer to the new state, and
/// the movement network's best action and the gap to the second best.
fn fuse_and_move(out: &mut String, nets: &[Vec<Layer>]) {
    let w = widest(nets);
    let _ = writeln!(
        out,
        "/* Fuses the three readings into the state; returns the best movement action. */\n\
         static uint8_t fuse_and_move(ftnav_state *s, float *gap)\n\
         {{\n\
         \x20   float a[{w}], b[{w}], best = -INFINITY, second = -INFINITY;\n\
         \x20   uint8_t i, arg = 0;"
    );
    let f1 = &nets[0][1];
    let _ = writeln!(
        out,
        "    for (i = 0; i < {h}; ++i) a[i] = table_tanh(s->fusion_acc[i]);\n\
         \x20   dense({f1}_w, {f1}_b, a, {h}, {o}, b, 1);",
        f1 = f1.name,
        h = f1.inputs,
        o = f1.outputs,
    );
    let y = "b";
    let _ = writeln!(
        out,
        "    for (i = 0; i < {state}; ++i) s->fused[i] = {y}[i];",
        state = STATE
    );
    let y = forward_code(out, &nets[2], "s->fused", "    ");
    let _ = writeln!(
        out,
        "    for (i = 0; i < 8; ++i) {{\n\
         \x20       if ({y}[i] > best) {{\n\
         \x20           second = best;\n\
         \x20           best = {y}[i];\n\
         \x20           arg = i;\n\
         \x20       }} else if ({y}[i] > second) {{\n\
         \x20           second = {y}[i];\n\
         \x20       }}\n\
         \x20   }}\n\
         \x20   *gap = best - second;\n\
         \x20   return arg;\n\
         }}\n"
    );
}

/// `ftnav_step`: call 1 adds the reference reading and runs the perception network, calls
/// 2–4 add their reading's part of the fusion's first layer, and call 4 also moves.
fn step_function(out: &mut String, nets: &[Vec<Layer>]) {
    let _ = writeln!(
        out,
        "void ftnav_step(ftnav_state *s, const ftnav_observation *obs, ftnav_command *out)\n\
         {{\n\
         \x20   float r[{fi}];\n\
         \x20   uint8_t i;\n\
         \x20   range_inputs(obs, r);\n\
         \x20   if (s->phase == 0) {{\n\
         \x20       /* The reference reading o_0 (the first reading's d_o is o_1 - o_0). */\n\
         \x20       mac({f0}_reference_w, 3, r, 3, {fh}, s->fusion_acc, 1, NULL);\n\
         \x20       perceive(s);\n\
         \x20   }} else {{\n\
         \x20       /* Reading k's part of the fusion's first layer: its constant (by working\n\
         \x20          mask), then o, sin, cos and the encoder speeds. */\n\
         \x20       uint8_t mask = 0;\n\
         \x20       const float *c;\n\
         \x20       for (i = 0; i < 3; ++i) {{\n\
         \x20           if (obs->working[i]) mask |= (uint8_t)(1u << i);\n\
         \x20       }}\n\
         \x20       c = {f0}_constant + ((uint16_t)(s->phase - 1) * {masks} + mask) * {fh};\n\
         \x20       r[3] = sinf(obs->compass);\n\
         \x20       r[4] = cosf(obs->compass);\n\
         \x20       r[5] = obs->encoders[0];\n\
         \x20       r[6] = obs->encoders[1];\n\
         \x20       mac({f0}_reading_w + (uint16_t)(s->phase - 1) * {per_reading}, {fi}, r, {fi}, {fh},\n\
         \x20           s->fusion_acc, 0, c);\n\
         \x20   }}\n\
         \x20   if (s->phase < {rd}) {{\n\
         \x20       out->left = s->perception[2 * s->phase];\n\
         \x20       out->right = s->perception[2 * s->phase + 1];\n\
         \x20       out->hold_ms = {per};\n\
         \x20       out->kind = FTNAV_PERCEIVE;\n\
         \x20       out->margin = s->perception_margin[s->phase];\n\
         \x20       ++s->phase;\n\
         \x20   }} else {{\n\
         \x20       float gap;\n\
         \x20       uint8_t arg = fuse_and_move(s, &gap);\n\
         \x20       out->left = FTNAV_RD_I8(&MOVEMENT_ACTIONS[arg][0]);\n\
         \x20       out->right = FTNAV_RD_I8(&MOVEMENT_ACTIONS[arg][1]);\n\
         \x20       out->hold_ms = {mov};\n\
         \x20       out->kind = FTNAV_MOVE;\n\
         \x20       out->margin = gap;\n\
         \x20       s->phase = 0;\n\
         \x20   }}\n\
         }}",
        fi = FOLDED_INPUTS,
        masks = MASKS,
        per_reading = FUSION_LAYERS[1] * FOLDED_INPUTS,
        rd = READINGS,
        f0 = nets[0][0].name,
        fh = FUSION_LAYERS[1],
        per = ms(PERCEPTION_SECONDS),
        mov = ms(MOVE_SECONDS),
    );
}
