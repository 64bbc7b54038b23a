//! Long runs, opt-in (`cargo test --release --test long -- --ignored`).
//!
//! - `day`: 24 simulated hours through the filter, memory flat (a counting allocator).
//! - `bounded_memory`: 1 GB without a newline through the reader.

mod bounded_memory;
mod day;
