//! A pseudo-terminal that looks like a serial receiver to gpsd and apps: the master is
//! written here, the slave is opened by the reader through a symlink (Unix).

use std::fs::File;
use std::io;
use std::os::unix::io::{AsRawFd, FromRawFd};
use std::path::{Path, PathBuf};

/// A pseudo-terminal master with the path of its slave and, optionally, a symlink to it.
#[derive(Debug)]
pub struct Pty {
    master: File,
    slave: PathBuf,
    link: Option<PathBuf>,
}

impl Pty {
    /// A new pseudo-terminal, its slave in raw mode (no echo, no line editing), its master
    /// non-blocking.
    ///
    /// # Errors
    /// The system call that failed.
    pub fn open() -> io::Result<Self> {
        // SAFETY: posix_openpt returns a new fd or -1.
        let fd = unsafe { libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC) };
        if fd < 0 {
            return Err(io::Error::last_os_error());
        }
        // SAFETY: `fd` is ours.
        let master = unsafe { File::from_raw_fd(fd) };
        let mut name = [0 as libc::c_char; 128];
        // SAFETY: fd is a pty master; `name` has the length given.
        unsafe {
            if libc::grantpt(fd) != 0 || libc::unlockpt(fd) != 0 {
                return Err(io::Error::last_os_error());
            }
            if libc::ptsname_r(fd, name.as_mut_ptr(), name.len()) != 0 {
                return Err(io::Error::last_os_error());
            }
        }
        // SAFETY: ptsname_r wrote a NUL-terminated string into `name`.
        let slave = unsafe { std::ffi::CStr::from_ptr(name.as_ptr()) }
            .to_string_lossy()
            .into_owned();
        let slave = PathBuf::from(slave);
        // Raw mode on the slave side, so that nothing is echoed back or held for a line.
        let s = super::serial::open_raw(&slave, 115_200)?;
        drop(s);
        // SAFETY: fcntl on our own fd.
        unsafe {
            let fl = libc::fcntl(fd, libc::F_GETFL);
            if fl < 0 || libc::fcntl(fd, libc::F_SETFL, fl | libc::O_NONBLOCK) != 0 {
                return Err(io::Error::last_os_error());
            }
        }
        Ok(Self {
            master,
            slave,
            link: None,
        })
    }

    /// The slave's path (`/dev/pts/N`).
    pub fn slave_path(&self) -> &Path {
        &self.slave
    }

    /// Makes `path` a symlink to the slave, replacing an older symlink (never a file).
    ///
    /// # Errors
    /// `path` exists and is not a symlink, or the link cannot be made.
    pub fn link(&mut self, path: &Path) -> io::Result<()> {
        if let Ok(m) = std::fs::symlink_metadata(path) {
            if !m.file_type().is_symlink() {
                return Err(io::Error::new(
                    io::ErrorKind::AlreadyExists,
                    "exists and is not a symlink",
                ));
            }
            std::fs::remove_file(path)?;
        }
        std::os::unix::fs::symlink(&self.slave, path)?;
        self.link = Some(path.to_path_buf());
        Ok(())
    }

    /// The master: write what the slave's reader reads.
    pub fn master(&self) -> &File {
        &self.master
    }

    /// Whether a reader has the slave open (the master reports a hang-up while none has).
    pub fn has_reader(&self) -> bool {
        let mut p = libc::pollfd {
            fd: self.master.as_raw_fd(),
            events: libc::POLLOUT,
            revents: 0,
        };
        // SAFETY: one valid pollfd, no wait.
        let n = unsafe { libc::poll(&mut p, 1, 0) };
        n >= 0 && p.revents & libc::POLLHUP == 0
    }

    /// Discards what is queued in both directions (stale output while no one read, and
    /// what the reader wrote: gpsd's probes).
    pub fn flush(&self) {
        // SAFETY: tcflush on our own master fd.
        unsafe {
            libc::tcflush(self.master.as_raw_fd(), libc::TCIOFLUSH);
        }
    }
}

impl Drop for Pty {
    fn drop(&mut self) {
        if let Some(l) = &self.link {
            if std::fs::read_link(l).is_ok_and(|t| t == self.slave) {
                let _ = std::fs::remove_file(l);
            }
        }
    }
}
