//! `testbench bench`: its figures are consistent with the times it measured, and its CPU
//! times are physically possible.

mod common;
use common::testbench;

#[test]
fn bench_figures_follow_from_the_measured_times() {
    let (code, out, err) = testbench(&[
        "bench",
        "tests/scenarios/quick.ron",
        "--cases",
        "4",
        "--threads",
        "2",
        "--reps",
        "3",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).expect("JSON report");
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    assert_eq!(r["cases"], 4);
    // quick.ron: 1 s at dt = 0.25 ms
    assert_eq!(r["steps_per_case"], 4000);
    let timings = r["timings"].as_array().unwrap();
    assert_eq!(timings.len(), 2);
    let steps = 4.0 * 4000.0;
    // (serde_json reads floats to within an ulp, not always to the nearest)
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    for (t, threads) in timings.iter().zip([1.0, 2.0]) {
        assert_eq!(f(&t["threads"]), threads);
        let mut wall: Vec<f64> = t["wall_s"].as_array().unwrap().iter().map(f).collect();
        wall.sort_by(f64::total_cmp);
        assert_eq!(wall.len(), 3);
        let median = f(&t["median_s"]);
        assert_eq!(median, wall[1]);
        assert!(close(f(&t["us_per_step"]), median * threads / steps * 1e6));
        assert!(close(
            f(&t["steps_per_s_per_thread"]),
            steps / (median * threads)
        ));
        assert!(close(f(&t["cases_per_s"]), 4.0 / median));
        // CPU time: the cases keep a thread busy, and no process gets more than its
        // threads' worth of CPU per second of wall time
        let cpu: Vec<f64> = t["cpu_s"].as_array().unwrap().iter().map(f).collect();
        assert_eq!(cpu.len(), 3);
        for (c, w) in cpu
            .iter()
            .zip(t["wall_s"].as_array().unwrap().iter().map(f))
        {
            assert!(*c > 0.2 * w, "CPU {c} s for {w} s of wall time");
            assert!(
                *c <= threads * w * 1.02 + 0.01,
                "CPU {c} s in {w} s on {threads} threads"
            );
        }
    }
    let (t1, t2) = (&timings[0], &timings[1]);
    assert!(close(
        f(&r["speedup"]),
        f(&t1["median_s"]) / f(&t2["median_s"])
    ));
    assert!(close(
        f(&r["cpu_ratio"]),
        f(&t2["median_cpu_s"]) / f(&t1["median_cpu_s"])
    ));
    assert!(f(&r["peak_rss_bytes"]) > 1e6);
}
