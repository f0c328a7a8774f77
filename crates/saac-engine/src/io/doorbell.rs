//! A doorbell from the control thread to an I/O task: an eventfd. Ringing it is one
//! non-blocking `write(2)`: no lock, no allocation, no wait on a task or the runtime's
//! queues (waking a tokio task from outside the runtime would take the runtime's lock).
//! The task awaits the fd's readability through tokio's reactor.

use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::sync::Arc;

use tokio::io::unix::AsyncFd;

/// The ringing end; cheap to clone.
#[derive(Debug, Clone)]
pub struct Bell {
    fd: Arc<OwnedFd>,
}

/// The listening end, for one tokio task.
#[derive(Debug)]
pub struct Listener {
    fd: AsyncFd<Arc<OwnedFd>>,
}

/// A new doorbell. The listener must be made inside the runtime (it registers the fd).
pub fn new() -> io::Result<(Bell, impl FnOnce() -> io::Result<Listener>)> {
    // SAFETY: eventfd takes no pointers; a negative return is an error, checked below.
    let raw = unsafe { libc::eventfd(0, libc::EFD_NONBLOCK | libc::EFD_CLOEXEC) };
    if raw < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `raw` is a fresh descriptor that nothing else owns.
    let fd = Arc::new(unsafe { OwnedFd::from_raw_fd(raw) });
    let bell = Bell { fd: fd.clone() };
    let listen = move || {
        // SAFETY: the Arc keeps the descriptor open for as long as the registration
        // lives: the AsyncFd owns one of its clones.
        unsafe { AsyncFd::register(fd) }
            .map(|fd| Listener { fd })
            .map_err(io::Error::from)
    };
    Ok((bell, listen))
}

impl Bell {
    /// Ring: never blocks. A full counter (2^64 − 2 rings unheard) is still a ring.
    pub fn ring(&self) {
        let one: u64 = 1;
        // SAFETY: writes 8 bytes from a live u64 to an eventfd we own.
        let _ = unsafe { libc::write(self.fd.as_raw_fd(), (&one as *const u64).cast(), 8) };
    }
}

impl Listener {
    /// Wait for at least one ring since the last wait; the rings are counted as one.
    pub async fn wait(&mut self) -> io::Result<()> {
        loop {
            let mut guard = self.fd.readable().await?;
            let mut n: u64 = 0;
            // SAFETY: reads 8 bytes into a live u64 from an eventfd we own.
            let r = unsafe { libc::read(guard.get_inner().as_raw_fd(), (&mut n as *mut u64).cast(), 8) };
            if r == 8 {
                return Ok(());
            }
            let e = io::Error::last_os_error();
            if e.kind() == io::ErrorKind::WouldBlock {
                guard.clear_ready();
                continue;
            }
            return Err(e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_before_the_wait_is_heard_and_many_rings_are_one() {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        let (bell, listen) = new().unwrap();
        rt.block_on(async move {
            let mut l = listen().unwrap();
            bell.ring();
            bell.ring();
            bell.ring();
            l.wait().await.unwrap();
            // The three rings were one: a second wait times out.
            let again = tokio::time::timeout(std::time::Duration::from_millis(20), l.wait()).await;
            assert!(again.is_err());
            let b = bell.clone();
            std::thread::spawn(move || {
                std::thread::sleep(std::time::Duration::from_millis(5));
                b.ring();
            });
            tokio::time::timeout(std::time::Duration::from_secs(2), l.wait())
                .await
                .expect("a ring from another thread wakes the task")
                .unwrap();
        });
    }
}
