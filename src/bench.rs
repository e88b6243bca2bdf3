//! `testbench bench`: whole-run figures for a user's own scenario. The cases run (without
//! writing anything) on one thread and on all threads, a few times each; the medians give
//! simulated steps per second per thread (controller included), cases per second and the
//! parallel speedup. The process's CPU time tells a machine that gave the run fewer cores
//! than threads (the wall-clock speedup falls short, the CPU time does not grow) from
//! work that grows with the threads (the CPU time grows). It counts rayon's idle workers
//! too while they spin before sleeping, so with few cases per thread "cores busy"
//! overstates the work done. Peak memory is the process's high-water mark.

use crate::run::{case_indices, check_step, run_cases, Plan, RunError, RunOptions, Tally};
use serde::Serialize;
use std::time::Instant;

/// The timings of one thread count.
#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    /// Worker threads.
    pub threads: usize,
    /// Wall-clock time of each repetition, s.
    pub wall_s: Vec<f64>,
    /// Their median, s.
    pub median_s: f64,
    /// Process CPU time (all threads, user and system) of each repetition, s; empty where
    /// unknown.
    pub cpu_s: Vec<f64>,
    /// Their median, s (`None` where unknown).
    pub median_cpu_s: Option<f64>,
    /// Physics steps (controller included) per second per thread, from the median.
    pub steps_per_s_per_thread: f64,
    /// Microseconds per physics step per thread, from the median.
    pub us_per_step: f64,
    /// Cases per second, from the median.
    pub cases_per_s: f64,
}

/// What `testbench bench` reports.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Scenario name.
    pub scenario: String,
    /// Cases per run.
    pub cases: usize,
    /// Physics steps per case.
    pub steps_per_case: usize,
    /// Physics steps per control period.
    pub steps_per_control_period: usize,
    /// One timing per thread count (1, then all).
    pub timings: Vec<Timing>,
    /// Median wall time on one thread over the median on all threads.
    pub speedup: f64,
    /// Median CPU time on all threads over the median on one thread: 1 when running in
    /// parallel costs no extra work (`None` where unknown).
    pub cpu_ratio: Option<f64>,
    /// The run's step check ([`check_step`]) after the cases on all threads: its wall time
    /// each repetition and their median, s (empty when the scenario switches it off).
    pub step_check_s: Vec<f64>,
    /// Its median over the median of the cases on all threads.
    pub step_check_ratio: Option<f64>,
    /// Peak resident memory of the process, bytes (`VmHWM`; `None` where unknown).
    pub peak_rss_bytes: Option<u64>,
}

