//! Calibration from near-level driving (issue: "calibration that knows what the data cannot
//! tell"): the automatic choice fits in 2-D when the tilt does not observe the z offset,
//! takes z from the World Magnetic Model with a place, says the z offset is unobserved
//! without one, and still fits in 3-D when the data tilt enough. Headings are scored at
//! 10° pitch and 5° roll (both signs) at every whole-degree heading.

use common::level_cal::*;
use deadreckon::calibration::{
    FitMethod, FitSettings, ZOffset, fit, fit_auto, heading_error_from_z_error_deg,
};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ROLL_DEG: f64 = 5.0;
const PITCH_DEG: f64 = 10.0;

/// Worst heading error of `fit_auto` over `seeds`, and the methods it chose.
fn worst_auto(
    place: &Place,
    iron: &Iron,
    circ: Circles,
    seeds: u64,
    with_place: bool,
) -> (f64, Vec<FitMethod>) {
    let s = FitSettings::default();
    let mut worst: f64 = 0.0;
    let mut methods = Vec::new();
    for seed in 1..=seeds {
        let m = mag(&Circles { seed, ..circ }.samples(place, iron));
        let c = fit_auto(&m, with_place.then_some(&place.field), &s).expect("a fit");
        worst = worst.max(worst_heading_error_deg(
            &c.correction,
            place,
            iron,
            ROLL_DEG,
            PITCH_DEG,
        ));
        methods.push(c.method);
    }
    (worst, methods)
}

/// The case: Munich, ±4° tilt, hard iron (20, −35, 12) µT. The automatic choice
/// used to fit a 3-D diagonal ellipsoid (z offset −27 µT, 8.7° at 10° pitch).
#[test]
fn four_degree_circles_with_a_place_stay_within_1_5_deg() {
    let (place, iron) = (Place::munich(), Iron::car());
    let (worst, methods) = worst_auto(&place, &iron, Circles::default(), 10, true);
    println!("Munich car ±4°: worst {worst:.2}° at 10° pitch / 5° roll, {methods:?}");
    assert!(
        methods.iter().all(|m| *m == FitMethod::Ellipse),
        "{methods:?}"
    );
    assert!(worst <= 1.5, "{worst:.2}°");
    // the forced 3-D fit on the same data is what the automatic choice now avoids
    let m = mag(&Circles::default().samples(&place, &iron));
    let s = FitSettings::default();
    let d3 = fit(&m, FitMethod::EllipsoidDiagonal, Some(&place.field), &s).expect("3-D fit");
    let e3 = worst_heading_error_deg(&d3.correction, &place, &iron, ROLL_DEG, PITCH_DEG);
    let a = fit_auto(&m, Some(&place.field), &s).expect("fit");
    assert!(
        matches!(a.z_offset, ZOffset::Model { refined: true, .. }),
        "{:?}",
        a.z_offset
    );
    assert!(
        (a.correction.hard_iron[2] - 12.0).abs() < 3.0,
        "{:?}",
        a.correction.hard_iron
    );
    println!(
        "  forced diagonal ellipsoid: {e3:.2}°, z offset {:.1}",
        d3.correction.hard_iron[2]
    );
    assert!(e3 > 3.0 * worst.max(0.5), "{e3:.2}° vs {worst:.2}°");
}

/// A random vehicle iron: hard iron up to ±45 µT per axis, soft iron within ±10 % on the
/// diagonal and ±5 % off it (symmetric).
fn random_iron(rng: &mut ChaCha8Rng) -> Iron {
    let mut u = |a: f64| rng.random_range(-a..a);
    let (xy, xz, yz) = (u(0.05), u(0.05), u(0.05));
    Iron {
        d: Matrix3::new(
            1.0 + u(0.1),
            xy,
            xz,
            xy,
            1.0 + u(0.1),
            yz,
            xz,
            yz,
            1.0 + u(0.1),
        ),
        h_ut: Vector3::new(u(45.0), u(45.0), u(45.0)),
    }
}

