//! # ftnav-sim
//!
//! An exact, fast and deterministic 2D simulator of a small differential-drive robot with
//! three ultrasonic range sensors, and the obstacle-avoidance / coverage task around it.
//!
//! Which module holds what:
//!
//! | module | contents |
//! |---|---|
//! | [`geom`] | points, segments, boxes, poses |
//! | [`world`] | walls with a grid broadphase; perfect mazes; arenas; map files; start poses |
//! | [`collision`] | exact swept-circle tests of the robot footprint along lines and arcs |
//! | [`sensor`] | exact ultrasonic cone ranges and the beam noise model |
//! | [`robot`] | differential-drive kinematics, motor lag and noise, encoders, compass |
//! | [`faults`] | sensor and motor faults with their timing, and the named working-sensor masks |
//! | [`detect`] | the online fault detector (ξ̂) and where the policy's ξ comes from |
//! | [`coverage`] | coverage grids updated along the robot's path |
//! | [`env`](mod@env) | the task environment (`reset` / `step`, the episode loop) |
//! | [`reward`] | the reward of every move (SPEC §5), its optional shaping terms and collision penalty, the presets' rewards as named constructors |
//! | [`check`] | configuration errors, the range checks of every configuration struct, TOML loading |
//! | [`config`] | the simulator's configuration (`SimConfig`, `EpisodeConfig`) over the parts' configurations |
//! | [`names`] | reading the named types' names back (`FromStr`) and the error of an unknown name |
//! | [`files`] | reading input files (regular files only, bounded) and the atomic write |
//! | [`rng`] | seeded random streams |
//! | [`workload`] | reference workloads for speed measurements |
//!
//! The crate has no command-line, plotting or progress-bar dependencies, so that bindings
//! and embedded exports can use it alone.

pub mod check;
pub mod collision;
pub mod config;
pub mod coverage;
pub mod detect;
pub mod env;
pub mod faults;
pub mod files;
pub mod geom;
pub mod names;
pub mod record;
pub mod reward;
pub mod rng;
pub mod robot;
pub mod sensor;
pub mod workload;
pub mod world;

pub use check::ConfigError;
pub use geom::{Aabb, Pose, Segment, Vec2};
pub use world::World;
