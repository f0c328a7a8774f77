//! The tokio runtime the network I/O of a run lives on: its own worker threads, kept off
//! the control thread's CPU where the machine has another one, at the normal priority
//! unless a `Placement` says otherwise (a sensor's stream feeds the control law).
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

/// Where a runtime's threads run: off the control thread's CPU, and at a SCHED_FIFO
/// priority or the normal scheduler.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Placement {
    pub avoid_cpu: Option<usize>,
    pub fifo_priority: Option<i32>,
}

impl Placement {
    /// Apply to the calling thread; a refusal leaves it as it was (the run's real-time
    /// warnings already say what the OS allows).
    pub fn apply(self) {
        if let Some(cpu) = self.avoid_cpu {
            let _ = keep_off_cpu(cpu);
        }
        if let Some(prio) = self.fifo_priority {
            let _ = set_fifo(prio);
        }
    }
}

impl IoRuntime {
    /// `threads` worker threads named `name`; `avoid_cpu`: the control thread's CPU.
    pub fn new(name: &str, threads: usize, avoid_cpu: Option<usize>) -> io::Result<IoRuntime> {
        Self::placed(
            name,
            threads,
            Placement {
                avoid_cpu,
                fifo_priority: None,
            },
        )
    }

    /// The same, with its threads placed as `placement` says.
    pub fn placed(name: &str, threads: usize, placement: Placement) -> io::Result<IoRuntime> {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(threads.max(1))
            .max_blocking_threads(1)
            .thread_name(name)
            .enable_all()
            .on_thread_start(move || placement.apply())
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

/// Put the calling thread on SCHED_FIFO at `priority` (1–99).
pub fn set_fifo(priority: i32) -> io::Result<()> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: plain syscall on the calling thread with a valid sched_param.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(io::Error::from_raw_os_error(rc))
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
