//! The online fault detector in C: the same integer rules as
//! [`ftnav_sim::detect::FaultDetector`], with its parameters baked in, so that a robot
//! computes the ξ̂ the simulator computed on the same readings and commands.

use ftnav_sim::detect::{DetectorParams, SelfTestConfig};
use ftnav_sim::robot::RobotConfig;
use std::fmt::Write;

/// The detector's part of the header: its parameters, its state, its functions and the
/// self-test's timing (`test` on `robot`, whose calibration the policy was trained with).
pub(super) fn header_part(
    p: &DetectorParams,
    max_range_m: f64,
    test: &SelfTestConfig,
    robot: &RobotConfig,
) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "/*\n\
         * The online fault detector (ftnav_sim::detect, integers only, so ftnav and the robot\n\
         * agree bit for bit): call ftnav_detector_update() at every reading, with the readings\n\
         * in whole millimetres and the command held since the previous reading. It returns\n\
         * xi-hat, which sensors to trust; pass it as `working` and give an untrusted sensor's\n\
         * range as FTNAV_MAX_RANGE_M, as ftnav does. Rules per sensor: no echo (a reading at the\n\
         * maximum adds FTNAV_DET_NO_ECHO_GAIN to a score, an echo takes FTNAV_DET_ECHO_DECAY\n\
         * off, capped at FTNAV_DET_SCORE_CAP; flagged from FTNAV_DET_FLAG_SCORE until the score\n\
         * is 0) and no change while moving (a reading within FTNAV_DET_REPEAT_TOL_MM of the\n\
         * previous one after at least FTNAV_DET_MIN_MOTION (|left| + |right|) x ms of motion\n\
         * lengthens a streak, any other change ends it; flagged while the streak is at least\n\
         * FTNAV_DET_REPEAT_STREAK).\n\
         *\n\
         * The self-test (the fault-tolerant policy, after every FTNAV_SELF_TEST_PERIOD policy\n\
         * steps, before the next step's first call): keep the latest reading's snapshot\n\
         * (readings in mm, compass in mrad), turn on the spot to the left, (-SPEED, +SPEED),\n\
         * for FTNAV_SELF_TEST_TURN_MS and read, then back, (+SPEED, -SPEED), for\n\
         * FTNAV_SELF_TEST_BACK_MS and read; pass each reading to ftnav_detector_update() as\n\
         * usual and then the three snapshots to ftnav_detector_cross_check(). A quarter turn\n\
         * puts each sensor where its neighbour looked: a self-test in which a sensor reads at\n\
         * least FTNAV_DET_CROSS_MARGIN_MM longer than the others looking its way, in every\n\
         * comparison, adds their number to an evidence score (capped at\n\
         * FTNAV_DET_CROSS_SCORE_CAP), one in which it does not takes their number off; the\n\
         * sensor is not trusted from FTNAV_DET_CROSS_FLAG_PAIRS until the score is back to 0\n\
         * (a turn the compass measures more than FTNAV_DET_TURN_TOL_MRAD off a quarter is not\n\
         * compared).\n\
         */\n\
         #define FTNAV_DET_MAX_MM {max_mm}UL\n\
         #define FTNAV_DET_NO_ECHO_GAIN {gain}u\n\
         #define FTNAV_DET_ECHO_DECAY {decay}u\n\
         #define FTNAV_DET_FLAG_SCORE {flag}u\n\
         #define FTNAV_DET_SCORE_CAP {cap}u\n\
         #define FTNAV_DET_REPEAT_TOL_MM {tol}UL\n\
         #define FTNAV_DET_REPEAT_STREAK {streak}u\n\
         #define FTNAV_DET_MIN_MOTION {motion}UL\n\
         #define FTNAV_DET_CROSS_MARGIN_MM {margin}L\n\
         #define FTNAV_DET_TURN_TOL_MRAD {turn_tol}\n\
         #define FTNAV_DET_CROSS_FLAG_PAIRS {flag_pairs}u\n\
         #define FTNAV_DET_CROSS_SCORE_CAP {score_cap}u\n\
         {self_test}         \n\
         /** What the detector keeps of one sensor. */\n\
         typedef struct {{\n\
         \x20   uint32_t last_mm;    /* previous reading below the maximum */\n\
         \x20   uint16_t score;      /* no-echo evidence */\n\
         \x20   uint16_t streak;     /* repeats after motion */\n\
         \x20   uint16_t long_pairs; /* self-test evidence of reading long */\n\
         \x20   uint8_t has_last;    /* last_mm is set */\n\
         \x20   uint8_t no_echo;     /* the no-echo flag */\n\
         \x20   uint8_t reads_long;  /* the self-test's flag */\n\
         }} ftnav_sensor_track;\n\
         \n\
         /** The detector of one robot; owned by the caller. */\n\
         typedef struct {{\n\
         \x20   ftnav_sensor_track sensors[3]; /* right, front, left */\n\
         }} ftnav_detector;\n\
         \n\
         /** Forgets everything: every sensor trusted. */\n\
         void ftnav_detector_reset(ftnav_detector *d);\n\
         \n\
         /** One reading of the three sensors (mm; right, front, left) after holding\n\
         \x20*  (left, right) for held_ms; writes xi-hat (1 = trust) into trusted. */\n\
         void ftnav_detector_update(ftnav_detector *d, const uint32_t readings_mm[3],\n\
         \x20                          int16_t left, int16_t right, uint32_t held_ms,\n\
         \x20                          uint8_t trusted[3]);\n\
         \n\
         {cross_check}\
         /** A reading in metres as whole millimetres (rounded; negative reads 0). */\n\
         uint32_t ftnav_to_mm(float metres);\n\
         \n\
         /** A heading in radians as whole milliradians (rounded). */\n\
         int16_t ftnav_to_mrad(float radians);\n\
         \n",
        max_mm = ftnav_sim::detect::to_mm(max_range_m),
        gain = p.no_echo_gain,
        decay = p.echo_decay,
        flag = p.flag_score,
        cap = p.score_cap,
        tol = p.repeat_tolerance_mm,
        streak = p.repeat_streak,
        motion = p.min_motion,
        margin = p.cross_margin_mm,
        turn_tol = p.turn_tolerance_mrad,
        flag_pairs = p.cross_flag_pairs,
        score_cap = p.cross_score_cap,
        self_test = self_test_defines(test, robot),
        cross_check = CROSS_CHECK_DECLARATIONS,
    );
    h
}

