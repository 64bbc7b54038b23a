//! Automatic mounting (`pipeline::mounting`): a simulated drive in the body frame, its
//! MAG/ACC/GYR turned into several sensor orientations (one with the gyro's sign reversed,
//! one with the accelerometer's), must give back the mounting; the body-frame drive must
//! give exactly the identity and pass through the pipeline unchanged. Opt-in: the Pixel 6a
//! log in `DR_DATA` (`DR_DATA=../shared/data cargo test --test scenarios mounting:: -- --ignored`).

use deadreckon::filter::{Fusion, FusionSettings};
use deadreckon::log::{Merge, Mount, ReadOptions, Record};
use deadreckon::pipeline::{
    DeadReckoner, MountEstimator, MountMode, MountState, Mounting, PipelineConfig,
};
use deadreckon::sim::{Scenario, SimConfig, simulate};

fn drive() -> Vec<Record> {
    let cfg = SimConfig {
        duration_s: 600.0,
        ..SimConfig::default()
    };
    simulate(Scenario::Mixed, &cfg, 4)
        .expect("simulated drive")
        .records
}

/// `sensor = Mᵀ · body`, with the mounting's signs: the samples a sensor mounted `m` gives.
fn to_sensor(m: &Mounting, body: [f64; 3], sign: f64) -> [f64; 3] {
    let r = m.matrix();
    [0, 1, 2].map(|j| sign * (r[0][j] * body[0] + r[1][j] * body[1] + r[2][j] * body[2]))
}

fn mounted(records: &[Record], m: &Mounting) -> Vec<Record> {
    let sa = if m.acc_negated() { -1.0 } else { 1.0 };
    let sg = if m.gyr_negated() { -1.0 } else { 1.0 };
    records
        .iter()
        .map(|r| match r {
            Record::Mag { t_s, ut } => Record::Mag {
                t_s: *t_s,
                ut: to_sensor(m, *ut, 1.0),
            },
            Record::Acc { t_s, mps2 } => Record::Acc {
                t_s: *t_s,
                mps2: to_sensor(m, *mps2, sa),
            },
            Record::Gyr { t_s, rad_s } => Record::Gyr {
                t_s: *t_s,
                rad_s: to_sensor(m, *rad_s, sg),
            },
            other => other.clone(),
        })
        .collect()
}

fn estimate(records: &[Record]) -> MountState {
    let mut e = MountEstimator::new(Default::default());
    for r in records {
        e.push_record(r);
    }
    e.state()
}

#[test]
fn the_body_frame_drive_gives_the_identity() {
    let d = drive();
    assert_eq!(estimate(&d), MountState::Settled(Mounting::IDENTITY));
}

#[test]
fn rotated_drives_give_their_mounting_back() {
    let d = drive();
    let cases: Vec<Mounting> = vec![
        // A phone upright in a holder, screen to the driver.
        "x=-z,y=x,z=-y".parse::<Mount>().unwrap(),
        // The Pixel 6a file's: its accelerometer reads minus the specific force.
        "x=-z,y=-x,z=y;acc=-".parse().unwrap(),
        // Lying flat, yawed, with a gyro whose sign disagrees with its accelerometer.
        "x=-y,y=x,z=z;gyr=-".parse().unwrap(),
        // Upside down.
        "x=x,y=-y,z=-z".parse().unwrap(),
        // An arbitrary attitude, not an axis remap.
        Mounting::from_rpy_deg(25.0, -40.0, 130.0).unwrap(),
        Mounting::from_rpy_deg(-70.0, 15.0, -35.0)
            .unwrap()
            .with_signs(false, true),
    ];
    for m in cases {
        let state = estimate(&mounted(&d, &m));
        let MountState::Settled(found) = state else {
            panic!("{m}: not settled: {state:?}");
        };
        assert!(
            found.agrees_with(&m, 3.0),
            "{m}: found {found}, {:.2}° off",
            found.angle_to_deg(&m)
        );
    }
}

#[test]
fn the_pipeline_applies_the_mounting_it_finds_and_leaves_a_body_frame_alone() {
    let d = drive();
    let nav = || Fusion::new(FusionSettings::default()).unwrap();
    let run = |records: &[Record], mode: MountMode| {
        let cfg = PipelineConfig {
            mount: mode,
            ..PipelineConfig::default()
        };
        let mut dr = DeadReckoner::new(cfg, nav()).unwrap();
        for r in records {
            dr.push(r);
        }
        let end = dr.last_t_s();
        (
            dr.estimate(end).unwrap(),
            *dr.pipeline().stats(),
            dr.pipeline().mounting(),
        )
    };
    // Body frame: auto gives the same estimate as the identity, sample for sample.
    let (auto, s_auto, m_auto) = run(&d, MountMode::Auto);
    let (fixed, _, _) = run(&d, MountMode::Fixed(Mounting::IDENTITY));
    assert_eq!(auto, fixed);
    assert_eq!(s_auto.awaiting_mount, 0);
    assert_eq!(m_auto, Some(Mounting::IDENTITY));
    // A rotated phone with a reversed gyro: the mounting is found, a few early samples wait.
    let m: Mounting = "x=-z,y=x,z=-y;gyr=-".parse::<Mount>().unwrap();
    let rotated = mounted(&d, &m);
    let (est, s, found) = run(&rotated, MountMode::Auto);
    assert!(found.is_some_and(|f| f.agrees_with(&m, 3.0)), "{found:?}");
    assert!(
        s.awaiting_mount > 0,
        "the early samples wait for the mounting"
    );
    let dist_m = deadreckon::geodesy::horizontal_distance_m(
        est.lat_deg,
        est.lon_deg,
        fixed.lat_deg,
        fixed.lon_deg,
    );
    assert!(dist_m < 20.0, "end {dist_m:.1} m from the body-frame run");
    // A wrong given mounting is reported.
    let cfg = PipelineConfig {
        mount: MountMode::Fixed(Mounting::IDENTITY),
        ..PipelineConfig::default()
    };
    let mut dr = DeadReckoner::new(cfg, nav()).unwrap();
    for r in &rotated {
        dr.push(r);
    }
    let c = dr.pipeline().mount_contradiction();
    assert!(c.is_some_and(|f| f.agrees_with(&m, 3.0)), "{c:?}");
}

#[test]
#[ignore = "needs DR_DATA (the shared real logs)"]
fn pixel6a_mounting_is_found() {
    let Some(dir) = std::env::var_os("DR_DATA") else {
        panic!("set DR_DATA to the shared data folder");
    };
    let dir = std::path::Path::new(&dir).join("real/pixel6a_sensorlogger/20230806_144805");
    let merged = Merge::open_dir(&dir, &ReadOptions::default()).expect("open the Pixel log");
    let records: Vec<Record> = merged.filter_map(Result::ok).collect();
    let want: Mount = "x=-z,y=-x,z=y;acc=-".parse().unwrap();
    match estimate(&records) {
        MountState::Settled(m) => assert_eq!(m, want, "found {m}"),
        s => panic!("not settled: {s:?}"),
    }
}
