//! The `frictopt` command line: output, exit status and error lines.

#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

fn frictopt(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_frictopt")).args(args).output().expect("runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn solve_json_has_the_documented_keys() {
    let (code, out, _) = frictopt(&["solve", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in ["final_time", "control_switches", "velocity_zeros", "stuck_intervals", "region", "net_input", "residual", "certificate", "frictionless"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!((v["final_time"].as_f64().unwrap() - 5.2298).abs() < 5e-5);
    assert_eq!(v["region"], "I");
    assert!(v["certificate"]["switching_function_ok"].as_bool().unwrap());
    for key in ["final_time", "control_switches", "position_error", "residual_vibration"] {
        assert!(v["frictionless"].get(key).is_some(), "missing frictionless.{key}");
    }
    assert_eq!(v["net_input"]["amplitudes"].as_array().unwrap().len(), 7);
}

#[test]
fn summary_writes_g_of_s() {
    let (code, out, _) = frictopt(&["solve", "--masses", "1,2", "--stiffness", "1", "--friction", "0.4", "--u-max", "1", "--displacement", "1"]);
    assert_eq!(code, 0);
    assert!(out.contains("G(s) = 0.6 - 2e^{-1.8164s}"), "{out}");
    assert!(out.contains("region            I"));
}

#[test]
fn bad_input_exits_2_with_one_line_naming_the_parameter() {
    for (args, name) in [
        (vec!["solve", "--friction", "1.2"], "friction"),
        (vec!["solve", "--masses", "1,-2"], "masses"),
        (vec!["solve", "--stiffness", "1,1"], "stiffness"),
        (vec!["solve", "--damping", "-0.1"], "damping"),
        (vec!["solve", "--displacement", "-1"], "displacement"),
        (vec!["solve", "--u-max", "0"], "u_max"),
        (vec!["solve", "--actuated", "3"], "actuated"),
        (vec!["solve", "--static-friction", "0.3"], "static_friction"),
        (vec!["sweep", "--from", "5", "--to", "1"], "to"),
    ] {
        let (code, _, err) = frictopt(&args);
        assert_eq!(code, 2, "{args:?}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(name), "{args:?}: {err}");
    }
    let (code, _, _) = frictopt(&["solve", "--displacement", "abc"]);
    assert_eq!(code, 2);
}

#[test]
fn where_no_robust_profile_is_found_the_error_says_so_and_how_to_get_the_plain_one() {
    // A light pushed mass on a stiff spring with friction at 3/4 of the input, where no robust
    // profile converges, the random starts of the last resort included. (Until session 25 this
    // was a point of the robust coverage sample with static friction; the random starts find
    // one there now: `robust::tests::where_no_structured_start_converges_random_starts_reach_a_robust_profile`.)
    let args = ["solve", "--robust", "stiffness", "--masses", "0.1,3", "--stiffness", "4.5", "--u-max", "2", "--friction", "1.5", "--displacement", "1"];
    let (code, out, err) = frictopt(&args);
    assert_eq!(code, 1, "{out}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("no profile robust to the stiffness was found") && err.contains("without --robust"), "{err}");
    // and the plain one exists
    let plain: Vec<&str> = args.iter().copied().filter(|a| *a != "--robust" && *a != "stiffness").collect();
    let (code, out, _) = frictopt(&plain);
    assert_eq!(code, 0, "{out}");
}

#[test]
fn sweep_csv_has_a_header_and_one_row_per_displacement() {
    let (code, out, _) = frictopt(&["sweep", "--from", "1", "--to", "13", "--steps", "7", "--csv"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 8);
    assert!(lines[0].starts_with("displacement,final_time,region,switch_1"));
    assert!(lines[1].starts_with("1,5.2297"));
    // Every row has the header's number of columns, whatever its structure (d = 5 and 7 are
    // region II with a stuck interval, d = 1 region I without).
    let columns = lines[0].split(',').count();
    assert!(lines[0].contains("stuck_start_1"), "{}", lines[0]);
    for line in &lines[1..] {
        assert_eq!(line.split(',').count(), columns, "{line}");
    }
}

#[test]
fn sensitivity_csv_has_one_row_per_ratio_and_nothing_left_at_the_model() {
    let (code, out, _) = frictopt(&["sensitivity", "--points", "5", "--csv"]);
    assert_eq!(code, 0);
    let rows: Vec<Vec<f64>> = out.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(out.lines().next().unwrap(), "ratio,stiffness_residual_vibration,stiffness_position_error,friction_residual_vibration,friction_position_error");
    assert_eq!(rows.len(), 5);
    assert_eq!(rows[2][0], 1.0);
    assert!(rows[2][1..].iter().all(|v| *v < 1e-8), "{:?}", rows[2]);
    assert!(rows[0][1] > 0.1 && rows[4][1] > 0.1, "a 50% stiffness error leaves vibration: {rows:?}");
    let (code, _, err) = frictopt(&["sensitivity", "--from", "2", "--to", "1"]);
    assert_eq!(code, 2);
    assert!(err.contains("`ratios`"), "{err}");
}

#[test]
fn solve_csv_prints_the_time_series() {
    let (code, out, _) = frictopt(&["solve", "--csv", "--samples", "50"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "t,u,u_net,switching_function,hamiltonian,x_1,x_2,v_1,v_2");
    // 50 uniform samples plus both sides of the 3 switches and 2 velocity zeros of eq. (35).
    assert!(lines.len() > 51, "{} lines", lines.len());
    assert!(lines[1..].iter().all(|l| l.split(',').count() == 9));
    let last: Vec<f64> = lines.last().unwrap().split(',').map(|c| c.parse().unwrap()).collect();
    assert!((last[0] - 5.2298).abs() < 5e-5, "t_f of eq. (35): {}", last[0]);
    assert!((last[5] - 1.0).abs() < 1e-6 && (last[6] - 1.0).abs() < 1e-6, "both masses at d = 1: {last:?}");
    let (code, _, err) = frictopt(&["solve", "--csv", "--samples", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("samples"), "{err}");
}

#[test]
fn batch_answers_every_row_in_order_and_names_bad_lines() {
    let dir = std::env::temp_dir().join(format!("frictopt-batch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("designs.csv");
    let output = dir.join("results.csv");
    // Line 3 has friction above U; line 5 leaves every column empty (the benchmark at d = 1).
    std::fs::write(&input, "masses,stiffness,friction,displacement\n\"1,2\",1,0.4,1\n\"1,2\",1,1.5,1\n\"1,1,1\",1,0.4,2\n,,,\n").unwrap();
    let (code, _, err) = frictopt(&["batch", "--input", input.to_str().unwrap(), "--output", output.to_str().unwrap(), "--threads", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("line 3: invalid parameter `friction`"), "{err}");
    let csv = std::fs::read_to_string(&output).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(lines[1].starts_with("2,") && lines[3].starts_with("4,") && lines[4].starts_with("5,"), "{csv}");
    // eq. (35) on lines 2 and 5; the three-mass chain as `frictopt solve --masses 1,1,1 --displacement 2`.
    for (row, tf) in [(1, 5.2298), (4, 5.2298), (3, 7.5313)] {
        let t: f64 = lines[row].split(',').nth(1).unwrap().parse().unwrap();
        assert!((t - tf).abs() < 5e-5, "line {}: t_f {t}, expected {tf}", row + 1);
    }
    assert!(lines[2].starts_with("3,,") && lines[2].contains("friction"), "{}", lines[2]);
    let (code, _, err) = frictopt(&["batch", "--input", dir.join("missing.csv").to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    std::fs::write(&input, "displacment\n1\n").unwrap();
    let (code, _, err) = frictopt(&["batch", "--input", input.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown column \"displacment\""), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn static_friction_changes_the_structure_at_d_4_2() {
    // The benchmark at d = 4.2 is region II with f_s = f_c (Figure 10: II from 3.40 to 11.35);
    // with f_s = 1.5 f_c = 0.6 the first stop sticks instead of reversing: region III.
    let (code, plain, _) = frictopt(&["solve", "--displacement", "4.2", "--json"]);
    assert_eq!(code, 0);
    let (code, held, _) = frictopt(&["solve", "--displacement", "4.2", "--static-friction", "0.6", "--json"]);
    assert_eq!(code, 0);
    let (plain, held): (serde_json::Value, serde_json::Value) = (serde_json::from_str(&plain).unwrap(), serde_json::from_str(&held).unwrap());
    assert_eq!((plain["region"].as_str(), held["region"].as_str()), (Some("II"), Some("III")));
    assert!(held["certificate"]["certified"].as_bool().unwrap(), "{}", held["certificate"]);
    assert!(held["final_time"].as_f64().unwrap() > plain["final_time"].as_f64().unwrap(), "more friction to overcome: slower");
}