/// The header's self-test snapshot and cross-check.
const CROSS_CHECK_DECLARATIONS: &str = "\
/** The readings (mm; right, front, left) and the compass (mrad) at one moment. */
typedef struct {
    uint32_t readings_mm[3];
    int16_t heading_mrad;
} ftnav_snapshot;

/** After a self-test's turn back (and its ftnav_detector_update): compares the
 *  snapshots before the turn, after it and after the turn back; writes xi-hat. */
void ftnav_detector_cross_check(ftnav_detector *d, const ftnav_snapshot *before,
                                const ftnav_snapshot *turned,
                                const ftnav_snapshot *after, uint8_t trusted[3]);

";

/// The self-test's period, wheel speed and turn times (by `robot`'s calibration).
fn self_test_defines(test: &SelfTestConfig, robot: &RobotConfig) -> String {
    let ms = |lag_steps| (test.turn_seconds(robot, lag_steps) * 1000.0).round() as u32;
    format!(
        "#define FTNAV_SELF_TEST_PERIOD {}u\n\
         #define FTNAV_SELF_TEST_SPEED {}\n\
         #define FTNAV_SELF_TEST_TURN_MS {}u\n\
         #define FTNAV_SELF_TEST_BACK_MS {}u\n",
        test.period,
        test.turn_speed(robot),
        ms(1),
        ms(2)
    )
}

/// The detector's code.
pub(super) const SOURCE: &str = r#"
void ftnav_detector_reset(ftnav_detector *d)
{
    uint8_t i;
    for (i = 0; i < 3; ++i) {
        d->sensors[i].last_mm = 0;
        d->sensors[i].score = 0;
        d->sensors[i].streak = 0;
        d->sensors[i].long_pairs = 0;
        d->sensors[i].has_last = 0;
        d->sensors[i].no_echo = 0;
        d->sensors[i].reads_long = 0;
    }
}

static uint8_t ftnav_distrusted(const ftnav_sensor_track *t)
{
    return (uint8_t)(t->no_echo || t->streak >= FTNAV_DET_REPEAT_STREAK || t->reads_long);
}

void ftnav_detector_update(ftnav_detector *d, const uint32_t readings_mm[3],
                           int16_t left, int16_t right, uint32_t held_ms,
                           uint8_t trusted[3])
{
    uint32_t units = (uint32_t)(left < 0 ? -(int32_t)left : left)
                   + (uint32_t)(right < 0 ? -(int32_t)right : right);
    uint8_t moved;
    uint8_t i;
    /* units x held_ms, saturating at 2^32 - 1 as ftnav does. */
    if (units != 0 && held_ms > 0xffffffffUL / units) {
        moved = 1;
    } else {
        moved = units * held_ms >= FTNAV_DET_MIN_MOTION;
    }
    for (i = 0; i < 3; ++i) {
        ftnav_sensor_track *t = &d->sensors[i];
        uint32_t mm = readings_mm[i];
        if (mm >= FTNAV_DET_MAX_MM) {
            uint32_t s = (uint32_t)t->score + FTNAV_DET_NO_ECHO_GAIN;
            t->score = (uint16_t)(s > FTNAV_DET_SCORE_CAP ? FTNAV_DET_SCORE_CAP : s);
        } else {
            uint32_t diff;
            t->score = (uint16_t)(t->score > FTNAV_DET_ECHO_DECAY ? t->score - FTNAV_DET_ECHO_DECAY : 0);
            diff = t->has_last ? (t->last_mm > mm ? t->last_mm - mm : mm - t->last_mm) : 0;
            if (t->has_last && diff <= FTNAV_DET_REPEAT_TOL_MM) {
                if (moved && t->streak < 0xffffu) ++t->streak;
            } else {
                t->streak = 0;
            }
            t->last_mm = mm;
            t->has_last = 1;
        }
        if (t->score >= FTNAV_DET_FLAG_SCORE) {
            t->no_echo = 1;
        } else if (t->score == 0) {
            t->no_echo = 0;
        }
        trusted[i] = (uint8_t)!ftnav_distrusted(t);
    }
}

