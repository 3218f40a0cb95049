//! How many threads a denoising step may use for its independent guidance passes (the
//! unconditional and conditional forward passes of classifier-free guidance). At these model
//! sizes candle's own threads do not pay off (`RAYON_NUM_THREADS=1` for edits), but two
//! single-threaded passes side by side do: `editroom bench edit` prints 1 and 2 workers.
//! The setting belongs to the thread that runs the edit (the command line's main thread, the
//! app's worker), so tests running side by side do not change each other's.

use std::cell::Cell;

thread_local! {
    static WORKERS: Cell<usize> = const { Cell::new(1) };
}

/// Sets the guidance passes' threads for the edits this thread runs (1 or 2; clamped).
pub fn set_workers(n: usize) {
    WORKERS.with(|w| w.set(n.clamp(1, 2)));
}

pub fn workers() -> usize {
    WORKERS.with(Cell::get)
}

/// Two workers when this machine has two cores or more, else one.
pub fn use_available_cores() {
    set_workers(std::thread::available_parallelism().map_or(1, |n| n.get()));
}

/// Runs `a` on a second thread (when two workers are set) beside `b`, and returns both.
pub fn join<A, B, RA, RB>(a: A, b: B) -> (candle_core::Result<RA>, candle_core::Result<RB>)
where
    A: FnOnce() -> candle_core::Result<RA> + Send,
    B: FnOnce() -> candle_core::Result<RB>,
    RA: Send,
{
    if workers() < 2 {
        return (a(), b());
    }
    std::thread::scope(|s| {
        let h = s.spawn(a);
        let rb = b();
        let ra = h.join().unwrap_or_else(|_| Err(candle_core::Error::Msg("a guidance pass panicked".into())));
        (ra, rb)
    })
}
