//! Runs one push case of `benches/filter.rs` N times, for instruction counts:
//!
//! ```sh
//! cargo build --release -p deadreckon-tools --bin push_cost
//! valgrind --tool=callgrind target/release/push_cost fusion 20000
//! valgrind --tool=callgrind target/release/push_cost dead-reckoner 20000
//! ```
//!
//! Two runs with N and 2N iterations give the cost of one iteration as their difference / N
//! (the set-up cancels).

use deadreckon_tools::push_cases;

fn main() {
    let mut args = std::env::args().skip(1);
    let case = args.next().unwrap_or_default();
    let n: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    match case.as_str() {
        "fusion" => {
            let mut c = push_cases::FusionPush::start();
            (0..n).for_each(|_| c.step());
        }
        "dead-reckoner" => {
            let mut c = push_cases::DeadReckonerPush::start();
            (0..n).for_each(|_| c.step());
            c.check();
        }
        _ => {
            eprintln!("usage: push_cost fusion|dead-reckoner [N]");
            std::process::exit(2);
        }
    }
}
