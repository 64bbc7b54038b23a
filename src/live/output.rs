//! Outputs: each has its own writer thread behind a bounded queue, so that no output can
//! hold the filter back. A full queue drops the epoch for that output (counted `dropped`);
//! a TCP client whose queue is full is disconnected (`clients_dropped`) and the others go
//! on. Every epoch is one write (one datagram over UDP).

use super::latency::Latency;
use super::pty::Pty;
use super::spec::OutSpec;
use std::fs::File;
use std::io::{self, Write};
use std::net::{Shutdown, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

/// Epochs one TCP client may have waiting before it is dropped as too slow.
pub(crate) const CLIENT_QUEUE: usize = 64;
/// The kernel's send buffer of a TCP client, bytes: with [`CLIENT_QUEUE`] it bounds how
/// far behind a client may fall (about a minute of 1 Hz NMEA) before it is dropped.
pub(crate) const CLIENT_SEND_BUFFER: libc::c_int = 16 * 1024;
/// How long a write to a TCP client may block before the client is dropped.
pub(crate) const CLIENT_WRITE_TIMEOUT: Duration = Duration::from_secs(1);

/// One epoch's bytes and when the input that made it due arrived.
#[derive(Debug, Clone)]
pub(crate) struct Packet {
    /// The bytes.
    pub bytes: Arc<[u8]>,
    /// Arrival of the input that made the epoch due (`None`: written by the clock).
    pub arrived: Option<Instant>,
}

/// Counters of one output.
#[derive(Debug, Default)]
pub(crate) struct OutputCounters {
    /// Epochs written (to every client, for a server: once per client).
    pub written: AtomicU64,
    /// Epochs dropped: queue full, or (pty) no reader.
    pub dropped: AtomicU64,
    /// Write errors (UDP destination unreachable, a closed pipe).
    pub errors: AtomicU64,
    /// Clients accepted (servers).
    pub clients: AtomicU64,
    /// Clients disconnected for being too slow.
    pub clients_dropped: AtomicU64,
}

/// A snapshot of `OutputCounters`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct OutputReport {
    /// The output.
    pub spec: String,
    /// See `OutputCounters::written`.
    pub written: u64,
    /// See `OutputCounters::dropped`.
    pub dropped: u64,
    /// See `OutputCounters::errors`.
    pub errors: u64,
    /// See `OutputCounters::clients`.
    pub clients: u64,
    /// See `OutputCounters::clients_dropped`.
    pub clients_dropped: u64,
}

struct Client {
    tx: SyncSender<Packet>,
    stream: TcpStream,
}

enum Kind {
    Queue {
        tx: SyncSender<Packet>,
        done: Receiver<()>,
    },
    Clients(Arc<Mutex<Vec<Client>>>),
}

/// An open output.
pub(crate) struct Output {
    spec: OutSpec,
    kind: Kind,
    counters: Arc<OutputCounters>,
}

/// Writes one packet and counts it.
fn write_counted(w: &mut dyn Write, p: &Packet, c: &OutputCounters, lat: &Latency) -> bool {
    match w.write_all(&p.bytes).and_then(|()| w.flush()) {
        Ok(()) => {
            c.written.fetch_add(1, Ordering::Relaxed);
            if let Some(a) = p.arrived {
                lat.record(a.elapsed());
            }
            true
        }
        Err(_) => {
            c.errors.fetch_add(1, Ordering::Relaxed);
            false
        }
    }
}

/// Runs `f` for each packet on a writer thread; returns the queue and a "finished" signal.
fn spawn_writer(
    name: &str,
    queue: usize,
    mut f: impl FnMut(&Packet) + Send + 'static,
) -> io::Result<Kind> {
    let (tx, rx) = sync_channel::<Packet>(queue);
    let (done_tx, done) = sync_channel::<()>(1);
    thread::Builder::new()
        .name(format!("out {name}"))
        .spawn(move || {
            while let Ok(p) = rx.recv() {
                f(&p);
            }
            let _ = done_tx.send(());
        })?;
    Ok(Kind::Queue { tx, done })
}

