//! Batch design studies: many manoeuvres from one CSV file, solved in parallel (native only).
//!
//! The input has a header naming its columns as the JSON request does: `masses` (a quoted
//! list such as `"1,2"`), `stiffness` and `damping` (one value for every spring, or a list),
//! `actuated`, `friction`, `static_friction`, `u_max`, `displacement`, `robust`. A missing
//! column, or an empty cell, takes the paper's benchmark value (eq. (26), `d = 1`). Each row is
//! one design; a row that cannot be read or solved gets its error in its result row, and the
//! rest go on. Results come back in the order of the input, one per row.
//!
//! An empty `static_friction` is the sliding friction (the paper's model, eq. (45)).
//! `robust` is `stiffness` for a profile robust to the springs ([`crate::robust`]), or empty,
//! `none` or `false` for the plain time-optimal one.

use rayon::prelude::*;
use crate::error::human;
use crate::model::SystemParams;
use crate::problem::Problem;
use crate::solution::Solution;

/// The columns a design file may have.
pub const COLUMNS: [&str; 9] = ["masses", "stiffness", "damping", "actuated", "friction", "static_friction", "u_max", "displacement", "robust"];

/// Why a whole design file cannot be read (a row's own problems go into its result instead).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// The file has no header row.
    #[error("the design file is empty: it needs a header row naming its columns ({})", COLUMNS.join(", "))]
    Empty,
    /// A header names a column the designs do not have (a typo would otherwise be ignored).
    #[error("unknown column {name:?} in the header; the columns are {}", COLUMNS.join(", "))]
    UnknownColumn { name: String },
    /// The header itself is not valid CSV.
    #[error("cannot read the header: {reason}")]
    Header { reason: String },
}

/// One design of the file: its line number (the header is line 1) and the problem it asks for,
/// or why the row cannot be read.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub line: usize,
    pub problem: Result<Problem, String>,
}

/// The result of one design, as a row of the output.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Line of the design in the input file.
    pub line: usize,
    /// The solution, or the error message of the row.
    pub result: Result<Solution, String>,
}

fn list(cell: &str) -> Result<Vec<f64>, String> {
    cell.split([',', ';', ' '])
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse::<f64>().map_err(|_| format!("{:?} is not a number", s.trim())))
        .collect()
}

fn number(name: &str, cell: &str) -> Result<f64, String> {
    cell.trim().parse::<f64>().map_err(|_| format!("`{name}`: {:?} is not a number", cell.trim()))
}

/// The problem of one row (`cells` by column name, empty cells left out).
fn design(cells: &[(&str, &str)]) -> Result<Problem, String> {
    let mut s = SystemParams::default();
    let mut problem = Problem::default();
    let get = |name: &str| cells.iter().find(|(n, c)| *n == name && !c.trim().is_empty()).map(|(_, c)| *c);
    if let Some(c) = get("masses") {
        s.masses = list(c).map_err(|e| format!("`masses`: {e}"))?;
    }
    let springs = s.masses.len().saturating_sub(1);
    // one value for every spring, or one per spring
    let per_spring = |v: Vec<f64>| -> Vec<f64> { if v.len() == 1 && springs > 1 { vec![v[0]; springs] } else { v } };
    if let Some(c) = get("stiffness") {
        s.stiffness = per_spring(list(c).map_err(|e| format!("`stiffness`: {e}"))?);
    } else if springs != 1 {
        s.stiffness = vec![1.0; springs];
    }
    if let Some(c) = get("damping") {
        s.damping = per_spring(list(c).map_err(|e| format!("`damping`: {e}"))?);
    }
    if let Some(c) = get("actuated") {
        let v = number("actuated", c)?;
        if v.fract() != 0.0 || !(1.0..=1.0e6).contains(&v) {
            return Err(format!("`actuated`: must be a mass number 1, 2, ..., got {}", human(v)));
        }
        s.actuated = v as usize;
    }
    if let Some(c) = get("friction") {
        s.friction = number("friction", c)?;
    }
    if let Some(c) = get("u_max") {
        s.u_max = number("u_max", c)?;
    }
    if let Some(c) = get("displacement") {
        problem.displacement = number("displacement", c)?;
    }
    if let Some(c) = get("static_friction") {
        s.static_friction = Some(number("static_friction", c)?);
    }
    if let Some(c) = get("robust") {
        let c = c.trim().to_ascii_lowercase();
        problem.robust = if ["none", "false", "no", "off", "0"].contains(&c.as_str()) {
            crate::robust::Robust::None
        } else {
            crate::robust::Robust::parse(&c).map_err(|_| format!("`robust`: must be `none` or `stiffness`, got {c:?}"))?
        };
    }
    problem.system = s;
    Ok(problem)
}

