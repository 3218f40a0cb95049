//! A stable-Rust fuzzer (cargo-fuzz needs nightly): for each parser a seed corpus of good
//! inputs, mutated by bytes (flips, inserts, deletes, splices, repeats), for JSON and text by
//! structure (extreme numbers, long or control-character strings, deep nesting, dropped and
//! repeated keys), and by what the format is: `Home.xml` elements and entities
//! (`fuzz_xml.rs`), `.sh3d` zip entries (`fuzz_zip.rs`), project history trees
//! (`fuzz_tree.rs`). Every input must end in a result or a one-line error, without a panic and
//! within a time bound; and what an accepted input gives is read back (a scene or project
//! saved and parsed again is the same, an edit exported into a home is found again where it
//! was put). `tests/fuzz.rs` runs a few thousand inputs per parser;
//! `cargo run --release --example fuzz -- INPUTS` runs long campaigns.
#![allow(dead_code)]

#[path = "fuzz_bytes.rs"]
pub mod bytes;
#[path = "fuzz_targets.rs"]
pub mod targets;
#[path = "fuzz_tree.rs"]
pub mod tree;
#[path = "fuzz_xml.rs"]
pub mod xml;
#[path = "fuzz_zip.rs"]
pub mod zip_home;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::Write;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use bytes::mutate;
pub use targets::targets;

/// The longest one input may take (generous: CI machines are slow and shared).
pub const MAX_INPUT_TIME: Duration = Duration::from_secs(3);
/// Distinct failures kept (saved and minimized) per target; more are only counted.
const MAX_KEPT_FAILURES: usize = 24;

/// How an input that did not give a result ended.
#[derive(Debug)]
pub enum Verdict {
    /// The parser refused it with this message (which must be one line).
    Refused(String),
    /// A defect: what an accepted input gave does not read back (or a check saw harm).
    Failed(String),
}

impl From<String> for Verdict {
    fn from(e: String) -> Verdict {
        Verdict::Refused(e)
    }
}

impl From<&str> for Verdict {
    fn from(e: &str) -> Verdict {
        Verdict::Refused(e.to_string())
    }
}

/// A read-back failure.
pub fn failed(message: impl Into<String>) -> Verdict {
    Verdict::Failed(message.into())
}

pub type Run = Box<dyn Fn(&[u8]) -> Result<(), Verdict>>;
pub type Mutator = Box<dyn Fn(&mut Rng) -> Vec<u8>>;
/// Splits an input into named parts (an archive's entries) and joins them again.
pub type Parts = (fn(&[u8]) -> Option<Vec<(String, Vec<u8>)>>, fn(&[(String, Vec<u8>)]) -> Vec<u8>);

pub struct Target {
    pub name: &'static str,
    pub seeds: Vec<Vec<u8>>,
    /// Text (JSON, commands): structure-aware mutations too.
    pub text: bool,
    /// Mutations that know the format; when there are some, 3 inputs in 4 come from them.
    pub aware: Option<Mutator>,
    /// For archives: the minimizer cuts entries and their bytes, not the zip's.
    pub parts: Option<Parts>,
    pub run: Run,
}

impl Target {
    pub fn new(name: &'static str, seeds: Vec<Vec<u8>>, text: bool, run: Run) -> Target {
        Target { name, seeds, text, aware: None, parts: None, run }
    }

    pub fn aware(mut self, f: impl Fn(&mut Rng) -> Vec<u8> + 'static) -> Target {
        self.aware = Some(Box::new(f));
        self
    }

    /// One input: the format's own mutations (sometimes with byte ones on top), or byte and
    /// text mutations of a seed.
    pub fn input(&self, rng: &mut Rng) -> Vec<u8> {
        match &self.aware {
            Some(f) if rng.below(4) != 0 => {
                let b = f(rng);
                if rng.below(8) == 0 { mutate(rng, &[b], self.text) } else { b }
            }
            _ => mutate(rng, &self.seeds, self.text),
        }
    }
}

