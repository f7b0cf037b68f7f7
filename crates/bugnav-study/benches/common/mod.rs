//! What the study crate's benchmarks share.

use std::time::{Duration, Instant};

/// Runs `f` repeatedly for about `budget`; returns its best time, s.
pub fn best_time(budget: Duration, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    while start.elapsed() < budget {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    best
}
