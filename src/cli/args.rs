//! The options several commands share, the value parsers, and the option values that name
//! a library choice (`--format`, `--method`, `--yaw-source`, ...), as clap `ValueEnum`s that
//! convert into the library's types. Nothing here reads a file or runs anything.

use super::error::CliError;
use chrono::NaiveDate;
use clap::builder::{EnumValueParser, PossibleValue, TypedValueParser};
use clap::error::ErrorKind;
use clap::{Arg, Args, Command, ValueEnum};
use deadreckon::calibration::FitMethod;
use deadreckon::filter::Method;
use deadreckon::log::{CsvMapping, Format, Mount, ReadOptions};
use deadreckon::pipeline::MountMode;
use deadreckon::pipeline::PipelineConfig;
use deadreckon::sim::{Scenario, SimCalibration};
use std::ffi::OsStr;
use std::marker::PhantomData;

/// Parses one finite number.
pub fn parse_finite(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("'{s}' is not a finite number"))
    }
}

/// Parses `X,Y,Z` into three finite numbers.
pub fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers X,Y,Z, got {} value(s)",
            parts.len()
        ));
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = parse_finite(p)?;
    }
    Ok(v)
}

/// Parses `YYYY-MM-DD`.
pub fn parse_date(s: &str) -> Result<NaiveDate, String> {
    NaiveDate::parse_from_str(s.trim(), "%Y-%m-%d")
        .map_err(|_| format!("'{s}' is not a date YYYY-MM-DD"))
}

/// Parses `--mount` (a mounting; `auto` is [`InputArgs::mount_mode`]'s).
pub fn parse_mount(m: &str) -> Result<Mount, CliError> {
    m.parse::<Mount>()
        .map_err(|e| CliError::Usage(format!("--mount {m}: {e}")))
}

/// Parses `--map`: a mapping, or `@FILE` holding one.
pub fn parse_map(m: &str) -> Result<CsvMapping, CliError> {
    let text = match m.strip_prefix('@') {
        Some(path) => {
            std::fs::read_to_string(path).map_err(|e| CliError::Usage(format!("--map {m}: {e}")))?
        }
        None => m.to_string(),
    };
    text.parse::<CsvMapping>()
        .map_err(|e| CliError::Usage(format!("--map: {e}")))
}

/// The name a `ValueEnum` value is given on the command line.
pub fn value_name<E: ValueEnum>(v: &E) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// Parses a `ValueEnum` as clap does (its messages, the argument's `ignore_case`), with
/// blanks around the name ignored, as the library's `FromStr` for names ignores them.
#[derive(Debug, Clone, Copy)]
pub struct Trimmed<E>(PhantomData<E>);

impl<E> Trimmed<E> {
    /// The parser.
    pub fn new() -> Self {
        Trimmed(PhantomData)
    }
}

impl<E: ValueEnum + Clone + Send + Sync + 'static> TypedValueParser for Trimmed<E> {
    type Value = E;

    fn parse_ref(&self, cmd: &Command, arg: Option<&Arg>, value: &OsStr) -> Result<E, clap::Error> {
        let value = value.to_str().map_or(value, |s| OsStr::new(s.trim()));
        EnumValueParser::<E>::new().parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            E::value_variants().iter().filter_map(E::to_possible_value),
        ))
    }
}

/// A comma-separated list of `ValueEnum` names (`--methods paper,hold`): each parsed as
/// [`Trimmed`] does, empty items skipped, at least one name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameList<E>(pub Vec<E>);

/// Parses a [`NameList`].
#[derive(Debug, Clone, Copy)]
pub struct NameListParser<E>(PhantomData<E>);

impl<E> NameListParser<E> {
    /// The parser.
    pub fn new() -> Self {
        NameListParser(PhantomData)
    }
}