/// A defect found: the first input that showed it, minimized, and how many showed it.
#[derive(Debug, Clone)]
pub struct Found {
    pub kind: &'static str,
    pub message: String,
    pub count: usize,
    pub input: usize,
    pub bytes: usize,
    pub minimized: usize,
    pub saved: PathBuf,
}

#[derive(Debug, Default)]
pub struct Report {
    pub inputs: usize,
    pub accepted: usize,
    pub refused: usize,
    /// Inputs that showed a defect (a panic, a slow input, a multi-line error, a read-back
    /// mismatch); the distinct ones are in `found`.
    pub failed: usize,
    pub slowest: Duration,
    pub slowest_input: usize,
    pub found: Vec<Found>,
    /// What the read-backs did (`note`), by name.
    pub counts: BTreeMap<&'static str, usize>,
    /// A few distinct messages of each kind of event that has them (`note_message`).
    pub samples: BTreeMap<&'static str, Vec<String>>,
}

thread_local! {
    static COUNTS: RefCell<BTreeMap<&'static str, usize>> = const { RefCell::new(BTreeMap::new()) };
    static SAMPLES: RefCell<BTreeMap<&'static str, Vec<String>>> = const { RefCell::new(BTreeMap::new()) };
}

/// Counts an event of a run (a read-back done, an export refused) for the campaign's report.
pub fn note(what: &'static str) {
    COUNTS.with(|c| *c.borrow_mut().entry(what).or_insert(0) += 1);
}

/// Counts an event and keeps its message when it is one of the first distinct ones.
pub fn note_message(what: &'static str, message: &str) {
    note(what);
    let sig = Failure { kind: "", message: message.to_string() }.signature();
    SAMPLES.with(|s| {
        let mut s = s.borrow_mut();
        let list = s.entry(what).or_default();
        if list.len() < 8 && !list.iter().any(|m| Failure { kind: "", message: m.clone() }.signature() == sig) {
            list.push(message.chars().take(300).collect());
        }
    });
}

/// A small deterministic generator (xorshift), so a failing input can be found again by seed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 { 0 } else { (self.next() % n as u64) as usize }
    }
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    /// One of `items`, for text.
    pub fn text<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
    /// True one time in `n`.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }
}

struct Failure {
    kind: &'static str,
    message: String,
}

