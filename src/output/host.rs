//! The machine a run or benchmark ran on, named once per results table so that its times
//! can be read.

use serde::{Deserialize, Serialize};

/// The hardware and system of a run: summary.json's `host`, bench.json's rows' `host`, or
/// a results folder's `host.json` (the same shape).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct HostSummary {
    /// The CPU's "model name" in /proc/cpuinfo, or "unknown" where there is none.
    pub cpu_model: String,
    /// The logical CPU threads the CPU backend's thread pool runs on.
    pub cpu_threads: usize,
    /// As Rust names it (`x86_64`, `aarch64`).
    pub arch: String,
    /// As Rust names it (`linux`, `macos`, `windows`).
    pub os: String,
}

impl HostSummary {
    pub fn this_machine() -> HostSummary {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        HostSummary {
            cpu_model: cpu_model(&cpuinfo).unwrap_or("unknown").to_string(),
            cpu_threads: rayon::current_num_threads(),
            arch: std::env::consts::ARCH.to_string(),
            os: std::env::consts::OS.to_string(),
        }
    }

    /// A summary's default value (no machine recorded) has no CPU model.
    pub fn is_recorded(&self) -> bool {
        !self.cpu_model.is_empty()
    }

    /// One line: `Intel(R) Xeon(R) Processor, 2 CPU threads, x86_64, linux`.
    pub fn describe(&self) -> String {
        let plural = if self.cpu_threads == 1 { "" } else { "s" };
        format!(
            "{}, {} CPU thread{plural}, {}, {}",
            self.cpu_model, self.cpu_threads, self.arch, self.os
        )
    }
}

/// The first "model name" of a /proc/cpuinfo text.
fn cpu_model(cpuinfo: &str) -> Option<&str> {
    cpuinfo.lines().find_map(|l| {
        let (key, value) = l.split_once(':')?;
        (key.trim() == "model name" && !value.trim().is_empty()).then(|| value.trim())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_model_is_the_first_model_name_line() {
        let text = "processor\t: 0\nvendor_id\t: GenuineIntel\nmodel name\t: Intel(R) Xeon(R) Processor\n\nprocessor\t: 1\nmodel name\t: Other\n";
        assert_eq!(cpu_model(text), Some("Intel(R) Xeon(R) Processor"));
        assert_eq!(cpu_model("processor\t: 0\nmodel name\t:\n"), None);
        assert_eq!(cpu_model(""), None);
    }

    #[test]
    fn this_machine_names_a_model_threads_and_a_system() {
        let h = HostSummary::this_machine();
        assert!(h.is_recorded());
        assert!(h.cpu_threads >= 1);
        assert_eq!(h.arch, std::env::consts::ARCH);
        assert!(!HostSummary::default().is_recorded());
    }
}
