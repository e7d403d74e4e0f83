//! CSV export, written once for the command line and the page: a solution's time series
//! ([`TimeSeries::to_csv`]), a sweep over the displacement ([`Sweep::to_csv`]) and the
//! robustness curves of a solution ([`Robustness::to_csv`]).
//!
//! One header row, then one row per sample or displacement, comma-separated, `\n` line ends.
//! Numbers are written so that they read back exactly (Rust's shortest round-trip digits), in
//! exponent notation outside `[1e-4, 1e15)` (`1e308`, not 309 digits); a cell a row does not
//! have (a missing sample, a switch that only other sweep points have) is empty.

use crate::robustness::Robustness;
use crate::solution::{Sweep, TimeSeries};

/// One number as a CSV cell.
fn cell(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `values[k]` as a cell, empty when there is none.
fn cell_at(values: &[f64], k: usize) -> String {
    values.get(k).map(|&v| cell(v)).unwrap_or_default()
}

/// The first `n` entries of `values` as cells, padded with empty cells.
fn padded(values: &[f64], n: usize) -> impl Iterator<Item = String> + '_ {
    (0..n).map(move |i| cell_at(values, i))
}

fn push_row(out: &mut String, row: &[String]) {
    out.push_str(&row.join(","));
    out.push('\n');
}

impl TimeSeries {
    /// The series as CSV: `t, u, u_net, switching_function, hamiltonian, x_1 .. x_p,
    /// v_1 .. v_p`, one row per sample (event instants appear twice, once from each side).
    pub fn to_csv(&self) -> String {
        let mut header: Vec<String> = ["t", "u", "u_net", "switching_function", "hamiltonian"].map(String::from).into();
        header.extend((1..=self.positions.len()).map(|i| format!("x_{i}")));
        header.extend((1..=self.velocities.len()).map(|i| format!("v_{i}")));
        let mut out = String::with_capacity(self.time.len() * 16 * header.len());
        push_row(&mut out, &header);
        for k in 0..self.time.len() {
            let mut row: Vec<String> = [&self.time, &self.input, &self.net_input, &self.switching_function, &self.hamiltonian]
                .iter()
                .map(|col| cell_at(col, k))
                .collect();
            row.extend(self.positions.iter().map(|x| cell_at(x, k)));
            row.extend(self.velocities.iter().map(|v| cell_at(v, k)));
            push_row(&mut out, &row);
        }
        out
    }
}

impl Robustness {
    /// The curves as CSV: `ratio, stiffness_residual_vibration, stiffness_position_error,
    /// friction_residual_vibration, friction_position_error`, one row per ratio (the two curves
    /// are computed on the same ratios; a row one curve lacks has empty cells). With the plain
    /// profile's curves beside a robust one's (`plain`), four more columns follow:
    /// `plain_stiffness_residual_vibration, plain_stiffness_position_error,
    /// plain_friction_residual_vibration, plain_friction_position_error`.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        let mut header: Vec<String> = ["ratio", "stiffness_residual_vibration", "stiffness_position_error", "friction_residual_vibration", "friction_position_error"].map(String::from).to_vec();
        if self.plain.is_some() {
            header.extend(["plain_stiffness_residual_vibration", "plain_stiffness_position_error", "plain_friction_residual_vibration", "plain_friction_position_error"].map(String::from));
        }
        push_row(&mut out, &header);
        let (s, f) = (&self.stiffness.points, &self.friction.points);
        for k in 0..s.len().max(f.len()) {
            let ratio = s.get(k).or(f.get(k)).map(|p| cell(p.ratio)).unwrap_or_default();
            let pair = |c: &[crate::robustness::RobustnessPoint]| match c.get(k) {
                Some(p) => [cell(p.residual_vibration), cell(p.position_error)],
                None => [String::new(), String::new()],
            };
            let [sv, se] = pair(s);
            let [fv, fe] = pair(f);
            let mut row = vec![ratio, sv, se, fv, fe];
            if let Some(p) = &self.plain {
                row.extend(pair(&p.stiffness.points));
                row.extend(pair(&p.friction.points));
            }
            push_row(&mut out, &row);
        }
        out
    }
}