impl Failure {
    /// What makes two failures the same defect: the kind and the message with its numbers
    /// (line numbers, sizes, indices, durations) blanked.
    fn signature(&self) -> String {
        let mut s = String::from(self.kind);
        s.push(':');
        let mut digit = false;
        for c in self.message.chars().take(90) {
            if c.is_ascii_digit() {
                if !digit {
                    s.push('#');
                }
                digit = true;
            } else {
                digit = false;
                s.push(c);
            }
        }
        s
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default()
}

thread_local! {
    static PARSED: std::cell::Cell<Option<Instant>> = const { std::cell::Cell::new(None) };
}

/// Marks the end of parsing in a run: the time bound and `slowest` are the parser's, and the
/// read-back after it gets three times the bound.
pub fn parsed() {
    PARSED.with(|p| p.set(Some(Instant::now())));
}

/// Runs one input: accepted or not, or how it failed, and how long its parsing took.
fn judge(t: &Target, input: &[u8]) -> (Result<bool, Failure>, Duration) {
    PARSED.with(|p| p.set(None));
    let start = Instant::now();
    let out = std::panic::catch_unwind(AssertUnwindSafe(|| (t.run)(input)));
    let total = start.elapsed();
    let took = PARSED.with(|p| p.get()).map_or(total, |p| p - start);
    let verdict = match out {
        Err(p) => Err(Failure { kind: "panic", message: format!("panicked: {}", panic_text(&*p)) }),
        Ok(_) if took > MAX_INPUT_TIME => Err(Failure { kind: "slow", message: format!("took {took:.1?}") }),
        Ok(_) if total > 3 * MAX_INPUT_TIME => Err(Failure { kind: "slow", message: format!("parsed in {took:.1?}, read back in {:.1?}", total - took) }),
        Ok(Err(Verdict::Refused(e))) if e.contains('\n') => Err(Failure { kind: "multi-line", message: format!("a multi-line error: {e:?}") }),
        Ok(Err(Verdict::Failed(e))) => Err(Failure { kind: "read-back", message: e }),
        Ok(Err(Verdict::Refused(_))) => Ok(false),
        Ok(Ok(())) => Ok(true),
    };
    (verdict, took)
}

thread_local! {
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with the panics of this thread unreported (the campaign catches and counts them);
/// other threads (the suite's other tests) keep the hook they had.
fn quietly<R>(f: impl FnOnce() -> R) -> R {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        let before = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                before(info)
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let r = f();
    QUIET.with(|q| q.set(was));
    r
}

/// Runs one saved input through its target: `Ok(accepted)`, or the failure it still shows.
pub fn replay(t: &Target, input: &[u8]) -> Result<bool, String> {
    let (verdict, _) = quietly(|| judge(t, input));
    verdict.map_err(|f| format!("{}: {}", f.kind, f.message))
}

/// The message a target refuses an input with (empty when it accepts it).
pub fn refusal(t: &Target, input: &[u8]) -> String {
    match quietly(|| std::panic::catch_unwind(AssertUnwindSafe(|| (t.run)(input)))) {
        Ok(Err(Verdict::Refused(e) | Verdict::Failed(e))) => e,
        _ => String::new(),
    }
}

/// How long the minimizer may spend on one failure (`EDITROOM_FUZZ_MINIMIZE_S`, default 20).
fn minimize_budget() -> Duration {
    Duration::from_secs(std::env::var("EDITROOM_FUZZ_MINIMIZE_S").ok().and_then(|v| v.parse().ok()).unwrap_or(20))
}

/// Runs the seeds, then `inputs` mutated inputs of `t`, past any failures: every distinct
/// failure is minimized, saved to `crash_dir` and listed in the report. An error only when a
/// seed is refused (the corpus is broken).
pub fn campaign(t: &Target, inputs: usize, seed: u64, crash_dir: &Path) -> Result<Report, String> {
    quietly(|| campaign_quietly(t, inputs, seed, crash_dir))
}

fn campaign_quietly(t: &Target, inputs: usize, seed: u64, crash_dir: &Path) -> Result<Report, String> {
    let mut rng = Rng::new(seed);
    let mut r = Report::default();
    COUNTS.with(|c| c.borrow_mut().clear());
    SAMPLES.with(|c| c.borrow_mut().clear());
    // (signature, failure, input index, bytes)
    let mut first: Vec<(String, Failure, usize, Vec<u8>)> = Vec::new();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut seed_refused = None;
    for n in 0..t.seeds.len() + inputs {
        let input = if n < t.seeds.len() {
            t.seeds[n].clone()
        } else {
            match std::panic::catch_unwind(AssertUnwindSafe(|| t.input(&mut rng))) {
                Ok(b) => b,
                Err(p) => {
                    // A defect of the harness itself: said out loud.
                    QUIET.with(|q| q.set(false));
                    panic!("{}: the mutator panicked at input {}: {}", t.name, n - t.seeds.len(), panic_text(&*p));
                }
            }
        };
        let (verdict, took) = judge(t, &input);
        if n < t.seeds.len() && verdict.as_ref().is_ok_and(|a| !a) {
            seed_refused = Some(format!("{}: seed {n} is refused: {:?}", t.name, (t.run)(&input).err()));
            break;
        }
        if n >= t.seeds.len() {
            r.inputs += 1;
            if took > r.slowest {
                (r.slowest, r.slowest_input) = (took, n - t.seeds.len());
            }
        }
        match verdict {
            Ok(true) => r.accepted += usize::from(n >= t.seeds.len()),
            Ok(false) => r.refused += 1,
            Err(f) => {
                r.failed += 1;
                let sig = f.signature();
                let count = counts.entry(sig.clone()).or_insert(0);
                *count += 1;
                if *count == 1 && first.len() < MAX_KEPT_FAILURES {
                    first.push((sig, f, n, input));
                }
            }
        }
    }
    r.counts = COUNTS.with(|c| std::mem::take(&mut *c.borrow_mut()));
    r.samples = SAMPLES.with(|c| std::mem::take(&mut *c.borrow_mut()));
    if seed_refused.is_none() {
        for (sig, f, n, input) in first {
            let small = minimize(t, &input, &sig, minimize_budget());
            let slug: String = f.kind.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '-' }).collect();
            let at = if n < t.seeds.len() { format!("seed{n}") } else { format!("{seed}-{}", n - t.seeds.len()) };
            let path = crash_dir.join(format!("{}-{slug}-{at}.bin", t.name));
            let _ = std::fs::create_dir_all(crash_dir);
            let _ = std::fs::File::create(&path).and_then(|mut file| file.write_all(&small));
            let message = match judge(t, &small).0 {
                Err(g) => g.message,
                Ok(_) => f.message,
            };
            r.found.push(Found { kind: f.kind, message, count: counts[&sig], input: n.saturating_sub(t.seeds.len()), bytes: input.len(), minimized: small.len(), saved: path });
        }
    }
    match seed_refused {
        Some(e) => Err(e),
        None => Ok(r),
    }
}

