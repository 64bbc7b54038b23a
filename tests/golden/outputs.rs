//! Golden replay outputs (hazard F6, style habit 10): the committed synthetic logs in
//! `tests/golden/` replayed through the CLI must give byte-identical output to the committed
//! `.expected` files. A change in behaviour shows up here as a diff.
//!
//! Re-bless after an intended change, and commit the new files with the change:
//!
//! ```sh
//! DEADRECKON_BLESS=1 cargo test --test golden
//! git diff tests/golden/
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Runs the CLI and returns stdout plus the last stderr line (the summary).
fn run(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_deadreckon"))
        .args(args)
        .current_dir(golden_dir())
        .output()
        .expect("run deadreckon");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut s = String::from_utf8(out.stdout).expect("utf-8 stdout");
    let stderr = String::from_utf8_lossy(&out.stderr);
    s.push_str("# stderr: ");
    s.push_str(stderr.lines().last().unwrap_or(""));
    s.push('\n');
    s
}

fn check(name: &str, args: &[&str]) {
    let got = run(args);
    let path = golden_dir().join(format!("{name}.expected"));
    if std::env::var_os("DEADRECKON_BLESS").is_some() {
        std::fs::write(&path, &got).expect("write expected");
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; bless with DEADRECKON_BLESS=1 cargo test --test golden",
            path.display()
        )
    });
    if got != want {
        let first = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(got.lines().count().min(want.lines().count()));
        panic!(
            "{name}: output differs from {} at line {}:\n  got:  {}\n  want: {}\nre-bless with DEADRECKON_BLESS=1 cargo test --test golden outputs::if the change is intended",
            path.display(),
            first + 1,
            got.lines().nth(first).unwrap_or("<end>"),
            want.lines().nth(first).unwrap_or("<end>")
        );
    }
}

#[test]
fn city_replay_fusion() {
    check("city-2min.fusion", &["replay", "city-2min.log"]);
}

#[test]
fn city_replay_paper() {
    check(
        "city-2min.paper",
        &[
            "replay",
            "city-2min.log",
            "--method",
            "paper",
            "--every",
            "5",
        ],
    );
}

#[test]
fn tunnel_replay_fusion() {
    check("tunnel-4min.fusion", &["replay", "tunnel-4min.log"]);
}

#[test]
fn hazards_fixes() {
    check("hazards.fixes", &["fixes", "hazards.nmea"]);
}

#[test]
fn hazards_replay_fusion() {
    check("hazards.fusion", &["replay", "hazards.nmea"]);
}