impl Sweep {
    /// The sweep as CSV: `displacement, final_time, region, switch_1 .., velocity_zero_1 ..,
    /// stuck_start_1, stuck_end_1, ..`, one row per solved displacement, with as many columns
    /// as the longest row needs (the number of switches, velocity zeros and stuck intervals
    /// changes along a sweep). Displacements without a solution (`failures`) have no row.
    pub fn to_csv(&self) -> String {
        let ns = self.points.iter().map(|p| p.control_switches.len()).max().unwrap_or(0);
        let nz = self.points.iter().map(|p| p.velocity_zeros.len()).max().unwrap_or(0);
        let nst = self.points.iter().map(|p| p.stuck_intervals.len()).max().unwrap_or(0);
        let mut header: Vec<String> = ["displacement", "final_time", "region"].map(String::from).into();
        header.extend((1..=ns).map(|i| format!("switch_{i}")));
        header.extend((1..=nz).map(|i| format!("velocity_zero_{i}")));
        for i in 1..=nst {
            header.push(format!("stuck_start_{i}"));
            header.push(format!("stuck_end_{i}"));
        }
        let mut out = String::new();
        push_row(&mut out, &header);
        for p in &self.points {
            let mut row = vec![cell(p.displacement), cell(p.final_time), p.region.to_string()];
            row.extend(padded(&p.control_switches, ns));
            row.extend(padded(&p.velocity_zeros, nz));
            let stuck: Vec<f64> = p.stuck_intervals.iter().flatten().copied().collect();
            row.extend(padded(&stuck, 2 * nst));
            push_row(&mut out, &row);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::solution::{Region, Sweep, SweepPoint, TimeSeries};

    #[test]
    fn numbers_read_back_exactly_and_stay_short() {
        for v in [0.0, 1.0, -0.8227707682216371, 5.229795, 1e-13, 3.0e-5, 1e308, -2.5e15, 123456.789] {
            let c = super::cell(v);
            assert_eq!(c.parse::<f64>().unwrap(), v, "{c}");
            assert!(c.len() <= 24, "{c}");
        }
        assert_eq!(super::cell(1e308), "1e308");
        assert_eq!(super::cell(2.0), "2");
        assert_eq!(super::cell(-0.25), "-0.25");
    }

    #[test]
    fn series_csv_has_one_column_per_quantity_and_mass() {
        let s = TimeSeries {
            time: vec![0.0, 0.5],
            input: vec![1.0, -1.0],
            net_input: vec![0.6, -1.4],
            switching_function: vec![-0.2, 0.1],
            hamiltonian: vec![1e-13, 0.0],
            positions: vec![vec![0.0, 0.1], vec![0.0, 0.01]],
            velocities: vec![vec![0.0, 0.3], vec![0.0, 0.05]],
        };
        assert_eq!(
            s.to_csv(),
            "t,u,u_net,switching_function,hamiltonian,x_1,x_2,v_1,v_2\n\
             0,1,0.6,-0.2,1e-13,0,0,0,0\n\
             0.5,-1,-1.4,0.1,0,0.1,0.01,0.3,0.05\n"
        );
    }

    #[test]
    fn sweep_csv_pads_rows_to_the_longest_structure() {
        let sweep = Sweep {
            points: vec![
                SweepPoint { displacement: 1.0, final_time: 5.2298, region: Region::I, control_switches: vec![1.8, 3.1, 4.4], velocity_zeros: vec![2.1, 3.6], stuck_intervals: vec![] },
                SweepPoint { displacement: 5.0, final_time: 7.5, region: Region::II, control_switches: vec![2.0, 4.0, 6.0], velocity_zeros: vec![3.0], stuck_intervals: vec![[4.5, 4.75]] },
            ],
            ..Default::default()
        };
        assert_eq!(
            sweep.to_csv(),
            "displacement,final_time,region,switch_1,switch_2,switch_3,velocity_zero_1,velocity_zero_2,stuck_start_1,stuck_end_1\n\
             1,5.2298,I,1.8,3.1,4.4,2.1,3.6,,\n\
             5,7.5,II,2,4,6,3,,4.5,4.75\n"
        );
    }
}
