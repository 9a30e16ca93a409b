//! The text of `ftnav_policy.h`: the interface of the generated policy, its units and,
//! per architecture, its timing and state.

use super::layers::{ms, provenance, HEADER_NAME};
use crate::literal::c_float;
use crate::policy::PolicySummary;
use ftnav_learn::policy::fault_tolerant::{
    FUSION_LAYERS, MOVE_SECONDS, PERCEPTION_SECONDS, READINGS, STATE,
};
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::policy::simple::MAX_COMMAND;
use std::fmt::Write;

/// The header's paragraph on timing: how `ftnav_step()` is called in one policy step.
fn step_doc(arch: Architecture) -> String {
    match arch {
        Architecture::Simple => format!(
            "* Timing: one policy step holds one command for {move_ms} ms. Call ftnav_step()\n\
             * once per step with the reading taken at the end of the previous command (the\n\
             * first call after ftnav_reset() gets the first reading), and hold the returned\n\
             * command for hold_ms. Every command has kind FTNAV_MOVE. This policy does not\n\
             * use the working mask or the compass.\n",
            move_ms = ms(4.0),
        ),
        Architecture::FaultTolerant => format!(
            "* Timing: one policy step lasts {total} ms and takes four calls of ftnav_step(),\n\
             * each with the reading taken at the end of the previous command:\n\
             *   call 1  reading after the last movement (or the first reading): the\n\
             *           perception network maps the previous fused state to three\n\
             *           perception commands; returns the first (FTNAV_PERCEIVE, {per} ms);\n\
             *   call 2  perception reading 1: returns perception command 2 ({per} ms);\n\
             *   call 3  perception reading 2: returns perception command 3 ({per} ms);\n\
             *   call 4  perception reading 3: the fusion network maps the three readings\n\
             *           to a new state, the movement network picks one of 8 actions;\n\
             *           returns it (FTNAV_MOVE, {mov} ms).\n\
             * Call 1 starts the fusion's first layer with the reference reading and calls\n\
             * 2-4 each add their reading's part, so the work is spread over the step (the\n\
             * layer is folded: d_o's weights are merged into o's, xi's and the bias into\n\
             * one constant per reading and working mask).\n\
             * Only readings 1-3 enter the fusion network; the reading of call 1 is the\n\
             * reference of the first reading's change (d_o). The compass and working mask\n\
             * are used by calls 2-4.\n",
            total = ms(READINGS as f64 * PERCEPTION_SECONDS + MOVE_SECONDS),
            per = ms(PERCEPTION_SECONDS),
            mov = ms(MOVE_SECONDS),
        ),
    }
}

/// The `ftnav_state` type of an architecture.
fn state_struct(arch: Architecture) -> String {
    match arch {
        Architecture::Simple => "typedef struct {\n\
             \x20   float prev_o[3];   /* the previous normalised reading, for its change d_o */\n\
             \x20   uint8_t has_prev;  /* 0 until the first reading after ftnav_reset() */\n\
             } ftnav_state;\n"
            .to_string(),
        Architecture::FaultTolerant => format!(
            "typedef struct {{\n\
             \x20   uint8_t phase;              /* the next call: 0 = call 1, ..., 3 = call 4 */\n\
             \x20   float fused[{state}];              /* fused state of the previous policy step */\n\
             \x20   float fusion_acc[{fh}];          /* the fusion's first layer, summed reading by reading */\n\
             \x20   int8_t perception[{pc}];          /* this step's perception commands (l, r) x 3 */\n\
             \x20   float perception_margin[{rd}];    /* their distances from a rounding boundary */\n\
             }} ftnav_state;\n",
            state = STATE,
            fh = FUSION_LAYERS[1],
            pc = 2 * READINGS,
            rd = READINGS,
        ),
    }
}

