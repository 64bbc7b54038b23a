//! `--in` and `--out` specifications: what each names, parsed once at the start.

use std::fmt;
use std::path::PathBuf;

/// Default serial speed, baud.
pub(crate) const DEFAULT_BAUD: u32 = 9600;

/// An input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InSpec {
    /// `-`: standard input.
    Stdin,
    /// A file, replayed at `--pace` × its own clock (0: as fast as it can be read).
    File(PathBuf),
    /// `tcp://HOST:PORT`: a client that reconnects with backoff.
    TcpClient(String),
    /// `tcp-listen://ADDR:PORT`: a server; one sender at a time.
    TcpListen(String),
    /// `udp://ADDR:PORT`: listens for datagrams.
    Udp(String),
    /// `serial:PATH[@BAUD]`: a serial line in raw mode, reopened when it disappears.
    Serial {
        /// Device path.
        path: PathBuf,
        /// Speed, baud.
        baud: u32,
    },
    /// `gpsd://HOST:PORT`: a gpsd client watching with NMEA on.
    Gpsd(String),
}

/// An output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutSpec {
    /// `-`: standard output.
    Stdout,
    /// A file (created or truncated).
    File(PathBuf),
    /// `udp://HOST:PORT`: one datagram per epoch.
    Udp(String),
    /// `tcp-listen://ADDR:PORT`: any number of clients.
    TcpListen(String),
    /// `pty:PATH`: a pseudo-terminal with a symlink at PATH.
    Pty(PathBuf),
}

/// A specification that names nothing usable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecError {
    /// The text given.
    pub spec: String,
    /// What is wrong with it.
    pub why: &'static str,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.spec, self.why)
    }
}

impl std::error::Error for SpecError {}

fn host_port(spec: &str, rest: &str) -> Result<String, SpecError> {
    let err = |why| SpecError {
        spec: spec.to_string(),
        why,
    };
    let (host, port) = rest.rsplit_once(':').ok_or(err("want HOST:PORT"))?;
    if host.is_empty() {
        return Err(err("want HOST:PORT (the host is empty)"));
    }
    port.parse::<u16>()
        .map_err(|_| err("want HOST:PORT with a port 0–65535"))?;
    Ok(rest.to_string())
}

impl InSpec {
    /// Parses an `--in` value.
    ///
    /// # Errors
    /// [`SpecError`] for an unknown scheme, a missing port, a bad baud rate.
    pub fn parse(s: &str) -> Result<Self, SpecError> {
        let err = |why| SpecError {
            spec: s.to_string(),
            why,
        };
        if s == "-" {
            return Ok(InSpec::Stdin);
        }
        if let Some(r) = s.strip_prefix("tcp://") {
            return Ok(InSpec::TcpClient(host_port(s, r)?));
        }
        if let Some(r) = s.strip_prefix("tcp-listen://") {
            return Ok(InSpec::TcpListen(host_port(s, r)?));
        }
        if let Some(r) = s.strip_prefix("udp://") {
            return Ok(InSpec::Udp(host_port(s, r)?));
        }
        if let Some(r) = s.strip_prefix("gpsd://") {
            return Ok(InSpec::Gpsd(host_port(s, r)?));
        }
        if let Some(r) = s.strip_prefix("serial:") {
            let (path, baud) = match r.rsplit_once('@') {
                Some((p, b)) => (
                    p,
                    b.parse::<u32>()
                        .ok()
                        .filter(|b| super::serial::baud_supported(*b))
                        .ok_or(err("want serial:PATH[@BAUD] with a standard baud rate"))?,
                ),
                None => (r, DEFAULT_BAUD),
            };
            if path.is_empty() {
                return Err(err("want serial:PATH[@BAUD]"));
            }
            return Ok(InSpec::Serial {
                path: PathBuf::from(path),
                baud,
            });
        }
        if s.contains("://") {
            return Err(err(
                "unknown input scheme (want -, FILE, tcp://, tcp-listen://, udp://, serial:, gpsd://)",
            ));
        }
        if s.is_empty() {
            return Err(err("empty input"));
        }
        Ok(InSpec::File(PathBuf::from(s)))
    }

