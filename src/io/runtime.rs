//! The tokio runtime the network I/O of a run lives on: its own worker threads at the
//! normal priority, kept off the control thread's CPU where the machine has another one.
//! The control thread never enters it; it only hands data through `latest` cells and
//! rings and rings a `doorbell`.

use std::io;
use std::time::Duration;

pub use tokio::runtime::Handle;

/// A runtime owned by a backend or an emulator; dropping it cancels its tasks without
/// waiting for them (a task's socket closes as the task is dropped).
pub struct IoRuntime {
    rt: Option<tokio::runtime::Runtime>,
}

/// How long a dropped runtime gives its tasks to finish, at most.
const SHUTDOWN: Duration = Duration::from_millis(100);

impl IoRuntime {
    /// `threads` worker threads named `name`; `avoid_cpu`: the control thread's CPU.
    pub fn new(name: &str, threads: usize, avoid_cpu: Option<usize>) -> io::Result<IoRuntime> {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(threads.max(1))
            .max_blocking_threads(1)
            .thread_name(name)
            .enable_all()
            .on_thread_start(move || {
                if let Some(cpu) = avoid_cpu {
                    let _ = keep_off_cpu(cpu);
                }
            })
            .build()?;
        Ok(IoRuntime { rt: Some(rt) })
    }

    pub fn handle(&self) -> Handle {
        match &self.rt {
            Some(rt) => rt.handle().clone(),
            // `rt` is only taken in `drop`.
            None => unreachable_handle(),
        }
    }

    /// Run a future to completion on the runtime, from a thread outside it (set-up and
    /// tests; never the control loop).
    pub fn block_on<F: std::future::Future>(&self, f: F) -> F::Output {
        self.handle().block_on(f)
    }
}

#[cold]
fn unreachable_handle() -> Handle {
    // Never reached: `rt` is Some for the whole life of the value.
    Handle::current()
}

impl Drop for IoRuntime {
    fn drop(&mut self) {
        if let Some(rt) = self.rt.take() {
            rt.shutdown_timeout(SHUTDOWN);
        }
    }
}

/// Allow the calling thread every CPU but `cpu`, where there is another one.
pub fn keep_off_cpu(cpu: usize) -> io::Result<()> {
    let n = std::thread::available_parallelism().map_or(1, |n| n.get());
    if n < 2 || cpu >= libc::CPU_SETSIZE as usize {
        return Ok(());
    }
    // SAFETY: a zeroed cpu_set_t is empty; CPU_SET/CPU_CLR write inside it for indices
    // below CPU_SETSIZE, which both loops respect.
    let rc = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        for c in 0..n.min(libc::CPU_SETSIZE as usize) {
            libc::CPU_SET(c, &mut set);
        }
        libc::CPU_CLR(cpu, &mut set);
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_runtime_runs_a_task_and_drops_without_waiting_for_a_stuck_one() {
        let rt = IoRuntime::new("saac-io-test", 1, Some(0)).unwrap();
        assert_eq!(rt.block_on(async { 2 + 2 }), 4);
        rt.handle().spawn(async {
            tokio::time::sleep(Duration::from_secs(3600)).await;
        });
        let t0 = std::time::Instant::now();
        drop(rt);
        assert!(t0.elapsed() < Duration::from_secs(5));
    }
}
