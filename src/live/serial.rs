//! Opening a serial line in raw mode through termios (Unix).

use std::fs::File;
use std::io;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::io::FromRawFd;
use std::path::Path;

/// The speed constant of a baud rate, if termios has one.
fn speed(baud: u32) -> Option<libc::speed_t> {
    Some(match baud {
        1200 => libc::B1200,
        2400 => libc::B2400,
        4800 => libc::B4800,
        9600 => libc::B9600,
        19_200 => libc::B19200,
        38_400 => libc::B38400,
        57_600 => libc::B57600,
        115_200 => libc::B115200,
        230_400 => libc::B230400,
        460_800 => libc::B460800,
        921_600 => libc::B921600,
        _ => return None,
    })
}

/// Whether `baud` is one of the standard rates (1200 to 921600).
pub(crate) fn baud_supported(baud: u32) -> bool {
    speed(baud).is_some()
}

/// Opens `path` for reading, in raw mode at `baud` (8N1, no flow control, no echo, reads
/// return as soon as a byte is there). A path that is not a terminal (a FIFO, a file) is
/// read as it is.
///
/// # Errors
/// The `open` or `tcsetattr` error.
pub(crate) fn open_raw(path: &Path, baud: u32) -> io::Result<File> {
    let sp = speed(baud).ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "baud"))?;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes())
        .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "path holds NUL"))?;
    // SAFETY: `c` is a valid NUL-terminated path; the flags are plain constants.
    let fd = unsafe { libc::open(c.as_ptr(), libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC) };
    if fd < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `fd` was just opened and is owned by nobody else.
    let file = unsafe { File::from_raw_fd(fd) };
    // SAFETY: termios is plain data; tcgetattr fills it or fails.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    if unsafe { libc::tcgetattr(fd, &mut t) } != 0 {
        let e = io::Error::last_os_error();
        return if e.raw_os_error() == Some(libc::ENOTTY) {
            Ok(file)
        } else {
            Err(e)
        };
    }
    // SAFETY: `t` came from tcgetattr; these calls only edit it and apply it to `fd`.
    unsafe {
        libc::cfmakeraw(&mut t);
        t.c_cflag |= libc::CLOCAL | libc::CREAD;
        t.c_cc[libc::VMIN] = 1;
        t.c_cc[libc::VTIME] = 0;
        libc::cfsetispeed(&mut t, sp);
        libc::cfsetospeed(&mut t, sp);
        if libc::tcsetattr(fd, libc::TCSANOW, &t) != 0 {
            return Err(io::Error::last_os_error());
        }
    }
    Ok(file)
}
