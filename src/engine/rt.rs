//! Optional real-time settings for the control thread. Each one the OS refuses becomes
//! a warning, never an error: the loop runs either way, only with more jitter.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RtSettings {
    /// SCHED_FIFO priority (1–99); omitted keeps the normal scheduler.
    #[serde(default)]
    pub fifo_priority: Option<i32>,
    /// Lock all pages in memory (mlockall), so that no page fault stalls a period.
    #[serde(default)]
    pub lock_memory: bool,
    /// Pin the control thread to this CPU.
    #[serde(default)]
    pub cpu: Option<usize>,
}

/// Apply to the calling thread; returns what was refused.
pub fn apply(s: &RtSettings) -> Vec<&'static str> {
    let mut refused = Vec::new();
    if let Some(prio) = s.fifo_priority {
        let param = libc::sched_param { sched_priority: prio };
        // SAFETY: plain syscall on the calling thread with a valid sched_param.
        let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
        if rc != 0 {
            refused.push("SCHED_FIFO refused by the OS (needs CAP_SYS_NICE or an rtprio limit)");
        }
    }
    if s.lock_memory {
        // SAFETY: plain syscall with valid flags.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        if rc != 0 {
            refused.push("mlockall refused by the OS (needs CAP_IPC_LOCK or a memlock limit)");
        }
    }
    if let Some(cpu) = s.cpu {
        // SAFETY: a zeroed cpu_set_t is empty; CPU_SET writes inside it for cpu < CPU_SETSIZE.
        let rc = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            if cpu < libc::CPU_SETSIZE as usize {
                libc::CPU_SET(cpu, &mut set);
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
            } else {
                -1
            }
        };
        if rc != 0 {
            refused.push("CPU pinning refused by the OS (no such CPU, or not allowed)");
        }
    }
    refused
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_asked_nothing_refused() {
        assert!(apply(&RtSettings::default()).is_empty());
    }

    #[test]
    fn an_impossible_cpu_is_a_warning_not_an_error() {
        let w = std::thread::spawn(|| {
            apply(&RtSettings {
                cpu: Some(100_000),
                ..RtSettings::default()
            })
        })
        .join()
        .unwrap();
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("CPU pinning"));
    }
}