/// Reads a design file. `Err` only for a file without a header or with an unknown column; a
/// row that cannot be read has its reason in its [`Design::problem`].
pub fn read_designs(input: &str) -> Result<Vec<Design>, BatchError> {
    let mut reader = csv::ReaderBuilder::new().flexible(true).trim(csv::Trim::All).from_reader(input.as_bytes());
    let header: Vec<String> = reader.headers().map_err(|e| BatchError::Header { reason: e.to_string() })?.iter().map(str::to_string).collect();
    if header.iter().all(|h| h.is_empty()) {
        return Err(BatchError::Empty);
    }
    if let Some(name) = header.iter().find(|h| !COLUMNS.contains(&h.as_str())) {
        return Err(BatchError::UnknownColumn { name: name.clone() });
    }
    let mut designs = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = record.as_ref().ok().and_then(|r| r.position()).map_or(k + 2, |p| p.line() as usize);
        let problem = match record {
            Err(e) => Err(format!("cannot read the row: {e}")),
            Ok(r) if r.len() > header.len() => Err(format!("{} cells for {} columns", r.len(), header.len())),
            Ok(r) => {
                let cells: Vec<(&str, &str)> = header.iter().map(String::as_str).zip(r.iter()).collect();
                design(&cells)
            }
        };
        designs.push(Design { line, problem });
    }
    Ok(designs)
}

/// Solves every design in parallel on the current rayon pool (cold solves: designs are
/// independent), calling `tick` after each; results in the order of `designs`.
pub fn solve_all(designs: &[Design], tick: impl Fn() + Sync) -> Vec<Outcome> {
    designs
        .par_iter()
        .map(|d| {
            let result = match &d.problem {
                Err(e) => Err(e.clone()),
                Ok(p) => p.solve(None).map_err(|e| e.to_string()),
            };
            tick();
            Outcome { line: d.line, result }
        })
        .collect()
}

/// The results as CSV: `line, final_time, region, switches, switch_times, certified, residual,
/// error` (switch times as one quoted list; the solution's cells empty where the row failed).
pub fn results_csv(outcomes: &[Outcome]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = ["line", "final_time", "region", "switches", "switch_times", "certified", "residual", "error"];
    let _ = w.write_record(header);
    for o in outcomes {
        let row: Vec<String> = match &o.result {
            Ok(s) => vec![
                o.line.to_string(),
                format!("{}", s.final_time),
                s.region.to_string(),
                s.control_switches.len().to_string(),
                s.control_switches.iter().map(|t| format!("{t}")).collect::<Vec<_>>().join(","),
                s.certificate.certified.to_string(),
                format!("{:e}", s.residual),
                s.certificate.note.clone().map(|n| format!("not certified: {n}")).unwrap_or_default(),
            ],
            Err(e) => vec![o.line.to_string(), String::new(), String::new(), String::new(), String::new(), String::new(), String::new(), e.clone()],
        };
        let _ = w.write_record(&row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_columns_by_name_with_the_benchmark_as_default() {
        let designs = read_designs("displacement,masses,stiffness\n1,,\n2,\"1,1,1\",2\n").unwrap();
        assert_eq!(designs.len(), 2);
        assert_eq!(designs[0].line, 2);
        let p = designs[0].problem.as_ref().unwrap();
        assert_eq!((p.system.masses.clone(), p.system.stiffness.clone(), p.displacement), (vec![1.0, 2.0], vec![1.0], 1.0));
        let p = designs[1].problem.as_ref().unwrap();
        assert_eq!((p.system.masses.clone(), p.system.stiffness.clone(), p.displacement), (vec![1.0; 3], vec![2.0, 2.0], 2.0));
    }

    #[test]
    fn a_bad_row_is_named_and_the_others_go_on() {
        let designs = read_designs("friction,static_friction,robust\n0.3,0.3,\nabc,,\n0.3,0.45,\n0.3,,stiffness\n0.3,,mass\n").unwrap();
        assert!(designs[0].problem.is_ok());
        assert!(designs[1].problem.as_ref().unwrap_err().contains("`friction`"), "{:?}", designs[1]);
        assert_eq!(designs[1].line, 3);
        assert_eq!(designs[2].problem.as_ref().unwrap().system.static_friction, Some(0.45));
        assert_eq!(designs[3].problem.as_ref().unwrap().robust, crate::robust::Robust::Stiffness);
        assert!(designs[4].problem.as_ref().unwrap_err().contains("`robust`"));
    }

    #[test]
    fn unknown_columns_and_empty_files_are_refused() {
        assert_eq!(read_designs("displacment\n1\n").unwrap_err(), BatchError::UnknownColumn { name: "displacment".into() });
        assert_eq!(read_designs("").unwrap_err(), BatchError::Empty);
    }

    #[test]
    fn results_keep_the_input_order_with_errors_in_their_rows() {
        let designs = read_designs("displacement,friction,static_friction\n1,0.4,\n1,1.5,\n3.6,0.4,\n1,0.4,0.3\n").unwrap();
        let out = solve_all(&designs, || {});
        let csv = results_csv(&out);
        let rows: Vec<&str> = csv.lines().collect();
        assert_eq!(rows[0], "line,final_time,region,switches,switch_times,certified,residual,error");
        let tf: f64 = rows[1].split(',').nth(1).unwrap().parse().unwrap();
        assert!(rows[1].starts_with("2,") && (tf - 5.2298).abs() < 5e-5, "eq. (35): {}", rows[1]);
        assert!(rows[2].starts_with("3,,,,,,,") && rows[2].contains("friction"), "{}", rows[2]);
        assert!(rows[3].starts_with("4,") && rows[3].contains(",II,"), "Figures 8, 9 (region II at d = 3.6): {}", rows[3]);
        assert!(rows[4].starts_with("5,,,,,,,") && rows[4].contains("static_friction"), "{}", rows[4]);
    }
}
