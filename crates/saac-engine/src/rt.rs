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

/// The warnings `apply` gives, one per refused setting.
pub const FIFO_REFUSED: &str = "SCHED_FIFO refused by the OS (needs CAP_SYS_NICE or an rtprio limit)";
pub const LOCK_REFUSED: &str = "mlockall refused by the OS (needs CAP_IPC_LOCK or a memlock limit)";
pub const CPU_REFUSED: &str = "CPU pinning refused by the OS (no such CPU, or not allowed)";

/// Apply to the calling thread; returns what was refused.
pub fn apply(s: &RtSettings) -> Vec<&'static str> {
    let mut refused = Vec::new();
    if let Some(prio) = s.fifo_priority {
        if crate::io::runtime::set_fifo(prio).is_err() {
            refused.push(FIFO_REFUSED);
        }
    }
    if s.lock_memory {
        // SAFETY: plain syscall with valid flags.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        if rc != 0 {
            refused.push(LOCK_REFUSED);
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
            refused.push(CPU_REFUSED);
        }
    }
    refused
}

/// Whether a run warning is a refused real-time setting (one of `apply`'s).
pub fn is_refusal(w: &str) -> bool {
    w.contains("refused by the OS")
}

/// The fix for one of `apply`'s refusals, in full.
pub fn fix(w: &str) -> &'static str {
    if w.starts_with("SCHED_FIFO") {
        "allow real-time priority: `@realtime - rtprio 99` in /etc/security/limits.conf \
         (and the user in group realtime), or `sudo setcap cap_sys_nice+ep $(command -v saac)`"
    } else if w.starts_with("mlockall") {
        "allow locked memory: `@realtime - memlock unlimited` in /etc/security/limits.conf, \
         or `sudo setcap cap_ipc_lock+ep $(command -v saac)`"
    } else if w.starts_with("CPU pinning") {
        "set [realtime] cpu to a CPU this process may use (see `nproc` and `taskset -p $$`)"
    } else {
        "see the profile's [realtime] table"
    }
}

/// Two lines for the console's status bar, each within 80 columns: what was refused,
/// and one fix for all of it.
pub fn status_lines(refused: &[&str]) -> [String; 2] {
    let fifo = refused.iter().any(|w| w.starts_with("SCHED_FIFO"));
    let lock = refused.iter().any(|w| w.starts_with("mlockall"));
    let cpu = refused.iter().any(|w| w.starts_with("CPU pinning"));
    let what: Vec<&str> = [(fifo, "SCHED_FIFO"), (lock, "mlockall"), (cpu, "CPU pinning")]
        .iter()
        .filter_map(|(on, name)| on.then_some(*name))
        .collect();
    let mut fixes = Vec::new();
    match (fifo, lock) {
        (true, true) => {
            fixes.push("setcap cap_sys_nice,cap_ipc_lock+ep saac, or rtprio/memlock in limits.conf")
        }
        (true, false) => fixes.push("setcap cap_sys_nice+ep saac, or an rtprio 99 limit in limits.conf"),
        (false, true) => fixes.push("setcap cap_ipc_lock+ep saac, or memlock unlimited in limits.conf"),
        (false, false) => {}
    }
    if cpu {
        fixes.push("set [realtime] cpu to one of `taskset -p $$`");
    }
    [
        format!(
            "real-time refused: {}; the loop runs with more jitter",
            what.join(", ")
        ),
        format!("fix: {}", fixes.join("; ")),
    ]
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

    #[test]
    fn the_status_lines_name_what_and_one_fix_for_all() {
        let both = status_lines(&[FIFO_REFUSED, LOCK_REFUSED]);
        assert_eq!(
            both,
            [
                "real-time refused: SCHED_FIFO, mlockall; the loop runs with more jitter",
                "fix: setcap cap_sys_nice,cap_ipc_lock+ep saac, or rtprio/memlock in limits.conf",
            ]
        );
        // Each fits an 80-column terminal beside its leading space.
        for set in [
            &[FIFO_REFUSED][..],
            &[LOCK_REFUSED],
            &[CPU_REFUSED],
            &[FIFO_REFUSED, LOCK_REFUSED],
        ] {
            for line in status_lines(set) {
                assert!(line.chars().count() <= 79, "{line}");
            }
        }
        assert!(status_lines(&[CPU_REFUSED])[1].contains("taskset"));
        assert!(is_refusal(FIFO_REFUSED) && is_refusal(LOCK_REFUSED) && !is_refusal("missed-deadline burst"));
    }
}
