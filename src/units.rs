//! Unit conversions and defined constants, each written once. Names say what they convert:
//! `A_PER_B` is how many `A` make one `B`, so `x_b * A_PER_B` is `x` in `A`.

/// Standard gravity g₀ (CGPM 1901, exact), m/s²: the unit `g` of accelerometer ranges, and
/// the magnitude expected of a specific force at rest.
pub const STANDARD_GRAVITY_MPS2: f64 = 9.806_65;

/// Knots per m/s (one knot is 1852 m per hour).
pub const KNOTS_PER_MPS: f64 = 3600.0 / 1852.0;

/// km/h per m/s.
pub const KMH_PER_MPS: f64 = 3.6;

/// Nanotesla per microtesla: the World Magnetic Model gives nT, magnetometers µT.
pub const NT_PER_UT: f64 = 1000.0;

/// Microseconds per millisecond.
pub const US_PER_MS: f64 = 1000.0;