impl<E: ValueEnum + Clone + Send + Sync + 'static> TypedValueParser for NameListParser<E> {
    type Value = NameList<E>;

    fn parse_ref(
        &self,
        cmd: &Command,
        arg: Option<&Arg>,
        value: &OsStr,
    ) -> Result<NameList<E>, clap::Error> {
        let Some(text) = value.to_str() else {
            // Not UTF-8: clap's own message for a value it cannot read.
            return Trimmed::<E>::new()
                .parse_ref(cmd, arg, value)
                .map(|e| NameList(vec![e]));
        };
        let items = text.split(',').map(str::trim).filter(|s| !s.is_empty());
        let names = items
            .map(|s| Trimmed::<E>::new().parse_ref(cmd, arg, OsStr::new(s)))
            .collect::<Result<Vec<E>, _>>()?;
        if names.is_empty() {
            let long = arg.and_then(Arg::get_long).unwrap_or("value");
            return Err(clap::Error::raw(
                ErrorKind::ValueValidation,
                format!("--{long}: none given\n"),
            ));
        }
        Ok(NameList(names))
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            E::value_variants().iter().filter_map(E::to_possible_value),
        ))
    }
}

/// `--format`: how to read a log ([`Format`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    // Plain comments on the variants: doc comments would turn clap's one-line list of
    // possible values into a list with help texts.
    Auto,
    Nmea,
    Log,
    #[value(name = "gnsslogger")]
    GnssLogger,
    Csv,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Auto => Format::Auto,
            FormatArg::Nmea => Format::Nmea,
            FormatArg::Log => Format::Log,
            FormatArg::GnssLogger => Format::GnssLogger,
            FormatArg::Csv => Format::Csv,
        }
    }
}

/// `replay --method` and `drift --methods`: a navigator ([`Method`]), listed in the order
/// `replay --help` has always shown them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NavigatorArg {
    Fusion,
    Hold,
    Cv,
    Paper,
}

impl From<NavigatorArg> for Method {
    fn from(m: NavigatorArg) -> Method {
        match m {
            NavigatorArg::Fusion => Method::Fusion,
            NavigatorArg::Hold => Method::Hold,
            NavigatorArg::Cv => Method::Cv,
            NavigatorArg::Paper => Method::Paper,
        }
    }
}

/// `drift --methods`: a navigator, or `smoothed` (the smoother over the fusion filter's run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DriftMethodArg {
    Fusion,
    Hold,
    Cv,
    Paper,
    Smoothed,
}

impl DriftMethodArg {
    /// The navigator, `None` for `smoothed`.
    pub fn navigator(self) -> Option<Method> {
        match self {
            DriftMethodArg::Fusion => Some(Method::Fusion),
            DriftMethodArg::Hold => Some(Method::Hold),
            DriftMethodArg::Cv => Some(Method::Cv),
            DriftMethodArg::Paper => Some(Method::Paper),
            DriftMethodArg::Smoothed => None,
        }
    }
}

/// `calibrate --method`: the automatic choice or one fit ([`FitMethod`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FitMethodArg {
    Auto,
    #[value(name = "minmax")]
    MinMax,
    Ellipse,
    Sphere,
    Ellipsoid,
    #[value(name = "ellipsoid_diagonal")]
    EllipsoidDiagonal,
}

impl FitMethodArg {
    /// The fit this names; `None` for the automatic choice.
    pub fn fit_method(self) -> Option<FitMethod> {
        match self {
            FitMethodArg::Auto => None,
            FitMethodArg::MinMax => Some(FitMethod::MinMax),
            FitMethodArg::Ellipse => Some(FitMethod::Ellipse),
            FitMethodArg::Sphere => Some(FitMethod::Sphere),
            FitMethodArg::Ellipsoid => Some(FitMethod::Ellipsoid),
            FitMethodArg::EllipsoidDiagonal => Some(FitMethod::EllipsoidDiagonal),
        }
    }
}

/// `--yaw-source`: the yaw rate from gyro `z` of the (mounted) body frame, or from the gyro
/// projected on the accelerometer's gravity direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum YawSource {
    Z,
    Gravity,
}

impl YawSource {
    /// Sets the pipeline's yaw source; `None` leaves its default.
    pub fn apply(source: Option<YawSource>, cfg: &mut PipelineConfig) {
        match source {
            Some(YawSource::Gravity) => cfg.yaw_from_gravity = true,
            Some(YawSource::Z) => cfg.yaw_from_gravity = false,
            None => {}
        }
    }
}

/// `drift --sim-cal`: how the simulated vehicle's compass is calibrated ([`SimCalibration`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SimCalArg {
    Fitted,
    Exact,
}

impl From<SimCalArg> for SimCalibration {
    fn from(c: SimCalArg) -> SimCalibration {
        match c {
            SimCalArg::Fitted => SimCalibration::Fitted,
            SimCalArg::Exact => SimCalibration::Exact,
        }
    }
}