/* a - b wrapped into (-pi, pi], milliradians (6283 to a turn). */
static int16_t ftnav_turn_between(int16_t a, int16_t b)
{
    int16_t d = (int16_t)(((int32_t)a - (int32_t)b) % 6283);
    if (d > 3141) d = (int16_t)(d - 6283);
    else if (d <= -3141) d = (int16_t)(d + 6283);
    return d;
}

typedef struct {
    uint16_t pairs, longer, shorter;
} ftnav_cross_count;

static void ftnav_compare(ftnav_cross_count count[3], const uint8_t heard[3],
                          uint8_t s, uint32_t a, uint8_t o, uint32_t b)
{
    int32_t d;
    if (a >= FTNAV_DET_MAX_MM || b >= FTNAV_DET_MAX_MM || !heard[s] || !heard[o]) return;
    d = (int32_t)a - (int32_t)b;
    ++count[s].pairs;
    ++count[o].pairs;
    if (d >= FTNAV_DET_CROSS_MARGIN_MM) { ++count[s].longer; ++count[o].shorter; }
    if (-d >= FTNAV_DET_CROSS_MARGIN_MM) { ++count[o].longer; ++count[s].shorter; }
}

void ftnav_detector_cross_check(ftnav_detector *d, const ftnav_snapshot *before,
                                const ftnav_snapshot *turned,
                                const ftnav_snapshot *after, uint8_t trusted[3])
{
    ftnav_cross_count count[3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    uint8_t heard[3];
    const ftnav_snapshot *sides[2];
    uint8_t i, front_short;
    sides[0] = before;
    sides[1] = after;
    for (i = 0; i < 3; ++i) {
        const ftnav_sensor_track *t = &d->sensors[i];
        heard[i] = (uint8_t)!(t->no_echo || t->streak >= FTNAV_DET_REPEAT_STREAK);
    }
    for (i = 0; i < 2; ++i) {
        int16_t turn = ftnav_turn_between(turned->heading_mrad, sides[i]->heading_mrad);
        int16_t off = (int16_t)(turn - 1571);
        if (off < 0) off = (int16_t)-off;
        if (off <= FTNAV_DET_TURN_TOL_MRAD) {
            /* right 0, front 1, left 2 */
            ftnav_compare(count, heard, 1, sides[i]->readings_mm[1], 0, turned->readings_mm[0]);
            ftnav_compare(count, heard, 2, sides[i]->readings_mm[2], 1, turned->readings_mm[1]);
        }
    }
    front_short = (uint8_t)(count[1].pairs >= 2 && count[1].shorter == count[1].pairs);
    for (i = 0; i < 3; ++i) {
        ftnav_sensor_track *t = &d->sensors[i];
        if (count[i].pairs >= 2) {
            uint8_t is_long = (uint8_t)(count[i].longer == count[i].pairs
                                        && !(i != 1 && front_short));
            if (is_long) {
                uint32_t n = (uint32_t)t->long_pairs + count[i].pairs;
                t->long_pairs = (uint16_t)(n > FTNAV_DET_CROSS_SCORE_CAP ? FTNAV_DET_CROSS_SCORE_CAP : n);
            } else {
                t->long_pairs = (uint16_t)(t->long_pairs > count[i].pairs
                                           ? t->long_pairs - count[i].pairs : 0);
            }
            if (t->long_pairs >= FTNAV_DET_CROSS_FLAG_PAIRS) {
                t->reads_long = 1;
            } else if (t->long_pairs == 0) {
                t->reads_long = 0;
            }
        }
        trusted[i] = (uint8_t)!ftnav_distrusted(t);
    }
}

uint32_t ftnav_to_mm(float metres)
{
    float mm = metres * 1000.0f + 0.5f;
    if (!(mm >= 1.0f)) return 0;
    if (mm >= 4294967040.0f) return 0xffffffffUL;
    return (uint32_t)mm;
}

int16_t ftnav_to_mrad(float radians)
{
    float m = radians * 1000.0f;
    if (!(m == m)) return 0;
    if (m > 4000.0f) m = 4000.0f;
    if (m < -4000.0f) m = -4000.0f;
    return (int16_t)(m < 0.0f ? m - 0.5f : m + 0.5f);
}
"#;
