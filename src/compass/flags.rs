//! How far to trust one compass reading.

/// Quality flags of a compass reading. All `false` means a clean reading.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct CompassFlags {
    /// The accelerometer does not measure gravity alone (|a| departs from g beyond the
    /// tolerance, or no accelerometer was given and level was assumed).
    pub tilt_unreliable: bool,
    /// Field magnitude or dip far from what the World Magnetic Model expects here.
    pub magnetic_disturbance: bool,
    /// The horizontal field is too weak for a heading (near a magnetic pole).
    pub near_magnetic_pole: bool,
    /// No heading could be computed (zero horizontal field).
    pub heading_undefined: bool,
}

impl CompassFlags {
    /// The flags that are set, by name, as the CLI prints them.
    pub fn names(&self) -> impl Iterator<Item = &'static str> {
        [
            (self.tilt_unreliable, "tilt_unreliable"),
            (self.magnetic_disturbance, "magnetic_disturbance"),
            (self.near_magnetic_pole, "near_magnetic_pole"),
            (self.heading_undefined, "heading_undefined"),
        ]
        .into_iter()
        .filter(|(set, _)| *set)
        .map(|(_, name)| name)
    }

    /// Whether any flag is set.
    pub fn any(&self) -> bool {
        self.tilt_unreliable
            || self.magnetic_disturbance
            || self.near_magnetic_pole
            || self.heading_undefined
    }
}
