//! Quick timings of maze generation (best of 9 rounds, to shrug off other load); the
//! criterion bench `maze/generate_and_build_world` measures the same with statistics.
//!
//! `cargo run --release --example maze_timing -p ftnav-sim`

use ftnav_sim::world::maze::{Maze, MazeConfig};
use ftnav_sim::World;

fn main() {
    use std::hint::black_box;
    use std::time::Instant;
    fn best_us(mut f: impl FnMut(u64)) -> f64 {
        let n = 20_000u64;
        (0..9)
            .map(|round| {
                let t = Instant::now();
                for s in 0..n {
                    f(round * n + s);
                }
                t.elapsed().as_secs_f64() / n as f64 * 1e6
            })
            .fold(f64::INFINITY, f64::min)
    }
    let c = MazeConfig::default();
    let gen = best_us(|s| drop(black_box(Maze::generate(&c, black_box(s)))));
    let walls = best_us(|s| drop(black_box(Maze::generate(&c, black_box(s)).walls())));
    let world = best_us(|s| drop(black_box(Maze::generate(&c, black_box(s)).to_world())));
    let w = Maze::generate(&c, 0).walls();
    let grid = best_us(|_| drop(black_box(World::new(black_box(w.clone())).unwrap())));
    let segs: usize = (0..1000).map(|s| Maze::generate(&c, s).walls().len()).sum();
    println!(
        "generate {gen:.2} µs; generate + walls {walls:.2} µs ({:.1} segments); \
         generate + to_world {world:.2} µs; World::new alone {grid:.2} µs",
        segs as f64 / 1000.0
    );
}
