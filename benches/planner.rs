//! Offline planner speed: the median time to plan each of a set of commands over the demo
//! rooms (plain std::time loop; `cargo bench --bench planner`).

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use editroom::planner::{Planner, RulesPlanner};
use editroom::scene;

const COMMANDS: &[(&str, &str)] = &[
    ("bedroom", "move the bed 30 cm to the left"),
    ("bedroom", "rotate the chair to face the bed"),
    ("bedroom", "make the wardrobe twice as big"),
    ("bedroom", "swap the bed for a bigger one and put a nightstand on its left"),
    ("bedroom", "add a small white nightstand next to the bed"),
    ("bedroom", "remove the nightstand closest to the desk"),
    ("bedroom", "turn the chair 45 degrees, shift it 20 cm left; then make it 10% bigger"),
    ("bedroom", "remove the nightstand"),
    ("living_room", "move the coffee table and both armchairs forward 20cm"),
    ("living_room", "replace the sofa with an l-shaped sofa"),
    ("living_room", "remove the light above the coffee table"),
    ("dining_room", "move the dining table and all the chairs 0.5 m left"),
    ("dining_room", "move the back left chair back 10 cm"),
    ("dining_room", "remove the lamp above the table"),
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let planner = RulesPlanner::new();
    let iters = 300;
    let mut medians = Vec::new();
    println!("offline planner, median of {iters} runs per command");
    for (room, cmd) in COMMANDS {
        let s = scene::load(&root.join(format!("assets/scenes/{room}.room.json"))).expect("demo room");
        for _ in 0..20 {
            let _ = black_box(planner.plan(black_box(&s), black_box(cmd)));
        }
        let mut times: Vec<Duration> = (0..iters)
            .map(|_| {
                let t = Instant::now();
                let _ = black_box(planner.plan(black_box(&s), black_box(cmd)));
                t.elapsed()
            })
            .collect();
        times.sort();
        let median = times[times.len() / 2];
        medians.push(median);
        println!("  {:>9.1} µs  [{room}] {cmd}", median.as_secs_f64() * 1e6);
    }
    medians.sort();
    let overall = medians[medians.len() / 2];
    let worst = medians.last().copied().unwrap_or_default();
    println!(
        "median over commands: {:.1} µs; slowest command: {:.1} µs",
        overall.as_secs_f64() * 1e6,
        worst.as_secs_f64() * 1e6
    );
}
