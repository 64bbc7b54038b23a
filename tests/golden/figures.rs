//! The figures the README quotes (`docs/figures.json`) against a fresh run of
//! `tools/figures.sh`. Opt-in (`cargo test --release --test golden figures:: -- --ignored`; needs bash):
//! the script runs the drift benchmark on nine simulated drives.
//!
//! Tolerances: every number must agree within 1 % of the checked-in value or 0.01 absolute,
//! whichever is larger (the drives are seeded, so the same build reproduces them exactly;
//! the margin allows for floating-point differences between platforms and compilers).
//! Every key must be present in both. After an intended change in behaviour, regenerate
//! the file with `tools/figures.sh > docs/figures.json` and update the README's quotes.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// Relative tolerance.
const REL_TOL: f64 = 0.01;
/// Absolute tolerance, for values near zero.
const ABS_TOL: f64 = 0.01;

/// Every difference between `want` and `got` beyond the tolerances, with its JSON path.
fn differences(path: &str, want: &Value, got: &Value, out: &mut Vec<String>) {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            for (k, wv) in w {
                match g.get(k) {
                    Some(gv) => differences(&format!("{path}/{k}"), wv, gv, out),
                    None => out.push(format!("{path}/{k}: missing from the fresh run")),
                }
            }
            for k in g.keys().filter(|k| !w.contains_key(*k)) {
                out.push(format!("{path}/{k}: not in docs/figures.json"));
            }
        }
        (Value::Array(w), Value::Array(g)) if w.len() == g.len() => {
            for (i, (wv, gv)) in w.iter().zip(g).enumerate() {
                differences(&format!("{path}/{i}"), wv, gv, out);
            }
        }
        (Value::Number(w), Value::Number(g)) => {
            let (w, g) = (
                w.as_f64().unwrap_or(f64::NAN),
                g.as_f64().unwrap_or(f64::NAN),
            );
            let tol = (REL_TOL * w.abs()).max(ABS_TOL);
            let off = (w - g).abs();
            if off.is_nan() || off > tol {
                out.push(format!(
                    "{path}: {w} in docs/figures.json, {g} now (tolerance {tol})"
                ));
            }
        }
        _ if want == got => {}
        _ => out.push(format!("{path}: {want} in docs/figures.json, {got} now")),
    }
}

#[test]
#[ignore = "runs the drift benchmark on nine simulated drives; needs bash"]
fn readme_figures_reproduce() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("bash")
        .arg(root.join("tools/figures.sh"))
        .env("DEADRECKON", env!("CARGO_BIN_EXE_deadreckon"))
        .output()
        .expect("bash runs tools/figures.sh");
    assert!(
        out.status.success(),
        "tools/figures.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fresh: Value = serde_json::from_slice(&out.stdout).expect("the script writes JSON");
    let text = std::fs::read_to_string(root.join("docs/figures.json")).expect("checked in");
    let stored: Value = serde_json::from_str(&text).expect("docs/figures.json is JSON");
    let mut diffs = Vec::new();
    differences("", &stored, &fresh, &mut diffs);
    assert!(diffs.is_empty(), "figures moved:\n{}", diffs.join("\n"));
}
