//! Waiting for a socket to become readable with microsecond precision. `SO_RCVTIMEO`
//! rounds up to the kernel's tick (4 ms at HZ = 250), too coarse for a 5 ms period;
//! `ppoll` takes a timespec and sleeps on a high-resolution timer.

use std::os::fd::RawFd;
use std::time::Duration;

/// Whether `fd` has data (or end of file) within `timeout`; zero polls without waiting.
pub fn wait_readable(fd: RawFd, timeout: Duration) -> std::io::Result<bool> {
    let mut pfd = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    let ts = libc::timespec {
        tv_sec: libc::time_t::try_from(timeout.as_secs()).unwrap_or(libc::time_t::MAX),
        // Below 1e9: fits any c_long.
        tv_nsec: timeout.subsec_nanos() as libc::c_long,
    };
    // SAFETY: one valid pollfd, a valid timespec, no signal mask.
    let r = unsafe { libc::ppoll(&mut pfd, 1, &ts, std::ptr::null()) };
    if r < 0 {
        let e = std::io::Error::last_os_error();
        if e.kind() == std::io::ErrorKind::Interrupted {
            return Ok(false);
        }
        return Err(e);
    }
    Ok(r > 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::os::fd::AsRawFd;
    use std::time::Instant;

    #[test]
    fn waits_about_as_long_as_asked() {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let mut c = std::net::TcpStream::connect(l.local_addr().unwrap()).unwrap();
        let (s, _) = l.accept().unwrap();
        let t0 = Instant::now();
        assert!(!wait_readable(s.as_raw_fd(), Duration::from_micros(300)).unwrap());
        let waited = t0.elapsed();
        assert!(waited >= Duration::from_micros(300));
        c.write_all(b"x").unwrap();
        assert!(wait_readable(s.as_raw_fd(), Duration::from_secs(1)).unwrap());
    }
}
