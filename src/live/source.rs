//! Where an input's bytes come from, connection after connection: each [`Connector`] opens
//! one byte stream at a time, and [`Reconnecting`] joins them into one endless stream for
//! the input's reader.
//!
//! - `tcp://` and `gpsd://` clients reconnect with backoff (50 ms, doubling to 1 s), and
//!   treat [`SILENCE`] without a byte as a dropped connection;
//! - `tcp-listen://` serves one sender at a time (the next waits in the backlog);
//! - `udp://` reads datagrams; one that does not end a line is ended (senders often send
//!   one sentence per datagram without CR LF);
//! - `serial:` is reopened (every 0.5 s) when the device disappears (a read error, a
//!   hang-up);
//! - `gpsd://` asks gpsd to watch with NMEA on and drops gpsd's JSON lines (`{...}`),
//!   counted `gpsd_json`.
//!
//! Between two connections the stream carries a line end, so that a line cut by the drop is
//! rejected alone instead of spoiling the first line after it.

use super::serial;
use super::spec::InSpec;
use std::fs::File;
use std::io::{self, Read, Write};
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// A connection silent this long is taken as dropped (TCP and gpsd clients, TCP server).
pub(crate) const SILENCE: Duration = Duration::from_secs(10);
/// First reconnection delay.
pub(crate) const BACKOFF_MIN: Duration = Duration::from_millis(50);
/// Longest reconnection delay.
pub(crate) const BACKOFF_MAX: Duration = Duration::from_secs(1);

/// Counters of an input's connections.
#[derive(Debug, Default)]
pub(crate) struct SourceCounters {
    /// Connections made (opens, accepts; 1 for a file).
    pub connects: AtomicU64,
    /// Connections lost (closed by the peer, read errors, silence, a device that went).
    pub drops: AtomicU64,
    /// gpsd JSON lines skipped.
    pub gpsd_json: AtomicU64,
}

/// A boxed byte stream.
pub(crate) type Stream = Box<dyn Read + Send>;

/// Opens an input's connections.
pub(crate) trait Connector: Send {
    /// The next connection; `None` when there will be no more (a file read once, a stop).
    fn connect(&mut self, stop: &AtomicBool) -> Option<Stream>;
    /// Whether the end of a connection is a drop (false for a file read once).
    fn drops(&self) -> bool {
        true
    }
}

/// Sleeps `d` in short steps, returning early (false) on a stop.
fn sleep_unless_stopped(d: Duration, stop: &AtomicBool) -> bool {
    let step = Duration::from_millis(20);
    let mut left = d;
    while !left.is_zero() {
        if stop.load(Ordering::Relaxed) {
            return false;
        }
        let s = left.min(step);
        std::thread::sleep(s);
        left -= s;
    }
    !stop.load(Ordering::Relaxed)
}

struct Once(Option<Stream>);
impl Connector for Once {
    fn connect(&mut self, _stop: &AtomicBool) -> Option<Stream> {
        self.0.take()
    }
    fn drops(&self) -> bool {
        false
    }
}

struct TcpClient {
    addr: String,
    gpsd: Option<Arc<SourceCounters>>,
    backoff: Duration,
}

impl Connector for TcpClient {
    fn connect(&mut self, stop: &AtomicBool) -> Option<Stream> {
        loop {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            match TcpStream::connect(self.addr.as_str()) {
                Ok(mut s) => {
                    let _ = s.set_read_timeout(Some(SILENCE));
                    let _ = s.set_nodelay(true);
                    self.backoff = BACKOFF_MIN;
                    if let Some(c) = &self.gpsd {
                        if s.write_all(b"?WATCH={\"enable\":true,\"nmea\":true};\n")
                            .is_err()
                        {
                            continue;
                        }
                        return Some(Box::new(GpsdFilter::new(s, c.clone())));
                    }
                    return Some(Box::new(s));
                }
                Err(_) => {
                    if !sleep_unless_stopped(self.backoff, stop) {
                        return None;
                    }
                    self.backoff = (self.backoff * 2).min(BACKOFF_MAX);
                }
            }
        }
    }
}

struct TcpServer(TcpListener);
impl Connector for TcpServer {
    fn connect(&mut self, stop: &AtomicBool) -> Option<Stream> {
        loop {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            match self.0.accept() {
                Ok((s, _)) => {
                    let _ = s.set_read_timeout(Some(SILENCE));
                    return Some(Box::new(s));
                }
                // Out of descriptors and the like: try again shortly.
                Err(_) => std::thread::sleep(BACKOFF_MIN),
            }
        }
    }
}

/// Datagrams as a byte stream, each ended by a line end.
struct Datagrams {
    sock: UdpSocket,
    buf: Vec<u8>,
    pos: usize,
    len: usize,
}

