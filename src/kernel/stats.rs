//! Counters of predicate evaluations and of exact fallbacks (filter failures).
//!
//! Cheap relaxed atomics, readable from tests and benches: the design rule is that the
//! exact path must be rare on random input, and these counters are how we show it.

use std::sync::atomic::{AtomicU64, Ordering};

static CALLS: AtomicU64 = AtomicU64::new(0);
static EXACT: AtomicU64 = AtomicU64::new(0);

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
    PredicateStats {
        calls: CALLS.load(Ordering::Relaxed),
        exact_fallbacks: EXACT.load(Ordering::Relaxed),
    }
}

#[inline]
pub(crate) fn count_call() {
    CALLS.fetch_add(1, Ordering::Relaxed);
}

#[inline]
pub(crate) fn count_exact() {
    EXACT.fetch_add(1, Ordering::Relaxed);
}
