//! What the benchmarks report beside wall-clock time: this process's CPU time and the share
//! of the machine's time its host took away (steal).
//!
//! On a shared virtual machine the host may run other guests on this one's cores: the
//! wall-clock time of the same work then grows by a third or more within minutes (measured
//! on the 2-core VM these numbers come from: the holonomy method at 1M quads took 0.36 s
//! in one bench and 0.50 s in the next, with 25 % of the VM's time stolen, its CPU time
//! 0.67 s a run in both). Linux counts that time as `steal` in `/proc/stat` and, with
//! paravirtual time accounting, leaves it out of the process's CPU time. (The host's load
//! can also slow the work without taking the time: the CPU time then grows too.)

/// A reading of both clocks.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    /// This process's CPU time, all threads, in seconds (NaN where unknown).
    cpu: f64,
    /// The machine's time in clock ticks, all CPUs: every kind, and steal; None where
    /// `/proc/stat` cannot be read.
    ticks: Option<(u64, u64)>,
}

/// What happened between two samples.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Usage {
    /// This process's CPU time, seconds (NaN where unknown).
    pub cpu: f64,
    /// The share of the machine's time the host took, 0–1 (NaN where unknown).
    pub steal: f64,
}

/// Both clocks now.
pub(crate) fn sample() -> Sample {
    Sample {
        cpu: process_cpu_seconds(),
        ticks: machine_ticks(),
    }
}

impl Sample {
    /// The usage from this sample to a later one.
    pub(crate) fn until(&self, later: &Sample) -> Usage {
        let steal = match (self.ticks, later.ticks) {
            (Some((t0, s0)), Some((t1, s1))) if t1 > t0 => {
                s1.saturating_sub(s0) as f64 / (t1 - t0) as f64
            }
            _ => f64::NAN,
        };
        Usage {
            cpu: later.cpu - self.cpu,
            steal,
        }
    }
}

#[cfg(target_os = "linux")]
fn process_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec for the call to fill in.
    if unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) } != 0 {
        return f64::NAN;
    }
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

#[cfg(not(target_os = "linux"))]
fn process_cpu_seconds() -> f64 {
    f64::NAN
}

/// The first line of `/proc/stat` (`cpu  user nice system idle iowait irq softirq steal
/// …`): the sum of its fields and its steal.
fn machine_ticks() -> Option<(u64, u64)> {
    let text = std::fs::read_to_string("/proc/stat").ok()?;
    parse_cpu_line(text.lines().next()?)
}

fn parse_cpu_line(line: &str) -> Option<(u64, u64)> {
    let mut fields = line.split_whitespace();
    if fields.next()? != "cpu" {
        return None;
    }
    let values: Vec<u64> = fields.map(|f| f.parse().ok()).collect::<Option<_>>()?;
    // guest and guest_nice (fields 9 and 10) are already counted in user and nice.
    let total = values.iter().take(8).sum();
    Some((total, *values.get(7)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_total_and_the_steal() {
        let line = "cpu  3510837 0 286318 1801566 9207 0 2296 55302 12 0";
        assert_eq!(
            parse_cpu_line(line),
            Some((3510837 + 286318 + 1801566 + 9207 + 2296 + 55302, 55302))
        );
        // Kernels before 2.6.11 had no steal field; anything else is not the line.
        assert_eq!(parse_cpu_line("cpu  1 2 3 4 5 6 7"), None);
        assert_eq!(parse_cpu_line("cpu0 1 2 3 4 5 6 7 8"), None);
        assert_eq!(parse_cpu_line("cpu  1 x 3 4 5 6 7 8"), None);
    }

    #[test]
    fn steal_is_a_share_of_the_time_between_samples() {
        let a = Sample {
            cpu: 1.0,
            ticks: Some((1000, 10)),
        };
        let b = Sample {
            cpu: 1.5,
            ticks: Some((1200, 60)),
        };
        let u = a.until(&b);
        assert_eq!((u.cpu, u.steal), (0.5, 0.25));
        let unknown = Sample {
            cpu: 2.0,
            ticks: None,
        };
        assert!(a.until(&unknown).steal.is_nan());
        // This process's own clock moves forward with its work.
        let before = sample();
        let mut x = 0u64;
        for i in 0..20_000_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        std::hint::black_box(x);
        let used = before.until(&sample()).cpu;
        #[cfg(target_os = "linux")]
        assert!(used > 0.0, "{used}");
        #[cfg(not(target_os = "linux"))]
        assert!(used.is_nan(), "{used}");
    }
}