impl Found {
    pub fn describe(&self, target: &str) -> String {
        format!(
            "{target}: {} ({} inputs, first input {}, {} bytes minimized to {}, saved to {}): {}",
            self.kind,
            self.count,
            self.input,
            self.bytes,
            self.minimized,
            self.saved.display(),
            self.message.chars().take(600).collect::<String>()
        )
    }
}

/// A smaller input that fails the same way: whole entries of an archive and runs of markup,
/// then lines, words and bytes, cut while the failure stays (within `budget`).
pub fn minimize(t: &Target, input: &[u8], sig: &str, budget: Duration) -> Vec<u8> {
    let deadline = Instant::now() + budget;
    let same = |b: &[u8]| judge(t, b).0.err().is_some_and(|f| f.signature() == sig);
    if let Some((split, join)) = t.parts
        && let Some(mut parts) = split(input)
        && same(&join(&parts))
    {
        let mut i = 0;
        while i < parts.len() && Instant::now() < deadline {
            let mut fewer = parts.clone();
            fewer.remove(i);
            if same(&join(&fewer)) { parts = fewer } else { i += 1 }
        }
        for i in 0..parts.len() {
            let whole = parts.clone();
            let small = cut(&parts[i].1, deadline, |b| {
                let mut p = whole.clone();
                p[i].1 = b.to_vec();
                same(&join(&p))
            });
            parts[i].1 = small;
        }
        // A deflated archive written again stored may be longer than it was.
        let joined = join(&parts);
        return if joined.len() < input.len() { joined } else { input.to_vec() };
    }
    cut(input, deadline, same)
}

/// Delta debugging over units: markup (`<`), lines and JSON items, words, then bytes.
fn cut(input: &[u8], deadline: Instant, same: impl Fn(&[u8]) -> bool) -> Vec<u8> {
    let mut b = input.to_vec();
    let levels: [&dyn Fn(u8) -> bool; 4] = [&|c| c == b'<' || c == b'\n', &|c| b"{[,".contains(&c), &|c| b" '\"=>".contains(&c), &|_| true];
    for starts_unit in levels {
        let units = |b: &[u8]| -> Vec<usize> {
            let mut u: Vec<usize> = (0..b.len()).filter(|&i| i == 0 || starts_unit(b[i])).collect();
            u.push(b.len());
            u
        };
        let mut n = units(&b).len() / 2;
        while n >= 1 {
            let mut progressed = false;
            let mut k = 0;
            loop {
                if Instant::now() > deadline {
                    return b;
                }
                let u = units(&b);
                if k + 1 >= u.len() {
                    break;
                }
                let (s, e) = (u[k], u[(k + n).min(u.len() - 1)]);
                let mut c = b.clone();
                c.drain(s..e);
                if same(&c) {
                    b = c;
                    progressed = true;
                } else {
                    k += n;
                }
            }
            if !progressed {
                n /= 2;
            }
        }
    }
    b
}
