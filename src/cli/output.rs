//! Writing a command's output, and the counters of the summary line on stderr.

use super::error::CliError;
use deadreckon::filter::Counters;
use deadreckon::pipeline::DeadReckonerStats;

/// Writes the whole output to stdout; a closed pipe is an I/O error, not a panic.
pub fn emit(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| CliError::Io(format!("cannot write to stdout: {e}")))
}

/// The filter's counters as ` key=value` pairs for the summary line.
pub fn counters_summary(c: &Counters) -> String {
    format!(
        " gnss_accepted={} gnss_rejected={} heading_accepted={} heading_rejected={} speed_accepted={} speed_rejected={} yaw_rate_accepted={} yaw_rate_rejected={} accel_accepted={} accel_rejected={} resets={}",
        c.gnss.accepted,
        c.gnss.rejected,
        c.heading.accepted,
        c.heading.rejected,
        c.speed.accepted,
        c.speed.rejected,
        c.yaw_rate.accepted,
        c.yaw_rate.rejected,
        c.accel.accepted,
        c.accel.rejected,
        c.resets
    ) + &demoted_summary(c)
}

/// ` demoted=compass,speed,gyro` (the streams demoted at some time, each with the readings
/// it lost as ` compass_demoted=N`...), or ` demoted=none`.
fn demoted_summary(c: &Counters) -> String {
    let streams = [
        ("compass", &c.heading),
        ("speed", &c.speed),
        ("gyro", &c.yaw_rate),
    ];
    let demoted: Vec<_> = streams.iter().filter(|(_, s)| s.demotions > 0).collect();
    if demoted.is_empty() {
        return " demoted=none".to_string();
    }
    let names: Vec<&str> = demoted.iter().map(|(n, _)| *n).collect();
    let lost: String = demoted
        .iter()
        .map(|(n, s)| format!(" {n}_demoted={}", s.demoted))
        .collect();
    format!(" demoted={}{lost}", names.join(","))
}

/// The dead reckoner's counters after the reader's on the summary line.
pub fn summary_tail(s: &DeadReckonerStats) -> String {
    let p = &s.pipeline;
    format!(
        "{} invalid_sensor={} stuck={} saturated={} stale_fix={} speed_disagrees_gnss={} heading_disturbed={} late={} reordered={}",
        counters_summary(&s.navigator),
        p.invalid_sensor,
        p.stuck,
        p.saturated,
        p.stale_fix,
        p.speed_disagrees_gnss,
        p.disturbed,
        s.order.late,
        s.order.reordered
    )
}
