//! Throughput of `frictopt batch` on random designs over the page's slider box (ignored: run
//! with `cargo test --release --test batch -- --ignored --nocapture`). Prints rows per second
//! on one thread and on all cores, and the speed-up; the soak checks that 100,000 designs are
//! all answered without a panic.

#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::process::Command;
use std::time::Instant;

use common::slider_box::{Point, Rng};

fn designs(n: usize, seed: u64) -> String {
    let mut rng = Rng(seed);
    let mut out = String::from("masses,stiffness,u_max,friction,displacement\n");
    for _ in 0..n {
        let p = Point::random(&mut rng);
        out.push_str(&format!("\"{},{}\",{},{},{},{}\n", p.m1, p.m2, p.k, p.u, p.fc, p.d));
    }
    out
}

/// Runs the CLI on `n` designs with `threads`; returns (seconds, result rows).
fn run(n: usize, threads: Option<usize>) -> (f64, usize) {
    let dir = std::env::temp_dir().join(format!("frictopt-batch-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("designs.csv");
    std::fs::write(&input, designs(n, 2026)).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_frictopt"));
    cmd.args(["batch", "--input", input.to_str().unwrap()]);
    if let Some(t) = threads {
        cmd.args(["--threads", &t.to_string()]);
    }
    let t0 = Instant::now();
    let out = cmd.output().expect("runs");
    let secs = t0.elapsed().as_secs_f64();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = String::from_utf8_lossy(&out.stdout).lines().count() - 1;
    let _ = std::fs::remove_dir_all(&dir);
    (secs, rows)
}

#[test]
#[ignore = "benchmark: cargo test --release --test batch -- --ignored --nocapture"]
fn batch_throughput_on_ten_thousand_designs() {
    let n = 10_000;
    let (one, rows1) = run(n, Some(1));
    let (all, rows) = run(n, None);
    assert_eq!((rows1, rows), (n, n), "every design gets a row");
    println!("{n} designs: {:.0} rows/s on one thread, {:.0} rows/s on all cores ({} cores): speed-up {:.2}", n as f64 / one, n as f64 / all, std::thread::available_parallelism().map_or(1, |c| c.get()), one / all);
}

#[test]
#[ignore = "soak: cargo test --release --test batch -- --ignored --nocapture"]
fn batch_soak_of_a_hundred_thousand_designs() {
    let n = 100_000;
    let (secs, rows) = run(n, None);
    assert_eq!(rows, n, "every design gets a row");
    println!("{n} designs answered in {secs:.0} s ({:.0} rows/s), no panic", n as f64 / secs);
}
