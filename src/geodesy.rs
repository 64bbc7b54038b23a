//! WGS84 geodetic coordinates ↔ a local east/north/up frame in metres, in `f64`.
//!
//! The local frame is the tangent plane at a reference point (the first accepted fix, say):
//! exact ECEF ↔ ENU rotation, so it stays correct for drives of hundreds of kilometres.
//! See [`docs/conventions.md`](crate::conventions).

use crate::math::{atan2, cos, hypot, sin, sin_cos, sqrt};

/// WGS84 semi-major axis, m.
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
const E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// A geodetic position on WGS84.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Height above the ellipsoid, m.
    pub height_m: f64,
}

/// Geodetic → Earth-centred Earth-fixed, m.
pub fn geodetic_to_ecef(p: &Geodetic) -> [f64; 3] {
    let (sl, cl) = sin_cos(p.lat_deg.to_radians());
    let (so, co) = sin_cos(p.lon_deg.to_radians());
    let n = WGS84_A_M / sqrt(1.0 - E2 * sl * sl);
    [
        (n + p.height_m) * cl * co,
        (n + p.height_m) * cl * so,
        (n * (1.0 - E2) + p.height_m) * sl,
    ]
}

/// ECEF → geodetic (Bowring's method with two refinements; sub-millimetre at the surface).
pub fn ecef_to_geodetic(x: [f64; 3]) -> Geodetic {
    let lon = atan2(x[1], x[0]);
    let p = hypot(x[0], x[1]);
    let b = WGS84_A_M * (1.0 - WGS84_F);
    let ep2 = E2 / (1.0 - E2);
    let mut lat = atan2(x[2], p * (1.0 - E2));
    for _ in 0..4 {
        let beta = atan2((1.0 - WGS84_F) * sin(lat), cos(lat));
        let (sb, cb) = sin_cos(beta);
        lat = atan2(
            x[2] + ep2 * b * sb * sb * sb,
            p - E2 * WGS84_A_M * cb * cb * cb,
        );
    }
    let sl = sin(lat);
    let n = WGS84_A_M / sqrt(1.0 - E2 * sl * sl);
    let h = if cos(lat).abs() > 1e-9 {
        p / cos(lat) - n
    } else {
        x[2].abs() - b
    };
    Geodetic {
        lat_deg: lat.to_degrees(),
        lon_deg: lon.to_degrees(),
        height_m: h,
    }
}

/// A local east/north/up tangent frame anchored at a reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: Geodetic,
    origin_ecef: [f64; 3],
    // Rows: east, north, up unit vectors in ECEF.
    rot: [[f64; 3]; 3],
}

impl LocalFrame {
    /// A frame whose origin is `origin`.
    pub fn new(origin: Geodetic) -> Self {
        let (sl, cl) = sin_cos(origin.lat_deg.to_radians());
        let (so, co) = sin_cos(origin.lon_deg.to_radians());
        let rot = [
            [-so, co, 0.0],
            [-sl * co, -sl * so, cl],
            [cl * co, cl * so, sl],
        ];
        Self {
            origin,
            origin_ecef: geodetic_to_ecef(&origin),
            rot,
        }
    }

    /// The reference point.
    pub fn origin(&self) -> Geodetic {
        self.origin
    }

    /// Geodetic → local `[east_m, north_m, up_m]`.
    pub fn to_enu(&self, p: &Geodetic) -> [f64; 3] {
        let x = geodetic_to_ecef(p);
        let d = [
            x[0] - self.origin_ecef[0],
            x[1] - self.origin_ecef[1],
            x[2] - self.origin_ecef[2],
        ];
        let r = &self.rot;
        [
            r[0][0] * d[0] + r[0][1] * d[1] + r[0][2] * d[2],
            r[1][0] * d[0] + r[1][1] * d[1] + r[1][2] * d[2],
            r[2][0] * d[0] + r[2][1] * d[1] + r[2][2] * d[2],
        ]
    }

    /// Local `[east_m, north_m, up_m]` → geodetic.
    pub fn to_geodetic(&self, enu: [f64; 3]) -> Geodetic {
        let r = &self.rot;
        let o = &self.origin_ecef;
        let x = [
            o[0] + r[0][0] * enu[0] + r[1][0] * enu[1] + r[2][0] * enu[2],
            o[1] + r[0][1] * enu[0] + r[1][1] * enu[1] + r[2][1] * enu[2],
            o[2] + r[0][2] * enu[0] + r[1][2] * enu[1] + r[2][2] * enu[2],
        ];
        ecef_to_geodetic(x)
    }

    /// Geodetic latitude/longitude at a local east/north position on the tangent plane's
    /// ellipsoid height (the filter works in 2-D).
    pub fn en_to_lat_lon(&self, east_m: f64, north_m: f64) -> (f64, f64) {
        // The point at the origin's ellipsoid height whose tangent-plane projection is
        // (east, north): start from the spherical drop of the surface, then refine.
        let d2 = east_m * east_m + north_m * north_m;
        let up = -d2 / (2.0 * (WGS84_A_M + self.origin.height_m));
        let mut g = self.to_geodetic([east_m, north_m, up]);
        for _ in 0..3 {
            let (e, n) = self.lat_lon_to_en(g.lat_deg, g.lon_deg);
            let (de, dn) = (east_m - e, north_m - n);
            if de.abs() < 1e-6 && dn.abs() < 1e-6 {
                break;
            }
            let enu = self.to_enu(&Geodetic {
                height_m: self.origin.height_m,
                ..g
            });
            g = self.to_geodetic([enu[0] + de, enu[1] + dn, enu[2]]);
        }
        (g.lat_deg, g.lon_deg)
    }

    /// Local east/north of a latitude/longitude (height taken as the origin's).
    pub fn lat_lon_to_en(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let enu = self.to_enu(&Geodetic {
            lat_deg,
            lon_deg,
            height_m: self.origin.height_m,
        });
        (enu[0], enu[1])
    }
}

/// Great-circle-free horizontal distance between two points, m (through a local frame at `a`).
pub fn horizontal_distance_m(a_lat: f64, a_lon: f64, b_lat: f64, b_lon: f64) -> f64 {
    let f = LocalFrame::new(Geodetic {
        lat_deg: a_lat,
        lon_deg: a_lon,
        height_m: 0.0,
    });
    let (e, n) = f.lat_lon_to_en(b_lat, b_lon);
    hypot(e, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn one_degree_of_latitude_at_45n() {
        // 1° of latitude at 45° N on WGS84 is 111 132.95 m (meridian arc).
        let d = horizontal_distance_m(44.5, 10.0, 45.5, 10.0);
        assert!((d - 111_132.95).abs() < 15.0, "{d}");
    }

    proptest! {
        #[test]
        fn round_trip(lat in -80.0f64..80.0, lon in -179.0f64..179.0, e in -50_000.0f64..50_000.0, n in -50_000.0f64..50_000.0) {
            let f = LocalFrame::new(Geodetic { lat_deg: lat, lon_deg: lon, height_m: 100.0 });
            let (la, lo) = f.en_to_lat_lon(e, n);
            let (e2, n2) = f.lat_lon_to_en(la, lo);
            prop_assert!((e - e2).abs() < 1e-3 && (n - n2).abs() < 1e-3, "{e} {n} -> {e2} {n2}");
        }
    }
}
