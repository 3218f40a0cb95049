//! Long fuzzing campaigns over every parser of user input (the suite runs a short one):
//!
//!     cargo run --release --example fuzz -- [INPUTS_PER_PARSER] [SEED] [PARSER]
//!     cargo run --release --example fuzz -- replay FILE...
//!
//! Prints, per parser, the inputs run, how many were accepted, refused or failed, the slowest
//! and what the read-backs did; then every distinct failure (a panic, a slow input, a
//! multi-line error, a read-back mismatch), its input minimized and saved under
//! target/fuzz-crashes. The campaign goes on past failures and exits 1 if there were any.
//! `replay` runs saved inputs (named TARGET-…, as in tests/data/fuzz) through their target and
//! says how each ends.

#[path = "../tests/common/fuzz.rs"]
mod fuzz;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).is_some_and(|a| a == "replay") {
        let targets = fuzz::targets();
        let mut failed = false;
        for path in &args[2..] {
            let name = std::path::Path::new(path).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let Some(t) = targets.iter().find(|t| name.split_once('-').is_some_and(|(p, _)| p == t.name)) else {
                println!("{path}: no target named by the file's name");
                failed = true;
                continue;
            };
            let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
            match fuzz::replay(t, &bytes) {
                Ok(true) => println!("{path}: {}: accepted", t.name),
                Ok(false) => println!("{path}: {}: refused: {}", t.name, fuzz::refusal(t, &bytes)),
                Err(e) => {
                    println!("{path}: {}: FAILED {e}", t.name);
                    failed = true;
                }
            }
        }
        std::process::exit(i32::from(failed));
    }
    let inputs: usize = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(1);
    let only = args.get(3);
    let crashes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-crashes");
    let mut found = Vec::new();
    for t in fuzz::targets().into_iter().filter(|t| only.is_none_or(|o| o == t.name)) {
        let start = std::time::Instant::now();
        match fuzz::campaign(&t, inputs, seed, &crashes) {
            Ok(r) => {
                println!(
                    "{:<8} {:>8} inputs  {:>8} accepted  {:>8} refused  {:>6} failed  slowest {:>8.1?} (input {})  {:.1} s",
                    t.name,
                    r.inputs,
                    r.accepted,
                    r.refused,
                    r.failed,
                    r.slowest,
                    r.slowest_input,
                    start.elapsed().as_secs_f64()
                );
                for (what, n) in &r.counts {
                    println!("         {what}: {n}");
                    for m in r.samples.get(what).into_iter().flatten() {
                        println!("             e.g. {m}");
                    }
                }
                found.extend(r.found.iter().map(|f| f.describe(t.name)));
            }
            Err(e) => found.push(e),
        }
    }
    for f in &found {
        println!("FAILED {f}");
    }
    std::process::exit(i32::from(!found.is_empty()));
}