impl Output {
    /// Opens an output: creates the file, binds the server, makes the pty and its symlink.
    ///
    /// # Errors
    /// What the system said.
    pub(crate) fn open(
        spec: &OutSpec,
        header: Option<Arc<[u8]>>,
        latency: Arc<Latency>,
        queue: usize,
    ) -> io::Result<Self> {
        let counters = Arc::new(OutputCounters::default());
        let c = counters.clone();
        let name = spec.to_string();
        let kind = match spec {
            OutSpec::Stdout => {
                let mut first = header;
                spawn_writer(&name, queue, move |p| {
                    let out = io::stdout();
                    let mut w = out.lock();
                    if let Some(h) = first.take() {
                        let _ = w.write_all(&h);
                    }
                    write_counted(&mut w, p, &c, &latency);
                })?
            }
            OutSpec::File(path) => {
                let mut f = File::create(path)?;
                if let Some(h) = &header {
                    f.write_all(h)?;
                }
                spawn_writer(&name, queue, move |p| {
                    write_counted(&mut f, p, &c, &latency);
                })?
            }
            OutSpec::Udp(addr) => {
                let sock = UdpSocket::bind(if addr.starts_with('[') {
                    "[::]:0"
                } else {
                    "0.0.0.0:0"
                })?;
                sock.connect(addr.as_str())?;
                if let Some(h) = &header {
                    let _ = sock.send(h);
                }
                spawn_writer(&name, queue, move |p| match sock.send(&p.bytes) {
                    Ok(_) => {
                        c.written.fetch_add(1, Ordering::Relaxed);
                        if let Some(a) = p.arrived {
                            latency.record(a.elapsed());
                        }
                    }
                    Err(_) => {
                        c.errors.fetch_add(1, Ordering::Relaxed);
                    }
                })?
            }
            OutSpec::Pty(path) => {
                let mut pty = Pty::open()?;
                pty.link(path)?;
                let mut had_reader = false;
                spawn_writer(&name, queue, move |p| {
                    let _keep = &pty;
                    let reader = pty.has_reader();
                    if !reader {
                        // Nobody reading: nothing to keep for later (a reader that opens
                        // gets current epochs, not a backlog).
                        if had_reader {
                            pty.flush();
                        }
                        had_reader = false;
                        c.dropped.fetch_add(1, Ordering::Relaxed);
                        return;
                    }
                    if !had_reader {
                        pty.flush();
                        had_reader = true;
                    }
                    let mut m = pty.master();
                    match m.write(&p.bytes) {
                        Ok(n) if n == p.bytes.len() => {
                            c.written.fetch_add(1, Ordering::Relaxed);
                            if let Some(a) = p.arrived {
                                latency.record(a.elapsed());
                            }
                        }
                        // A reader that stopped reading: its buffer is full.
                        Ok(_) => {
                            c.dropped.fetch_add(1, Ordering::Relaxed);
                        }
                        Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                            c.dropped.fetch_add(1, Ordering::Relaxed);
                        }
                        Err(_) => {
                            c.errors.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                })?
            }
            OutSpec::TcpListen(addr) => {
                let listener = TcpListener::bind(addr.as_str())?;
                let clients: Arc<Mutex<Vec<Client>>> = Arc::default();
                let list = clients.clone();
                thread::Builder::new()
                    .name(format!("accept {name}"))
                    .spawn(move || accept_clients(listener, list, header, c, latency))?;
                Kind::Clients(clients)
            }
        };
        Ok(Self {
            spec: spec.clone(),
            kind,
            counters,
        })
    }

    /// Queues a packet. Never blocks unless `wait` (a batch run: every input a file read
    /// as fast as it can be, where nothing has a deadline and nothing may be lost); a TCP
    /// client too slow for its queue is dropped either way.
    pub(crate) fn send(&self, p: &Packet, wait: bool) {
        match &self.kind {
            Kind::Queue { tx, .. } => {
                let sent = if wait {
                    tx.send(p.clone()).is_ok()
                } else {
                    tx.try_send(p.clone()).is_ok()
                };
                if !sent {
                    self.counters.dropped.fetch_add(1, Ordering::Relaxed);
                }
            }
            Kind::Clients(list) => {
                let Ok(mut list) = list.lock() else {
                    return;
                };
                list.retain(|cl| match cl.tx.try_send(p.clone()) {
                    Ok(()) => true,
                    Err(TrySendError::Full(_)) => {
                        let _ = cl.stream.shutdown(Shutdown::Both);
                        self.counters
                            .clients_dropped
                            .fetch_add(1, Ordering::Relaxed);
                        false
                    }
                    Err(TrySendError::Disconnected(_)) => false,
                });
            }
        }
    }

    /// The counters now.
    pub(crate) fn report(&self) -> OutputReport {
        report_of(&self.spec, &self.counters)
    }

    /// Closes the output, waiting until `deadline` for what is queued to be written.
    pub(crate) fn close(self, deadline: Instant) -> OutputReport {
        let Output {
            spec,
            kind,
            counters,
        } = self;
        match kind {
            Kind::Queue { tx, done } => {
                drop(tx);
                let _ = done.recv_timeout(deadline.saturating_duration_since(Instant::now()));
            }
            Kind::Clients(list) => {
                if let Ok(mut l) = list.lock() {
                    l.clear();
                }
                // Let the client threads write what they hold.
                let wait = deadline.saturating_duration_since(Instant::now());
                thread::sleep(wait.min(Duration::from_millis(50)));
            }
        }
        report_of(&spec, &counters)
    }
}

fn report_of(spec: &OutSpec, c: &OutputCounters) -> OutputReport {
    OutputReport {
        spec: spec.to_string(),
        written: c.written.load(Ordering::Relaxed),
        dropped: c.dropped.load(Ordering::Relaxed),
        errors: c.errors.load(Ordering::Relaxed),
        clients: c.clients.load(Ordering::Relaxed),
        clients_dropped: c.clients_dropped.load(Ordering::Relaxed),
    }
}

fn accept_clients(
    listener: TcpListener,
    list: Arc<Mutex<Vec<Client>>>,
    header: Option<Arc<[u8]>>,
    c: Arc<OutputCounters>,
    latency: Arc<Latency>,
) {
    for s in listener.incoming() {
        let Ok(mut stream) = s else {
            continue;
        };
        let _ = stream.set_nodelay(true);
        let _ = stream.set_write_timeout(Some(CLIENT_WRITE_TIMEOUT));
        {
            use std::os::unix::io::AsRawFd;
            let v = CLIENT_SEND_BUFFER;
            // SAFETY: setsockopt on a socket we own, with a c_int value.
            unsafe {
                libc::setsockopt(
                    stream.as_raw_fd(),
                    libc::SOL_SOCKET,
                    libc::SO_SNDBUF,
                    (&v as *const libc::c_int).cast(),
                    std::mem::size_of::<libc::c_int>() as libc::socklen_t,
                );
            }
        }
        let Ok(keep) = stream.try_clone() else {
            continue;
        };
        let (tx, rx) = sync_channel::<Packet>(CLIENT_QUEUE);
        let (c2, lat, head) = (c.clone(), latency.clone(), header.clone());
        let spawned = thread::Builder::new()
            .name("out client".into())
            .spawn(move || {
                if let Some(h) = head {
                    if stream.write_all(&h).is_err() {
                        return;
                    }
                }
                while let Ok(p) = rx.recv() {
                    if !write_counted(&mut stream, &p, &c2, &lat) {
                        break;
                    }
                }
                let _ = stream.shutdown(Shutdown::Both);
            });
        if spawned.is_err() {
            continue;
        }
        c.clients.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut l) = list.lock() {
            l.push(Client { tx, stream: keep });
        }
    }
}
