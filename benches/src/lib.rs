//! Shared helpers for the criterion benches (seeded inputs).