/// Cases not used in choosing the settings: places from the equator to a dip of 77°,
/// random irons, tilt amplitudes 2–6°, two to three turns. With a place, every case uses
/// the 2-D fit constrained by the model, and every heading stays within the bound below;
/// without a place the z offset is unobserved (left at 0).
#[test]
fn held_out_places_irons_and_tilts() {
    let places = [
        ("Tokyo", Place::new(35.68, 139.69, 2026, 2, 1)),
        ("Nairobi", Place::new(-1.29, 36.82, 2025, 5, 1)),
        ("Buenos Aires", Place::new(-34.60, -58.38, 2027, 8, 1)),
        ("Madrid", Place::new(40.42, -3.70, 2026, 10, 1)),
        ("Perth", Place::new(-31.95, 115.86, 2025, 3, 1)),
        ("Anchorage", Place::new(61.22, -149.90, 2026, 7, 1)),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let s = FitSettings::default();
    for (k, (name, place)) in places.iter().enumerate() {
        for tilt_deg in [2.0, 4.0, 6.0] {
            let iron = random_iron(&mut rng);
            let circ = Circles {
                tilt_deg,
                turns: 2.0 + (k % 2) as f64,
                ..Circles::default()
            };
            let (worst, methods) = worst_auto(place, &iron, circ, 5, true);
            // the bound: 1.5° where the field's horizontal part is at least 40 % of the
            // vertical (dip up to 68°); steeper dips amplify the horizontal fit's error
            let dip = place.field.inclination_deg.abs();
            // (1.5° is not met there: the tilt displaces the horizontal components by
            // Z·sin τ, and the horizontal fit's error grows with Z/H; 3° guards the rest)
            let bound = if dip <= 68.0 { 1.5 } else { 3.0 };
            println!(
                "{name:12} dip {:5.1}° ±{tilt_deg}° h ({:.0}, {:.0}, {:.0}): worst {worst:.2}° (bound {bound})",
                place.field.inclination_deg, iron.h_ut[0], iron.h_ut[1], iron.h_ut[2]
            );
            assert!(
                methods.iter().all(|m| *m == FitMethod::Ellipse),
                "{name} {methods:?}"
            );
            assert!(worst <= bound, "{name} ±{tilt_deg}°: {worst:.2}°");
            let m = mag(&Circles { seed: 1, ..circ }.samples(place, &iron));
            let c = fit_auto(&m, None, &s).expect("fit");
            assert!(
                matches!(c.z_offset, ZOffset::Unobserved { .. }),
                "{:?}",
                c.z_offset
            );
            assert_eq!(c.correction.hard_iron[2], 0.0);
        }
    }
}

/// Readings of a sensor turned through all directions (a hand-rotated board, or a vehicle
/// on steep ground): yaw at random, roll and pitch within ±`tilt_deg`.
fn tumbled(place: &Place, iron: &Iron, tilt_deg: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..800)
        .map(|_| {
            let r = body_from_ned(
                rng.random_range(0.0..360.0),
                rng.random_range(-tilt_deg..tilt_deg),
                rng.random_range(-tilt_deg..tilt_deg),
            );
            let raw = iron.raw(r * place.b_mag_ned());
            let mut n = || rng.random_range(-0.25..0.25);
            [raw[0] + n(), raw[1] + n(), raw[2] + n()]
        })
        .collect()
}

/// Data that leave the plane still get a 3-D fit whose z offset is fitted and observed,
/// with and without a place, and the heading at 10°/5° is better than the level fit's.
#[test]
fn tilted_data_still_fit_in_3d() {
    let s = FitSettings::default();
    for (k, (place, iron, tilt_deg)) in [
        (Place::munich(), Iron::car(), 60.0),
        (
            Place::new(-33.92, 18.42, 2028, 6, 1),
            random_iron(&mut ChaCha8Rng::seed_from_u64(7)),
            45.0,
        ),
        (
            Place::new(61.22, -149.90, 2026, 7, 1),
            random_iron(&mut ChaCha8Rng::seed_from_u64(8)),
            60.0,
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let m = tumbled(&place, &iron, tilt_deg, k as u64 + 1);
        for p in [Some(&place.field), None] {
            let c = fit_auto(&m, p, &s).expect("fit");
            assert!(
                matches!(
                    c.method,
                    FitMethod::Sphere | FitMethod::EllipsoidDiagonal | FitMethod::Ellipsoid
                ),
                "±{tilt_deg}°: {:?}",
                c.method
            );
            assert!(
                matches!(c.z_offset, ZOffset::Fitted { sigma_in: Some(_) }),
                "{:?}",
                c.z_offset
            );
            if p.is_some() {
                let e = worst_heading_error_deg(&c.correction, &place, &iron, ROLL_DEG, PITCH_DEG);
                println!(
                    "±{tilt_deg}° {:?}: {e:.2}°, z offset {:.2} (truth {:.2})",
                    c.method, c.correction.hard_iron[2], iron.h_ut[2]
                );
                assert!(e < 0.5, "{e:.2}°");
                assert!((c.correction.hard_iron[2] - iron.h_ut[2]).abs() < 1.5);
            }
        }
    }
}

/// The heading cost the `warning:` line quotes: an iron error as large as the horizontal
/// field costs the tilt itself, and the level fit's figure is what the formula says.
#[test]
fn the_quoted_cost_matches_the_measured_heading_error() {
    let place = Place::munich();
    let iron = Iron::car();
    let m = mag(&Circles::default().samples(&place, &iron));
    let c = fit_auto(&m, Some(&place.field), &FitSettings::default()).expect("fit");
    // move the z offset by 2 µT: the worst heading error at a pure 10° pitch grows by at
    // most the formula's figure
    let base = worst_heading_error_deg(&c.correction, &place, &iron, 0.0, PITCH_DEG);
    let mut shifted = c.correction;
    shifted.hard_iron[2] += 2.0 / c.correction.soft_iron[2][2];
    let moved = worst_heading_error_deg(&shifted, &place, &iron, 0.0, PITCH_DEG);
    let cost = heading_error_from_z_error_deg(2.0, place.h_ut(), PITCH_DEG);
    println!("10° pitch: {base:.2}° -> {moved:.2}° (formula {cost:.2}°)");
    assert!(moved <= base + cost + 0.05 && moved >= cost - base - 0.05);
    assert!((heading_error_from_z_error_deg(1.0, 1.0, 10.0) - 10.0).abs() < 1e-9);
    assert!(
        (c.heading_cost_per_input_unit_deg(10.0)
            - heading_error_from_z_error_deg(1.0, place.h_ut(), 10.0))
        .abs()
            < 0.05
    );
}
