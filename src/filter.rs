//! The net (linearising) input of eq. (7), `u_net = u - f_c sign(v_s)`, as a time-delay filter
//! (eq. (9)): a unit step through `G(s) = sum_j a_j e^{-s T_j}` produces it. While the actuated
//! mass is stuck the net input is the spring-cancelling input of eq. (48), `-m_s (A x)_{p+s}`
//! (the friction then balances the input), so that segment is state-dependent and the
//! amplitudes at its ends are the jumps there.

use crate::simulation::{Mode, Plant, Trajectory};
use crate::solution::{NetInput, NetSegment, NetSegmentKind};

/// Net input of a simulated trajectory; segments shorter than `tol` are dropped.
pub fn net_input(plant: &Plant, traj: &Trajectory, tol: f64) -> NetInput {
    let sys = plant.system();
    let fc = sys.friction();
    let mut segments: Vec<NetSegment> = Vec::new();
    // (value at start, value at end) of each kept segment, for the jumps.
    let mut ends: Vec<(f64, f64)> = Vec::new();
    for seg in traj.segments.iter().filter(|s| s.end - s.start > tol) {
        let (kind, v0, v1) = match seg.mode {
            Mode::Sliding(sigma) => {
                let v = seg.u - fc * sigma;
                (NetSegmentKind::Constant { value: v }, v, v)
            }
            Mode::Stuck => {
                let x1 = crate::simulation::state_at(plant, traj, seg.end);
                (NetSegmentKind::SpringCancelling, -sys.coupling_force(&seg.x0), -sys.coupling_force(&x1))
            }
        };
        match (segments.last_mut(), kind) {
            (Some(last), NetSegmentKind::Constant { value }) if last.kind == (NetSegmentKind::Constant { value }) => {
                last.end = seg.end;
            }
            (Some(last), NetSegmentKind::SpringCancelling) if last.kind == NetSegmentKind::SpringCancelling => {
                last.end = seg.end;
                ends.last_mut().expect("paired with segments").1 = v1;
            }
            _ => {
                segments.push(NetSegment { start: seg.start, end: seg.end, kind });
                ends.push((v0, v1));
            }
        }
    }
    let mut amplitudes = Vec::with_capacity(segments.len() + 1);
    let mut delays = Vec::with_capacity(segments.len() + 1);
    let mut prev = 0.0;
    for (seg, (v0, v1)) in segments.iter().zip(&ends) {
        amplitudes.push(v0 - prev);
        delays.push(seg.start);
        prev = *v1;
    }
    if let Some(last) = segments.last() {
        amplitudes.push(-prev);
        delays.push(last.end);
    }
    NetInput { amplitudes, delays, segments }
}

/// `v` to `decimals` places, trailing zeros dropped (`1.8164`, `2`, `0.8`). Written from the
/// rounded integer `v 10^decimals` (the page writes `G(s)` on every slider step, and Rust's
/// fixed-precision float formatting, falling back to its big-number path for many values,
/// measured 10% of a page solve); beyond that integer's exact range, by that formatting.
fn trim(v: f64, decimals: usize) -> String {
    let scale = 10_u64.pow(decimals as u32);
    let r = (v * scale as f64).round();
    if r.abs() < 9.0e15 {
        let n = r.abs() as u64;
        let (int, frac) = (n / scale, n % scale);
        let mut s = if r < 0.0 && n != 0 { format!("-{int}") } else { int.to_string() };
        if frac != 0 {
            let digits = format!("{frac:0decimals$}");
            s.push('.');
            s.push_str(digits.trim_end_matches('0'));
        }
        return s;
    }
    let s = format!("{:.*}", decimals, v);
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// `G(s)` written like eq. (35): `G(s) = 0.6 - 2e^{-1.8164s} + 0.8e^{-2.1177s} + ...`, with
/// a note on any spring-cancelling (stuck) segment.
pub fn transfer_function(net: &NetInput) -> String {
    let mut out = String::from("G(s) =");
    // A zero amplitude (a boundary where the net input is continuous, such as a breakaway by
    // the springs or a tangential stop) is not written, nor one that rounds to 0.
    let terms = net.amplitudes.iter().zip(&net.delays).filter(|(a, _)| a.abs() > 1e-12 && trim(a.abs(), 4) != "0");
    for (i, (&a, &t)) in terms.enumerate() {
        let mag = trim(a.abs(), 4);
        let sign = if a < 0.0 { "-" } else { "+" };
        let term = if t == 0.0 { mag } else { format!("{mag}e^{{-{}s}}", trim(t, 4)) };
        if i == 0 {
            out.push_str(&format!(" {}{term}", if a < 0.0 { "-" } else { "" }));
        } else {
            out.push_str(&format!(" {sign} {term}"));
        }
    }
    for seg in net.segments.iter().filter(|s| s.kind == NetSegmentKind::SpringCancelling) {
        out.push_str(&format!(
            "; stuck on [{}, {}]: spring-cancelling input (eq. (48)) between those delays",
            trim(seg.start, 4),
            trim(seg.end, 4)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trim_writes_what_fixed_precision_formatting_writes() {
        // The independent reference: Rust's own `{:.4}` with trailing zeros dropped (what
        // `trim` wrote before it went through the integer), on a seeded sample of values
        // from 1e-3 to 1e5 in size, both signs, and on edge cases.
        let reference = |v: f64| {
            let s = format!("{v:.4}");
            let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
            if s == "-0" { "0".to_string() } else { s }
        };
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for i in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = ((x >> 11) as f64 / (1_u64 << 53) as f64 - 0.5) * 10_f64.powi((i % 9) as i32 - 3);
            assert_eq!(trim(v, 4), reference(v), "{v:e}");
        }
        for v in [0.0, -0.0, 0.6, 2.0, 1.8164, 4e-5, -4e-5, 5e-5, -5e-5, 0.99996, -0.99996, 123456.78905, 1e20, -1e20, f64::INFINITY] {
            assert_eq!(trim(v, 4), reference(v), "{v:e}");
        }
    }

    #[test]
    fn writes_g_of_s_like_eq_35() {
        let net = NetInput {
            amplitudes: vec![0.6, -2.0, 0.8, 2.0, -0.8, -2.0, 1.4],
            delays: vec![0.0, 1.8164, 2.1177, 3.1498, 3.5918, 4.4047, 5.2298],
            segments: vec![],
        };
        assert_eq!(
            transfer_function(&net),
            "G(s) = 0.6 - 2e^{-1.8164s} + 0.8e^{-2.1177s} + 2e^{-3.1498s} - 0.8e^{-3.5918s} - 2e^{-4.4047s} + 1.4e^{-5.2298s}"
        );
    }
}