    /// Whether the input is a file replayed by its own clock (`--pace`).
    pub fn is_file(&self) -> bool {
        matches!(self, InSpec::File(_))
    }
}

impl OutSpec {
    /// Parses an `--out` value.
    ///
    /// # Errors
    /// [`SpecError`] for an unknown scheme or a missing port.
    pub fn parse(s: &str) -> Result<Self, SpecError> {
        let err = |why| SpecError {
            spec: s.to_string(),
            why,
        };
        if s == "-" {
            return Ok(OutSpec::Stdout);
        }
        if let Some(r) = s.strip_prefix("udp://") {
            return Ok(OutSpec::Udp(host_port(s, r)?));
        }
        if let Some(r) = s.strip_prefix("tcp-listen://") {
            return Ok(OutSpec::TcpListen(host_port(s, r)?));
        }
        if let Some(r) = s.strip_prefix("pty:") {
            if r.is_empty() {
                return Err(err("want pty:PATH"));
            }
            return Ok(OutSpec::Pty(PathBuf::from(r)));
        }
        if s.contains("://") {
            return Err(err(
                "unknown output scheme (want -, FILE, udp://, tcp-listen://, pty:)",
            ));
        }
        if s.is_empty() {
            return Err(err("empty output"));
        }
        Ok(OutSpec::File(PathBuf::from(s)))
    }
}

impl fmt::Display for InSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InSpec::Stdin => f.write_str("-"),
            InSpec::File(p) => write!(f, "{}", p.display()),
            InSpec::TcpClient(a) => write!(f, "tcp://{a}"),
            InSpec::TcpListen(a) => write!(f, "tcp-listen://{a}"),
            InSpec::Udp(a) => write!(f, "udp://{a}"),
            InSpec::Serial { path, baud } => write!(f, "serial:{}@{baud}", path.display()),
            InSpec::Gpsd(a) => write!(f, "gpsd://{a}"),
        }
    }
}

impl fmt::Display for OutSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutSpec::Stdout => f.write_str("-"),
            OutSpec::File(p) => write!(f, "{}", p.display()),
            OutSpec::Udp(a) => write!(f, "udp://{a}"),
            OutSpec::TcpListen(a) => write!(f, "tcp-listen://{a}"),
            OutSpec::Pty(p) => write!(f, "pty:{}", p.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_and_outputs_parse() {
        assert_eq!(InSpec::parse("-").unwrap(), InSpec::Stdin);
        assert_eq!(
            InSpec::parse("serial:/dev/ttyUSB0").unwrap(),
            InSpec::Serial {
                path: "/dev/ttyUSB0".into(),
                baud: 9600
            }
        );
        assert_eq!(
            InSpec::parse("serial:/dev/ttyACM0@115200").unwrap(),
            InSpec::Serial {
                path: "/dev/ttyACM0".into(),
                baud: 115_200
            }
        );
        assert!(InSpec::parse("serial:/dev/x@1234").is_err());
        assert!(InSpec::parse("tcp://host").is_err());
        assert!(InSpec::parse("tcp://:80").is_err());
        assert!(InSpec::parse("ftp://x:1").is_err());
        assert_eq!(
            InSpec::parse("gpsd://localhost:2947").unwrap(),
            InSpec::Gpsd("localhost:2947".into())
        );
        assert_eq!(
            OutSpec::parse("pty:/tmp/gps0").unwrap(),
            OutSpec::Pty("/tmp/gps0".into())
        );
        assert_eq!(
            OutSpec::parse("udp://127.0.0.1:5000").unwrap(),
            OutSpec::Udp("127.0.0.1:5000".into())
        );
        assert!(OutSpec::parse("tcp://x:1").is_err());
        assert_eq!(
            OutSpec::parse("out.nmea").unwrap(),
            OutSpec::File("out.nmea".into())
        );
    }
}