/// The process's peak resident set size, from `/proc/self/status` (Linux).
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU time of the whole process so far (all threads, user and system), s; `None` where
/// unknown.
pub fn process_cpu_s() -> Option<f64> {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes one timespec through the pointer it is given
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
        (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Times `reps` runs of `p`'s cases at each thread count in `threads`.
pub fn bench(p: &Plan, threads: &[usize], reps: usize) -> Result<Report, RunError> {
    let s = &p.loaded.scenario;
    let steps_per_case = (s.task.duration.0 / s.dt()).round() as usize;
    let mut timings = Vec::new();
    let mut step_check_s = Vec::new();
    for &t in threads {
        let options = RunOptions {
            threads: Some(t),
            ..RunOptions::default()
        };
        let indices = case_indices(p, None, None);
        let mut wall = Vec::new();
        let mut cpu = Vec::new();
        for _ in 0..reps.max(1) {
            let cpu_start = process_cpu_s();
            let start = Instant::now();
            let results = run_cases(p, &indices, &options, &[])?;
            wall.push(start.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (cpu_start, process_cpu_s()) {
                cpu.push(b - a);
            }
            if Some(&t) == threads.last() && s.step_check.enabled {
                let mut tally = Tally::with_capacity(results.len());
                results.iter().for_each(|r| tally.add(r));
                let start = Instant::now();
                std::hint::black_box(check_step(p, &tally, &options)?);
                step_check_s.push(start.elapsed().as_secs_f64());
            }
            std::hint::black_box(results);
        }
        let m = median(&wall);
        let steps = (p.cases * steps_per_case) as f64;
        timings.push(Timing {
            threads: t,
            median_s: m,
            steps_per_s_per_thread: steps / (m * t as f64),
            us_per_step: m * t as f64 / steps * 1e6,
            cases_per_s: p.cases as f64 / m,
            wall_s: wall,
            median_cpu_s: (!cpu.is_empty()).then(|| median(&cpu)),
            cpu_s: cpu,
        });
    }
    let speedup = match (timings.first(), timings.last()) {
        (Some(a), Some(b)) => a.median_s / b.median_s,
        _ => 1.0,
    };
    let cpu_ratio = match (timings.first(), timings.last()) {
        (Some(a), Some(b)) => b.median_cpu_s.zip(a.median_cpu_s).map(|(b, a)| b / a),
        _ => None,
    };
    let step_check_ratio = timings
        .last()
        .filter(|_| !step_check_s.is_empty())
        .map(|t| median(&step_check_s) / t.median_s);
    Ok(Report {
        step_check_s,
        step_check_ratio,
        scenario: s.name.clone(),
        cases: p.cases,
        steps_per_case,
        steps_per_control_period: p.rates.period_steps,
        timings,
        speedup,
        cpu_ratio,
        peak_rss_bytes: peak_rss_bytes(),
    })
}

/// The report as a table.
pub fn text(r: &Report) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} cases x {} physics steps (controller every {} steps)",
        r.scenario, r.cases, r.steps_per_case, r.steps_per_control_period
    );
    let _ = writeln!(
        out,
        "{:>7}  {:>10}  {:>18}  {:>10}  {:>9}  {:>10}",
        "threads", "median s", "steps/s per thread", "us/step", "cases/s", "CPU s"
    );
    for t in &r.timings {
        let cpu = t
            .median_cpu_s
            .map_or_else(|| "-".to_string(), |c| format!("{c:.3}"));
        let _ = writeln!(
            out,
            "{:>7}  {:>10.3}  {:>18.0}  {:>10.3}  {:>9.1}  {:>10}",
            t.threads, t.median_s, t.steps_per_s_per_thread, t.us_per_step, t.cases_per_s, cpu
        );
    }
    let _ = writeln!(
        out,
        "speedup 1 -> {} threads: {:.2}x",
        r.timings.last().map_or(1, |t| t.threads),
        r.speedup
    );
    if let (Some(ratio), Some(t)) = (r.cpu_ratio, r.timings.last()) {
        let busy = t.median_cpu_s.unwrap_or(0.0) / t.median_s;
        let _ = writeln!(
            out,
            "CPU time on {} threads / on 1: {ratio:.2} (1 = no extra work in parallel); \
             cores busy: {busy:.2} of {}",
            t.threads, t.threads
        );
        if busy < 0.9 * t.threads as f64 {
            let _ = writeln!(
                out,
                "note: fewer cores busy than threads: other load on the machine, or too \
                 few cases to keep every thread busy; the speedup understates the scaling"
            );
        }
    }
    if let Some(ratio) = r.step_check_ratio {
        let _ = writeln!(
            out,
            "step check after the run on {} threads: median {:.3} s, {:.1}% of the cases' time",
            r.timings.last().map_or(1, |t| t.threads),
            median(&r.step_check_s),
            100.0 * ratio
        );
    }
    if let Some(b) = r.peak_rss_bytes {
        let _ = writeln!(out, "peak resident memory: {:.1} MiB", b as f64 / 1048576.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(wall: [f64; 2], cpu: [f64; 2]) -> Report {
        let timing = |threads: usize, wall: f64, cpu: f64| Timing {
            threads,
            wall_s: vec![wall],
            median_s: wall,
            cpu_s: vec![cpu],
            median_cpu_s: Some(cpu),
            steps_per_s_per_thread: 0.0,
            us_per_step: 0.0,
            cases_per_s: 0.0,
        };
        Report {
            scenario: "s".into(),
            cases: 8,
            steps_per_case: 100,
            steps_per_control_period: 1,
            timings: vec![timing(1, wall[0], cpu[0]), timing(2, wall[1], cpu[1])],
            speedup: wall[0] / wall[1],
            cpu_ratio: Some(cpu[1] / cpu[0]),
            step_check_s: Vec::new(),
            step_check_ratio: None,
            peak_rss_bytes: None,
        }
    }

    #[test]
    fn the_text_says_when_the_run_did_not_get_its_cores() {
        // two threads, each busy all the time: no note
        let full = text(&report([2.0, 1.0], [2.0, 2.0]));
        assert!(
            full.contains("CPU time on 2 threads / on 1: 1.00"),
            "{full}"
        );
        assert!(full.contains("cores busy: 2.00 of 2"), "{full}");
        assert!(!full.contains("note:"), "{full}");
        // the same work took 1.5 s of wall time on two threads: 1.33 cores busy
        let starved = text(&report([2.0, 1.5], [2.0, 2.0]));
        assert!(starved.contains("cores busy: 1.33 of 2"), "{starved}");
        assert!(
            starved.contains("note: fewer cores busy than threads"),
            "{starved}"
        );
    }
}