/// `simulate SCENARIO` and `drift --scenario`: a simulated drive ([`Scenario`]), any case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScenarioArg {
    City,
    Highway,
    Hills,
    Tunnel,
    Canyon,
    Mixed,
}

impl From<ScenarioArg> for Scenario {
    fn from(s: ScenarioArg) -> Scenario {
        match s {
            ScenarioArg::City => Scenario::City,
            ScenarioArg::Highway => Scenario::Highway,
            ScenarioArg::Hills => Scenario::Hills,
            ScenarioArg::Tunnel => Scenario::Tunnel,
            ScenarioArg::Canyon => Scenario::Canyon,
            ScenarioArg::Mixed => Scenario::Mixed,
        }
    }
}

/// How to read a log: the reader options every log-reading command shares.
#[derive(Args, Debug, Clone)]
pub struct InputArgs {
    /// Input format.
    #[arg(long, value_enum, default_value_t = FormatArg::Auto)]
    pub format: FormatArg,
    /// Date for inputs whose sentences carry none (GGA-only logs), YYYY-MM-DD.
    #[arg(long, value_parser = parse_date)]
    pub date: Option<NaiveDate>,
    /// CSV column mapping: `key=column[*scale],...`, or `@FILE` with one pair a line.
    #[arg(long)]
    pub map: Option<String>,
    /// Sensor mounting: `auto` (found from the data: down from gravity, forward from the
    /// speed changes, the yaw sign from the GNSS course rate; the default, and the identity
    /// for a log without ACC), an axis remap (`x=-z,y=x,z=-y`) or `rpy=ROLL,PITCH,YAW`
    /// degrees, each optionally followed by `;acc=-` (the accelerometer reads minus the
    /// specific force) and `;gyr=-` (the gyro's sign is reversed). `replay` and `drift` warn
    /// when a given mounting contradicts the data; other commands read `auto` as identity.
    #[arg(long, allow_hyphen_values = true)]
    pub mount: Option<String>,
    /// Receiver dates before this are moved forward 1024 weeks (GPS week rollover),
    /// YYYY-MM-DD. Default 2000-01-01.
    #[arg(long, value_parser = parse_date)]
    pub rollover_floor: Option<NaiveDate>,
    /// User-equivalent range error (1σ, m) for sigma_m from HDOP. Default 5.
    #[arg(long)]
    pub uere_m: Option<f64>,
    /// Accept a new timeline after N consecutive NMEA epochs that went back in time
    /// (receiver clock step, reset, concatenated logs); 0 turns it off (time going backwards
    /// is then always rejected). Default 2.
    #[arg(long, value_name = "N")]
    pub time_reset_after: Option<u32>,
    /// Accept NMEA sentences without a `*hh` checksum (by default only until the stream has
    /// shown a valid one; rejected as no_checksum after that).
    #[arg(long)]
    pub accept_no_checksum: bool,
    /// A line this far ahead of its stream's clock waits for the lines after it: a real
    /// pause if they follow it, a corrupted stamp (`time_jump`, one line lost) if they go on
    /// from the old time, s. Default 5; `inf` turns the check off.
    #[arg(long, value_name = "S")]
    pub time_jump_s: Option<f64>,
}

impl InputArgs {
    /// `--mount` for the pipeline: [`MountMode::Auto`] without it or with `auto`.
    pub fn mount_mode(&self) -> Result<MountMode, CliError> {
        match self.mount.as_deref().map(str::trim) {
            None => Ok(MountMode::Auto),
            Some(m) if m.eq_ignore_ascii_case("auto") => Ok(MountMode::Auto),
            Some(m) => parse_mount(m).map(MountMode::Fixed),
        }
    }

    /// The reader options for a command whose pipeline applies the mounting: the mounting
    /// is left to [`InputArgs::mount_mode`].
    pub fn read_options_unmounted(&self) -> Result<ReadOptions, CliError> {
        let mut o = self.read_options()?;
        o.mount = Mount::IDENTITY;
        Ok(o)
    }

