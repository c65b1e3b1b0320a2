//! Counters of predicate evaluations and of exact fallbacks (filter failures).
//!
//! Readable from tests and benches: the design rule is that the exact path must be rare
//! on random input, and these counters are how we show it.
//!
//! Each thread counts into its own cache-line-sized slot with plain (uncontended) atomic
//! stores, so counting costs no locked instruction and no cache-line ping-pong between
//! threads running predicates in parallel; [`snapshot`] sums the slots of all threads.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// One thread's counters, alone on a cache line.
#[repr(align(64))]
#[derive(Default)]
struct Slot {
    calls: AtomicU64,
    exact: AtomicU64,
}

static SLOTS: Mutex<Vec<Arc<Slot>>> = Mutex::new(Vec::new());

thread_local! {
    static MINE: Arc<Slot> = {
        let slot = Arc::new(Slot::default());
        SLOTS.lock().unwrap_or_else(|e| e.into_inner()).push(Arc::clone(&slot));
        slot
    };
}

#[inline]
fn bump(counter: fn(&Slot) -> &AtomicU64) {
    MINE.with(|s| {
        let c = counter(s);
        // Only this thread writes its slot: load + store is exact and needs no lock.
        c.store(c.load(Ordering::Relaxed) + 1, Ordering::Relaxed);
    });
}

/// A reading of the counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct PredicateStats {
    /// Filtered predicate evaluations.
    pub calls: u64,
    /// Evaluations the float filter could not decide, so the exact path ran.
    pub exact_fallbacks: u64,
}

impl PredicateStats {
    /// Counts since an earlier reading.
    pub fn since(self, earlier: PredicateStats) -> PredicateStats {
        PredicateStats {
            calls: self.calls.saturating_sub(earlier.calls),
            exact_fallbacks: self.exact_fallbacks.saturating_sub(earlier.exact_fallbacks),
        }
    }

    /// Fraction of calls that needed the exact path (0 when there were no calls).
    pub fn fallback_rate(self) -> f64 {
        if self.calls == 0 {
            0.0
        } else {
            self.exact_fallbacks as f64 / self.calls as f64
        }
    }
}

/// Current totals (process-wide, all threads).
pub fn snapshot() -> PredicateStats {
    let slots = SLOTS.lock().unwrap_or_else(|e| e.into_inner());
    let mut total = PredicateStats::default();
    for s in slots.iter() {
        total.calls += s.calls.load(Ordering::Relaxed);
        total.exact_fallbacks += s.exact.load(Ordering::Relaxed);
    }
    total
}

/// Current totals of the calling thread alone: what a single-threaded measurement reads,
/// unaffected by predicates other threads run meanwhile (e.g. tests running in parallel).
pub fn this_thread() -> PredicateStats {
    MINE.with(|s| PredicateStats {
        calls: s.calls.load(Ordering::Relaxed),
        exact_fallbacks: s.exact.load(Ordering::Relaxed),
    })
}

#[inline]
pub(crate) fn count_call() {
    bump(|s| &s.calls);
}

#[inline]
pub(crate) fn count_exact() {
    bump(|s| &s.exact);
}
