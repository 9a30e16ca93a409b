//! The simple policy's `ftnav_reset` and `ftnav_step`.

use super::layers::{forward_code, ms, widest, Layer};
use std::fmt::Write;

/// `ftnav_reset` and `ftnav_step` of the simple policy: one network call per step.
pub(super) fn simple_step(out: &mut String, nets: &[Vec<Layer>]) {
    let w = widest(nets);
    let _ = writeln!(
        out,
        "void ftnav_reset(ftnav_state *s)\n\
         {{\n\
         \x20   uint8_t i;\n\
         \x20   for (i = 0; i < 3; ++i) s->prev_o[i] = 0.0f;\n\
         \x20   s->has_prev = 0;\n\
         }}\n\
         \n\
         void ftnav_step(ftnav_state *s, const ftnav_observation *obs, ftnav_command *out)\n\
         {{\n\
         \x20   float x[8], a[{w}], b[{w}], m0, m1;\n\
         \x20   uint8_t i;\n\
         \x20   range_inputs(obs, x);\n\
         \x20   for (i = 0; i < 3; ++i) {{\n\
         \x20       x[3 + i] = s->has_prev ? x[i] - s->prev_o[i] : 0.0f;\n\
         \x20       s->prev_o[i] = x[i];\n\
         \x20   }}\n\
         \x20   s->has_prev = 1;\n\
         \x20   x[6] = obs->encoders[0] / (float)FTNAV_MAX_COMMAND;\n\
         \x20   x[7] = obs->encoders[1] / (float)FTNAV_MAX_COMMAND;"
    );
    let y = forward_code(out, &nets[0], "x", "    ");
    let _ = writeln!(
        out,
        "    out->left = to_wheel({y}[0], &m0);\n\
         \x20   out->right = to_wheel({y}[1], &m1);\n\
         \x20   out->hold_ms = {hold};\n\
         \x20   out->kind = FTNAV_MOVE;\n\
         \x20   out->margin = m0 < m1 ? m0 : m1;\n\
         }}",
        hold = ms(4.0),
    );
}