    /// The reader options these arguments describe.
    pub fn read_options(&self) -> Result<ReadOptions, CliError> {
        let mut o = ReadOptions {
            format: self.format.into(),
            ..Default::default()
        };
        if let Some(d) = self.date {
            o.epoch.time.date = Some(d);
        }
        if let Some(d) = self.rollover_floor {
            o.epoch.time.rollover_floor = d;
        }
        if let Some(u) = self.uere_m {
            if !(u.is_finite() && u > 0.0) {
                return Err(CliError::Usage(format!(
                    "--uere-m {u}: want a positive number"
                )));
            }
            o.epoch.uere_m = u;
        }
        o.accept_no_checksum = self.accept_no_checksum;
        if let Some(n) = self.time_reset_after {
            o.epoch.time_reset_after = (n > 0).then_some(n);
        }
        if let Some(j) = self.time_jump_s {
            if j.is_nan() || j <= 0.0 {
                return Err(CliError::Usage(format!(
                    "--time-jump-s {j}: want a positive number of seconds (inf: off)"
                )));
            }
            o.time_jump_s = j;
        }
        if let MountMode::Fixed(m) = self.mount_mode()? {
            o.mount = m;
        }
        if let Some(m) = &self.map {
            o.csv = Some(parse_map(m)?);
        }
        Ok(o)
    }
}

/// `--lat/--lon`: a place for the World Magnetic Model, both or neither. The help texts are
/// `heading`'s; another command may reword them (`#[command(mut_arg(...))]`).
/// The navigator and what it is told, shared by `replay` and `live` (flattened into both).
#[derive(Args, Debug, Clone)]
pub struct NavArgs {
    /// Calibration file (JSON from `deadreckon calibrate`).
    #[arg(long)]
    pub cal: Option<String>,
    /// Navigator.
    #[arg(long, value_enum, default_value_t = NavigatorArg::Fusion)]
    pub method: NavigatorArg,
    /// The receiver's latency (a fix stamped t describes the position at t − latency), s:
    /// set it for logs whose fixes are stamped on arrival. Default 0.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub gnss_latency_s: f64,
    /// Yaw rate from gyro `z` of the (mounted) body frame, or from the gyro projected on
    /// the accelerometer's `gravity` direction (any sensor orientation). Default: the
    /// pipeline's default.
    #[arg(long, value_enum)]
    pub yaw_source: Option<YawSource>,
    /// How far behind the newest record a record may arrive and still be fused at its own
    /// time, s; older ones are counted `late`.
    #[arg(long, value_name = "S", default_value_t = 1.5)]
    pub reorder_window_s: f64,
}

#[derive(Args, Debug, Clone, Copy)]
pub struct PlaceArgs {
    /// Latitude, degrees (WGS84), for the declination from the World Magnetic Model.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite,
          requires = "lon")]
    pub lat: Option<f64>,
    /// Longitude, degrees (WGS84).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite,
          requires = "lat")]
    pub lon: Option<f64>,
}

