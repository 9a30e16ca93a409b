//! Trains the simple policy for a few CMA-ES generations (a small population and few
//! episodes, to finish in seconds) and prints each generation's record.
//!
//! `cargo run --release --example train_generations -p ftnav-learn`

use ftnav_learn::policy::file::Architecture;
use ftnav_learn::train::{TrainConfig, Trainer};
use ftnav_sim::env::SimConfig;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = TrainConfig {
        generations: 5,
        fine_tune_generations: 2,
        population: 8,
        episodes_per_candidate: 2,
        hall_of_fame: 4,
        validation_episodes: 8,
        seed: 42,
        ..TrainConfig::paper(Architecture::Simple)
    };
    let mut trainer = Trainer::new(config, SimConfig::default())?;
    while !trainer.is_done() {
        if let Some(r) = trainer.step()? {
            println!(
                "generation {:2} ({}): best {:8.2}, mean {:8.2}, σ {:.4}",
                r.generation,
                r.phase.name(),
                r.best,
                r.mean,
                r.sigma
            );
        }
    }
    let chosen = trainer
        .chosen()
        .expect("a finished run has chosen a solution");
    println!(
        "chosen: validation score {:.2} after generation {}",
        chosen.score, chosen.generation
    );
    print!("{}", trainer.training_csv());
    Ok(())
}
