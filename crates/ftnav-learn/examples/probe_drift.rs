use ftnav_learn::policy::file::PolicyFile;
use ftnav_sim::env::{Env, ResetOptions, SimConfig};
use ftnav_sim::faults::FaultSpec;
use std::sync::Arc;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let file = PolicyFile::load(std::path::Path::new(&a[1])).unwrap();
    let spec = FaultSpec::parse(&a[2]).unwrap();
    let sim = SimConfig::default();
    let mut env = Env::new(sim.clone()).unwrap();
    let mut hist = std::collections::BTreeMap::new();
    for maze in 2020..2030u64 {
        env.set_world(Arc::new(sim.world.build(&sim.maze, maze).unwrap()));
        for e in 0..100u64 {
            let mut p = file.policy();
            p.reset();
            let opts = ResetOptions {
                faults: spec.clone(),
                ..ResetOptions::from_seed(maze * 1000 + e)
            };
            let mut obs = env.reset_with(&opts).unwrap();
            let mut first_flag = None;
            let mut unflags = 0;
            let mut prev = true;
            let mut death = None;
            for k in 0..60 {
                let s = p.run_step(&mut env, &obs);
                let f = s.info.detected[1];
                if !f && first_flag.is_none() {
                    first_flag = Some(k);
                }
                if f && !prev {
                    unflags += 1;
                }
                prev = f;
                if s.done() {
                    if s.info.collided {
                        death = Some(k);
                    }
                    break;
                }
                obs = s.observation;
            }
            let key = (
                death.map(|d| d / 5 * 5),
                first_flag.map(|f| f.min(30) / 3 * 3),
                unflags.min(3),
            );
            *hist.entry(key).or_insert(0) += 1;
        }
    }
    println!("(death bucket, first flag bucket, unflag count) -> episodes");
    for (k, v) in hist {
        println!("{k:?} {v}");
    }
}