impl PlaceArgs {
    /// Latitude and longitude, degrees, when both were given.
    pub fn lat_lon(&self) -> Option<(f64, f64)> {
        self.lat.zip(self.lon)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every value of a `ValueEnum`, by its command-line name.
    fn names<E: ValueEnum>() -> Vec<String> {
        E::value_variants().iter().map(value_name).collect()
    }

    #[test]
    fn option_values_carry_the_library_names() {
        for f in FormatArg::value_variants() {
            assert_eq!(value_name(f), Format::from(*f).as_str());
        }
        for m in NavigatorArg::value_variants() {
            assert_eq!(value_name(m), Method::from(*m).as_str());
        }
        for m in FitMethodArg::value_variants() {
            let want = m.fit_method().map_or("auto", FitMethod::name);
            assert_eq!(value_name(m), want);
        }
        for s in ScenarioArg::value_variants() {
            assert_eq!(value_name(s), Scenario::from(*s).as_str());
        }
        // Every library value is reachable, in the order the help lists them.
        assert_eq!(
            names::<FormatArg>(),
            ["auto", "nmea", "log", "gnsslogger", "csv"]
        );
        assert_eq!(names::<NavigatorArg>(), ["fusion", "hold", "cv", "paper"]);
        assert_eq!(
            names::<FitMethodArg>(),
            [
                "auto",
                "minmax",
                "ellipse",
                "sphere",
                "ellipsoid",
                "ellipsoid_diagonal"
            ]
        );
        assert_eq!(
            names::<ScenarioArg>(),
            Scenario::ALL.map(Scenario::as_str).to_vec()
        );
        assert_eq!(names::<YawSource>(), ["z", "gravity"]);
        assert_eq!(names::<SimCalArg>(), ["fitted", "exact"]);
    }

    #[derive(clap::Parser, Debug)]
    struct Lenient {
        #[arg(long, value_parser = NameListParser::<NavigatorArg>::new(), ignore_case = true)]
        methods: Option<NameList<NavigatorArg>>,
        #[arg(long, default_value = "mixed", value_parser = Trimmed::<ScenarioArg>::new(),
              ignore_case = true)]
        scenario: ScenarioArg,
    }

    fn lenient(args: &[&str]) -> Result<Lenient, clap::Error> {
        use clap::Parser as _;
        Lenient::try_parse_from(std::iter::once("t").chain(args.iter().copied()))
    }

    #[test]
    fn name_lists_and_scenarios_parse_as_the_library_names_them() {
        let a = lenient(&["--methods", " paper, HOLD,,fusion,", "--scenario", " City "]).unwrap();
        assert_eq!(
            a.methods,
            Some(NameList(vec![
                NavigatorArg::Paper,
                NavigatorArg::Hold,
                NavigatorArg::Fusion
            ]))
        );
        assert_eq!(a.scenario, ScenarioArg::City);
        let d = lenient(&[]).unwrap();
        assert_eq!((d.methods, d.scenario), (None, ScenarioArg::Mixed));

        let none = lenient(&["--methods", " , "]).unwrap_err();
        assert_eq!(none.kind(), ErrorKind::ValueValidation);
        assert!(none.to_string().contains("--methods: none given"), "{none}");
        let unknown = lenient(&["--methods", "paper,kalman"]).unwrap_err();
        assert_eq!(unknown.kind(), ErrorKind::InvalidValue);
        assert!(unknown.to_string().contains("'kalman'"), "{unknown}");
        let moon = lenient(&["--scenario", "moon"]).unwrap_err();
        assert_eq!(moon.kind(), ErrorKind::InvalidValue);
    }

    #[test]
    fn yaw_source_sets_or_leaves_the_pipeline_default() {
        let mut cfg = PipelineConfig::default();
        let default = cfg.yaw_from_gravity;
        YawSource::apply(None, &mut cfg);
        assert_eq!(cfg.yaw_from_gravity, default);
        YawSource::apply(Some(YawSource::Gravity), &mut cfg);
        assert!(cfg.yaw_from_gravity);
        YawSource::apply(Some(YawSource::Z), &mut cfg);
        assert!(!cfg.yaw_from_gravity);
    }

    #[test]
    fn values_parse_and_fail_clearly() {
        assert_eq!(parse_finite(" -1.5 "), Ok(-1.5));
        assert!(parse_finite("inf").is_err());
        assert!(parse_finite("x").is_err());
        assert_eq!(parse_vec3("1, 2,-3"), Ok([1.0, 2.0, -3.0]));
        assert!(parse_vec3("1,2").is_err());
        assert_eq!(
            parse_date("2024-02-29"),
            Ok(NaiveDate::from_ymd_opt(2024, 2, 29).unwrap())
        );
        assert!(parse_date("2023-02-29").is_err());
        assert!(parse_mount("x=q").is_err());
        assert!(parse_map("lat=x").is_err());
    }

    #[test]
    fn default_input_arguments_give_the_default_reader() {
        let a = InputArgs {
            format: FormatArg::Auto,
            date: None,
            map: None,
            mount: None,
            rollover_floor: None,
            uere_m: None,
            time_reset_after: None,
            accept_no_checksum: false,
            time_jump_s: None,
        };
        // ReadOptions has no PartialEq: compare what it prints.
        assert_eq!(
            format!("{:?}", a.read_options().unwrap()),
            format!("{:?}", ReadOptions::default())
        );
        let bad = InputArgs {
            uere_m: Some(0.0),
            ..a.clone()
        };
        assert!(bad.read_options().is_err());
        let off = InputArgs {
            time_reset_after: Some(0),
            time_jump_s: Some(f64::INFINITY),
            ..a.clone()
        };
        let o = off.read_options().unwrap();
        assert_eq!(o.epoch.time_reset_after, None);
        assert_eq!(o.time_jump_s, f64::INFINITY);
        let bad = InputArgs {
            time_jump_s: Some(-1.0),
            ..a
        };
        assert!(bad.read_options().is_err());
    }
}
