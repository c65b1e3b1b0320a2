//! Exact map overlay of two embedded triangulations (thesis §3.2–3.6).