impl Read for Datagrams {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        while self.pos == self.len {
            // A UDP socket has no connection to lose: errors (an ICMP error reported on the
            // socket, an interrupted call) are waited out.
            let n = match self.sock.recv(&mut self.buf[..65_507]) {
                Ok(n) => n,
                Err(_) => {
                    std::thread::sleep(Duration::from_millis(10));
                    continue;
                }
            };
            if n == 0 {
                continue;
            }
            if !matches!(self.buf[n - 1], b'\n' | b'\r') {
                self.buf[n] = b'\n';
                self.len = n + 1;
            } else {
                self.len = n;
            }
            self.pos = 0;
        }
        let k = out.len().min(self.len - self.pos);
        out[..k].copy_from_slice(&self.buf[self.pos..self.pos + k]);
        self.pos += k;
        Ok(k)
    }
}

struct Serial {
    path: PathBuf,
    baud: u32,
}

impl Connector for Serial {
    fn connect(&mut self, stop: &AtomicBool) -> Option<Stream> {
        loop {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            match serial::open_raw(&self.path, self.baud) {
                Ok(f) => return Some(Box::new(f)),
                Err(_) => {
                    if !sleep_unless_stopped(Duration::from_millis(500), stop) {
                        return None;
                    }
                }
            }
        }
    }
}

/// Drops gpsd's JSON lines from its NMEA watch stream.
struct GpsdFilter<R> {
    inner: R,
    counters: Arc<SourceCounters>,
    /// At the start of a line.
    bol: bool,
    /// Inside a JSON line being dropped.
    json: bool,
    buf: Vec<u8>,
}

impl<R: Read> GpsdFilter<R> {
    fn new(inner: R, counters: Arc<SourceCounters>) -> Self {
        Self {
            inner,
            counters,
            bol: true,
            json: false,
            buf: vec![0; 16 * 1024],
        }
    }
}

impl<R: Read> Read for GpsdFilter<R> {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        loop {
            let want = out.len().min(self.buf.len());
            let n = self.inner.read(&mut self.buf[..want])?;
            if n == 0 {
                return Ok(0);
            }
            let mut k = 0;
            for &b in &self.buf[..n] {
                if self.bol && b == b'{' {
                    self.json = true;
                    self.counters.gpsd_json.fetch_add(1, Ordering::Relaxed);
                }
                let eol = b == b'\n' || b == b'\r';
                if !self.json {
                    out[k] = b;
                    k += 1;
                }
                if eol {
                    self.json = false;
                }
                self.bol = eol;
            }
            if k > 0 {
                return Ok(k);
            }
        }
    }
}

/// The connector of an input.
///
/// # Errors
/// A file that cannot be opened, an address that cannot be bound.
pub(crate) fn connector(
    spec: &InSpec,
    counters: &Arc<SourceCounters>,
) -> io::Result<Box<dyn Connector>> {
    Ok(match spec {
        InSpec::Stdin => Box::new(Once(Some(Box::new(io::stdin())))),
        InSpec::File(p) => Box::new(Once(Some(Box::new(io::BufReader::with_capacity(
            1 << 16,
            File::open(p)?,
        ))))),
        InSpec::TcpClient(a) => Box::new(TcpClient {
            addr: a.clone(),
            gpsd: None,
            backoff: BACKOFF_MIN,
        }),
        InSpec::Gpsd(a) => Box::new(TcpClient {
            addr: a.clone(),
            gpsd: Some(counters.clone()),
            backoff: BACKOFF_MIN,
        }),
        InSpec::TcpListen(a) => Box::new(TcpServer(TcpListener::bind(a.as_str())?)),
        InSpec::Udp(a) => {
            let sock = UdpSocket::bind(a.as_str())?;
            Box::new(Once(Some(Box::new(Datagrams {
                sock,
                buf: vec![0; 65_508],
                pos: 0,
                len: 0,
            }))))
        }
        InSpec::Serial { path, baud } => Box::new(Serial {
            path: path.clone(),
            baud: *baud,
        }),
    })
}

/// Connections joined into one stream, with a line end between two.
pub(crate) struct Reconnecting {
    connector: Box<dyn Connector>,
    cur: Option<Stream>,
    break_line: bool,
    counters: Arc<SourceCounters>,
    stop: Arc<AtomicBool>,
}

impl Reconnecting {
    /// A stream over `connector`'s connections, until it has none or `stop` is set.
    pub(crate) fn new(
        connector: Box<dyn Connector>,
        counters: Arc<SourceCounters>,
        stop: Arc<AtomicBool>,
    ) -> Self {
        Self {
            connector,
            cur: None,
            break_line: false,
            counters,
            stop,
        }
    }
}

impl Read for Reconnecting {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        loop {
            if out.is_empty() {
                return Ok(0);
            }
            let Some(cur) = self.cur.as_mut() else {
                match self.connector.connect(&self.stop) {
                    Some(s) => {
                        self.counters.connects.fetch_add(1, Ordering::Relaxed);
                        self.cur = Some(s);
                        continue;
                    }
                    None => return Ok(0),
                }
            };
            if self.break_line {
                self.break_line = false;
                out[0] = b'\n';
                return Ok(1);
            }
            match cur.read(out) {
                Ok(0) => {}
                Ok(n) => return Ok(n),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(_) => {}
            }
            // The connection ended: the next one starts on a new line.
            if self.connector.drops() {
                self.counters.drops.fetch_add(1, Ordering::Relaxed);
            }
            self.cur = None;
            self.break_line = true;
        }
    }
}
