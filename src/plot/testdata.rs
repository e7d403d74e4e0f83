//! Synthetic results for the chart tests, and SVG probes.

use plotters::prelude::SVGBackend;

use super::{PlotError, PlotFrame};
use crate::robustness::{Robustness, RobustnessCurve, RobustnessPoint, Uncertain};
use crate::solution::{Certificate, FrictionIgnored, IgnoredSeries, Region, RegionBoundary, Sampled, Solution, Sweep, SweepPoint, TimeSeries};

pub(super) fn synthetic_solution(shift: f64) -> (Solution, TimeSeries, IgnoredSeries) {
    let tf = 5.2298 + shift;
    let solution = Solution {
        displacement: 1.0,
        final_time: tf,
        control_switches: vec![1.8164, 3.1498, 4.4047],
        velocity_zeros: vec![2.1177, 3.5918],
        stuck_intervals: vec![[2.5, 2.9]],
        region: Region::I,
        residual: 1e-12,
        certificate: Certificate { switching_function_ok: true, max_abs_hamiltonian: 3e-13, ..Default::default() },
        frictionless: FrictionIgnored { final_time: 4.0, position_error: 0.21, residual_vibration: 0.08, ..Default::default() },
        ..Default::default()
    };
    let n = 200;
    let time: Vec<f64> = (0..n).map(|k| tf * k as f64 / (n - 1) as f64).collect();
    let input: Vec<f64> = time.iter().map(|t| if (t * 1.3 + shift).sin() > 0.0 { 1.0 } else { -1.0 }).collect();
    let net: Vec<f64> = input.iter().map(|u| u - 0.4).collect();
    let series = TimeSeries {
        switching_function: time.iter().map(|t| (t * 1.2).cos()).collect(),
        hamiltonian: time.iter().map(|t| 1e-13 * (t * 7.0).sin()).collect(),
        positions: vec![time.iter().map(|t| t / tf).collect(), time.iter().map(|t| (t / tf).powi(2)).collect()],
        velocities: vec![time.iter().map(|t| (t * 2.0).sin() + shift).collect(), time.iter().map(|t| t.cos()).collect()],
        time: time.clone(),
        input,
        net_input: net,
    };
    let it: Vec<f64> = (0..n).map(|k| 8.0 * k as f64 / (n - 1) as f64).collect();
    let ignored = IgnoredSeries {
        input: it.iter().map(|t| if *t < 4.0 { (t * 2.0).sin().signum() } else { 0.0 }).collect(),
        positions: vec![it.iter().map(|t| (t / 4.0).min(1.0) * 0.8).collect(), it.iter().map(|t| (t / 4.0).min(1.0) + 0.1 * t.sin()).collect()],
        velocities: vec![vec![0.0; n], vec![0.0; n]],
        time: it,
        final_time: 4.0,
    };
    (solution, series, ignored)
}

pub(super) fn synthetic_sweep() -> Sweep {
    let points = (1..=30)
        .map(|k| {
            let d = 0.5 * k as f64;
            let region = match d {
                d if d < 3.4 => Region::I,
                d if d < 6.0 => Region::II,
                d if d < 9.0 => Region::III,
                _ => Region::IV,
            };
            let tf = 2.0 * d.sqrt() + 3.0;
            let (velocity_zeros, stuck_intervals) = match region {
                Region::I => (vec![0.4 * tf, 0.7 * tf], vec![]),
                Region::II => (vec![0.45 * tf], vec![[0.6 * tf, 0.66 * tf]]),
                Region::III => (vec![], vec![[0.6 * tf, 0.64 * tf]]),
                Region::IV => (vec![], vec![]),
            };
            SweepPoint {
                displacement: d,
                final_time: tf,
                region,
                control_switches: vec![0.35 * tf, 0.6 * tf, 0.85 * tf],
                velocity_zeros,
                stuck_intervals,
            }
        })
        .collect();
    Sweep {
        points,
        boundaries: vec![
            RegionBoundary { displacement: 3.4, from: Region::I, to: Region::II },
            RegionBoundary { displacement: 6.1, from: Region::II, to: Region::III },
        ],
        failures: vec![14.2],
    }
}

/// Draws into an SVG string of 640 x 320 pixels.
pub(super) fn svg(draw: impl FnOnce(SVGBackend) -> Result<PlotFrame, PlotError>) -> (String, PlotFrame) {
    let mut out = String::new();
    let frame = draw(SVGBackend::with_string(&mut out, (640, 320))).expect("draws");
    (out, frame)
}

/// The contents of the SVG's `<text>` elements, trimmed.
pub(super) fn texts(svg: &str) -> Vec<String> {
    svg.split("<text").skip(1).filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string())).collect()
}

/// Asserts that every label is the whole text of some `<text>` element, or part of one.
pub(super) fn has_labels(svg: &str, labels: &[&str]) {
    assert!(svg.starts_with("<svg"), "not an SVG");
    let texts = texts(svg);
    for l in labels {
        let escaped = l.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        assert!(texts.iter().any(|t| t.contains(&escaped)), "missing label {l:?} in {texts:?}");
    }
}


/// [`synthetic_solution`] as the result of a solve.
pub(super) fn synthetic_sampled(shift: f64) -> Sampled {
    let (solution, series, ignored) = synthetic_solution(shift);
    Sampled { solution, series, ignored }
}

/// Robustness curves on 11 ratios from 0.5 to 1.5 growing linearly away from the model:
/// stiffness vibration `0.8 |r - 1|`, error `0.5 |r - 1|`; friction `0.1 |r - 1|`, `0.9 |r - 1|`.
pub(super) fn synthetic_robustness() -> Robustness {
    let curve = |parameter, v: f64, e: f64| RobustnessCurve {
        parameter,
        points: (0..11)
            .map(|i| {
                let ratio = 0.5 + 0.1 * i as f64;
                RobustnessPoint { ratio, residual_vibration: v * (ratio - 1.0).abs(), position_error: e * (ratio - 1.0).abs() }
            })
            .collect(),
    };
    Robustness {
        displacement: 1.0,
        final_time: 5.2298,
        stiffness: curve(Uncertain::Stiffness, 0.8, 0.5),
        friction: curve(Uncertain::Friction, 0.1, 0.9),
        plain: None,
    }
}

/// [`synthetic_robustness`] of a robust profile, with a plain profile's curves beside it.
pub(super) fn synthetic_robust_robustness() -> Robustness {
    let mut r = synthetic_robustness();
    let plain = synthetic_robustness();
    r.final_time = 7.1;
    r.stiffness.points.iter_mut().for_each(|p| p.residual_vibration *= (p.ratio - 1.0).abs());
    r.plain = Some(crate::robustness::PlainCurves { final_time: 5.2298, stiffness: plain.stiffness, friction: plain.friction });
    r
}
