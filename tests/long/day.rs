//! A long run (hazards F1, F3, F5): 24 simulated hours at 10 Hz GNSS and 100 Hz speed, yaw
//! rate and compass, with an outage every ten minutes and the receiver's 0.15 s latency. At every step: no NaN, the covariance
//! symmetric positive definite. Memory is flat: after the first hour the filter allocates
//! nothing at all (a counting global allocator proves it). The 95 % radius is consistent
//! with the error during outages.
//!
//! Opt-in (`cargo test -- --ignored`; CI runs it): a minute or two of CPU.

use deadreckon::compass::{CompassFlags, Heading, TrueHeading};
use deadreckon::filter::{Fusion, FusionSettings, HeadingObs, Input, Mode, Navigator};
use deadreckon::geodesy::{Geodetic, LocalFrame};
use deadreckon::gnss::GnssFix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// Counts the allocations of the thread that asked for it (the test harness's own threads,
/// such as its "running for over 60 seconds" notice, are not the filter's).
struct Counting;
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
thread_local! {
    static COUNT_HERE: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNT_HERE.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const DT_S: f64 = 0.01;
const HOURS: f64 = 24.0;

#[test]
#[ignore = "long run: cargo test -- --ignored"]
fn twenty_four_hours_stay_finite_spd_flat_and_consistent() {
    let frame = LocalFrame::new(Geodetic {
        lat_deg: 48.137,
        lon_deg: 11.575,
        height_m: 520.0,
    });
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let unit = Normal::new(0.0, 1.0).expect("normal");
    let mut f = Fusion::new(FusionSettings::default()).expect("fusion");

    let (mut e, mut n, mut psi, mut v) = (0.0f64, 0.0f64, 0.3f64, 0.0f64);
    let (mut v_target, mut omega_target, mut omega) = (12.0f64, 0.0f64, 0.0f64);
    let gyro_bias = 0.004;
    let heading_bias_deg = 2.0;
    let speed_scale = 1.02;

    COUNT_HERE.with(|c| c.set(true));
    // The receiver's latency: a fix stamped t describes the position 0.15 s earlier (the
    // filter's default `gnss_latency_s`). A ring of past positions, no allocation.
    const LATENCY_STEPS: usize = 15;
    let mut past = [(0.0f64, 0.0f64); LATENCY_STEPS + 1];
    let steps = (HOURS * 3600.0 / DT_S) as u64;
    let warm = (3600.0 / DT_S) as u64;
    let mut allocs_at_warm = 0;
    let (mut outage_epochs, mut covered) = (0u64, 0u64);
    let mut worst_ratio: f64 = 0.0;
    for k in 0..steps {
        let t = k as f64 * DT_S;
        if k == warm {
            allocs_at_warm = ALLOCATIONS.load(Ordering::Relaxed);
        }
        // Truth: a speed target every minute (stops included), a turn every 20 s.
        if k % 6000 == 0 {
            v_target = if rng.random_bool(0.15) {
                0.0
            } else {
                rng.random_range(5.0..30.0)
            };
        }
        if k % 2000 == 0 {
            omega_target = if rng.random_bool(0.6) {
                0.0
            } else {
                let w: f64 = rng.random_range(0.03..0.25);
                if rng.random_bool(0.5) { w } else { -w }
            };
        }
        let a = (v_target - v).clamp(-2.0, 1.5);
        v = (v + a * DT_S).max(0.0);
        let omega_max = if v > 1.0 { 3.0 / v } else { 0.3 };
        omega += (omega_target.clamp(-omega_max, omega_max) - omega) * (DT_S / 1.0);
        let w = if v > 0.1 { omega } else { 0.0 };
        psi += w * DT_S;
        e += v * psi.sin() * DT_S;
        n += v * psi.cos() * DT_S;
        past[(k as usize) % (LATENCY_STEPS + 1)] = (e, n);
        let (e_fix, n_fix) = if k as usize >= LATENCY_STEPS {
            past[(k as usize - LATENCY_STEPS) % (LATENCY_STEPS + 1)]
        } else {
            (e, n)
        };

        let mut push = |i: Input| {
            f.push(&i);
            if let Some(st) = f.state() {
                assert!(
                    st.x.iter().all(|x| x.is_finite()),
                    "t={t}: state {:?}",
                    st.x
                );
                assert!(st.is_healthy(), "t={t}: state not finite or P not SPD");
            }
        };
        push(Input::Speed {
            t_s: t,
            mps: v * speed_scale + 0.05 * unit.sample(&mut rng),
        });
        push(Input::YawRate {
            t_s: t + 0.002,
            rad_s: w + gyro_bias + 0.002 * unit.sample(&mut rng),
        });
        if k % 10 == 0 {
            push(Input::Heading(HeadingObs {
                t_s: t + 0.004,
                heading: Heading::True(TrueHeading::from_deg(
                    psi.to_degrees() + heading_bias_deg + 2.0 * unit.sample(&mut rng),
                )),
                sigma_deg: 3.0,
                flags: CompassFlags::default(),
            }));
        }
        // An outage of 30, 60 or 120 s every ten minutes, 5 minutes in.
        let cycle = t % 600.0;
        let outage_len = [30.0, 60.0, 120.0][((t / 600.0) as usize) % 3];
        let in_outage = (300.0..300.0 + outage_len).contains(&cycle);
        if k % 10 == 0 && !in_outage {
            let (lat, lon) = frame.en_to_lat_lon(
                e_fix + 2.0 * unit.sample(&mut rng),
                n_fix + 2.0 * unit.sample(&mut rng),
            );
            let mut fix = GnssFix::new(t + 0.006, lat, lon);
            fix.sigma_m = Some(2.5);
            fix.speed_mps = Some(v + 0.1 * unit.sample(&mut rng));
            if v > 1.0 {
                fix.course_deg = Some(deadreckon::angle::wrap_deg_360(
                    psi.to_degrees() + 1.0 * unit.sample(&mut rng),
                ));
            }
            push(Input::Fix(fix));
        }
        if in_outage && k % 100 == 0 && t > 3600.0 {
            let est = f.estimate(t + 0.007).expect("initialised");
            if est.since_fix_s > 5.0 {
                assert!(
                    matches!(est.mode, Mode::Dr | Mode::Degraded),
                    "t={t}: {:?} {} s after the last fix",
                    est.mode,
                    est.since_fix_s
                );
            }
            let (ee, en) = frame.lat_lon_to_en(est.lat_deg, est.lon_deg);
            let err = (ee - e).hypot(en - n);
            outage_epochs += 1;
            if err <= est.radius95_m {
                covered += 1;
            }
            worst_ratio = worst_ratio.max(err / est.radius95_m.max(1e-9));
        }
    }
    let allocs = ALLOCATIONS.load(Ordering::Relaxed) - allocs_at_warm;
    COUNT_HERE.with(|c| c.set(false));
    let coverage = covered as f64 / outage_epochs as f64;
    println!(
        "24 h: {steps} steps, {outage_epochs} outage epochs, radius95 coverage {coverage:.3}, worst err/r95 {worst_ratio:.2}, allocations after the first hour {allocs}"
    );
    assert_eq!(allocs, 0, "the filter allocated after warm-up");
    assert!(coverage >= 0.85, "radius95 covers only {coverage:.3}");
    assert!(worst_ratio < 3.0, "an error {worst_ratio:.2}× radius95");
}