/// The generated header (before [`comment_margins`](super::layers::comment_margins)).
pub(super) fn header_text(p: &PolicySummary) -> String {
    let mut h = provenance(p, HEADER_NAME);
    let arch = p.architecture;
    let step_doc = step_doc(arch);
    let _ = write!(
        h,
        "#ifndef FTNAV_POLICY_H\n\
         #define FTNAV_POLICY_H\n\
         \n\
         /*\n\
         * The {arch} policy as dependency-free C99: no malloc, no writable globals, no libm\n\
         * beyond sinf and cosf (tanh is a table of quadratics within 4e-7 of tanh, over\n\
         * three times faster than avr-libc's tanhf). Arithmetic is float (ftnav computes in double: a\n\
         * command can differ only where ftnav's value lies within about 1e-4 of a rounding\n\
         * or arg-max boundary; the command's margin says how close it was). On AVR the\n\
         * weights and the tanh table live in program memory (PROGMEM).\n\
         *\n\
         * Units and conventions (as in the ftnav simulator):\n\
         *   ranges_m    ultrasonic ranges in metres, order right (-90 deg), front (0 deg),\n\
         *               left (+90 deg), measured from the robot's rim; clamped to\n\
         *               [0, FTNAV_MAX_RANGE_M]. A dead sensor or a missing echo reads\n\
         *               FTNAV_MAX_RANGE_M.\n\
         *   working     1 if the sensor works, 0 if it is known dead (xi), same order.\n\
         *   encoders    measured mean wheel speeds over the last command (left, right),\n\
         *               motor units; 0, 0 before the first command.\n\
         *   compass     heading in radians, counter-clockwise; any zero (the policy sees\n\
         *               sin and cos).\n\
         *   commands    wheel speeds (left, right), integer motor units in\n\
         *               [-FTNAV_MAX_COMMAND, FTNAV_MAX_COMMAND]; FTNAV_SPEED_PER_UNIT m/s per unit.\n\
         *\n\
         {step_doc}\
         */\n\
         \n\
         #include <stdint.h>\n\
         \n\
         #ifdef __cplusplus\n\
         extern \"C\" {{\n\
         #endif\n\
         \n\
         /** Architecture of the exported policy. */\n\
         #define FTNAV_ARCHITECTURE \"{arch}\"\n\
         /** Maximum ultrasonic range, metres (readings are divided by it). */\n\
         #define FTNAV_MAX_RANGE_M {max_range}\n\
         /** Largest wheel command, motor units. */\n\
         #define FTNAV_MAX_COMMAND {max_cmd}\n\
         /** Wheel speed of one motor unit in the simulator, m/s (a calibration target). */\n\
         #define FTNAV_SPEED_PER_UNIT {spu}\n\
         /** Calls of ftnav_step() per policy step. */\n\
         #define FTNAV_CALLS_PER_STEP {calls}\n\
         /** Kind of a command: a movement (the policy's action). */\n\
         #define FTNAV_MOVE 0\n\
         /** Kind of a command: a perception move, followed by a reading. */\n\
         #define FTNAV_PERCEIVE 1\n\
         \n",
        arch = arch.name(),
        max_range = c_float(p.max_range),
        max_cmd = MAX_COMMAND as i32,
        spu = c_float(p.speed_per_unit),
        calls = match arch {
            Architecture::Simple => 1,
            Architecture::FaultTolerant => READINGS + 1,
        },
    );
    declarations(&mut h, p);
    h
}

/// The header's types and function declarations, after its constants.
fn declarations(h: &mut String, p: &PolicySummary) {
    let state = state_struct(p.architecture);
    let _ = write!(
        h,
        "/** What the robot measured at the end of the previous command. */\n\
         typedef struct {{\n\
         \x20   float ranges_m[3];   /* right, front, left; metres */\n\
         \x20   uint8_t working[3];  /* right, front, left; 1 = works */\n\
         \x20   float encoders[2];   /* left, right; motor units */\n\
         \x20   float compass;       /* radians, counter-clockwise */\n\
         }} ftnav_observation;\n\
         \n\
         /** What to do until the next call. */\n\
         typedef struct {{\n\
         \x20   int16_t left;        /* motor units */\n\
         \x20   int16_t right;       /* motor units */\n\
         \x20   uint16_t hold_ms;    /* hold the command this long, then read and call again */\n\
         \x20   uint8_t kind;        /* FTNAV_MOVE or FTNAV_PERCEIVE */\n\
         \x20   float margin;        /* distance of the decision from a boundary: the nearest\n\
         \x20                           pre-rounding wheel value (motor units) to a rounding\n\
         \x20                           step, or the gap between the two best movement scores */\n\
         }} ftnav_command;\n\
         \n\
         {detector}\
         {trim}\
         /** Everything the policy remembers between calls; owned by the caller. */\n\
         {state}\
         \n\
         /** Starts an episode: forgets the previous reading and state. */\n\
         void ftnav_reset(ftnav_state *s);\n\
         \n\
         /** One call: the reading at the end of the previous command in, the next command out. */\n\
         void ftnav_step(ftnav_state *s, const ftnav_observation *obs, ftnav_command *out);\n\
         \n\
         #ifdef __cplusplus\n\
         }}\n\
         #endif\n\
         \n\
         #endif /* FTNAV_POLICY_H */\n",
        detector = super::detector::header_part(
            &ftnav_sim::detect::DetectorParams::default(),
            p.max_range,
            &ftnav_sim::detect::SelfTestConfig::default(),
            &ftnav_sim::robot::RobotConfig {
                speed_per_unit: p.speed_per_unit,
                ..ftnav_sim::robot::RobotConfig::default()
            },
        ),
        trim = super::trim::header_part(&ftnav_sim::robot::WheelTrimConfig::default()),
    );
}
