//! `frictopt`: time-optimal rest-to-rest manoeuvres with Coulomb friction from the command line.
//!
//! `solve --csv` and `sweep --csv` print the library's CSV (`frictopt::csv`).
//!
//! Exit status: 0 on success, 2 for bad input (one line on stderr naming the parameter),
//! 1 when a solve fails (the reason on stderr).

// The CLI is native only (clap and serde_json are not wasm dependencies); for wasm32 this
// binary is an empty stub so that `cargo test --target wasm32-unknown-unknown` can build it.
#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(not(target_arch = "wasm32"))]
mod cli {
    use std::process::ExitCode;

    use clap::{Args, Parser, Subcommand};
    use frictopt::robustness::{ratios, robustness_on};
    use frictopt::{solve_sampled, sweep, Robust, transfer_function, ParameterError, Problem, Robustness, Solution, SolveError, System, SystemParams};

    #[derive(Parser)]
    #[command(name = "frictopt", version, about = "Time-optimal rest-to-rest control of mass-spring systems with Coulomb friction (Kim, Kased & Singh 2008)")]
    struct Cli {
        #[command(subcommand)]
        command: Command,
    }

    #[derive(Subcommand)]
    enum Command {
        /// Solve one manoeuvre and print the solution.
        Solve {
            #[command(flatten)]
            model: ModelArgs,
            /// Displacement d of every mass.
            #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
            displacement: f64,
            /// Print one JSON object instead of a summary.
            #[arg(long, conflicts_with = "csv")]
            json: bool,
            /// Print the sampled time series as CSV (t, u, u_net, switching_function,
            /// hamiltonian, x_1 .., v_1 ..) instead of a summary.
            #[arg(long)]
            csv: bool,
            /// Uniform samples of the time series for --csv (event instants are added).
            #[arg(long, default_value_t = 400)]
            samples: usize,
            /// `stiffness`: the fastest profile whose final state is also insensitive to a
            /// common scale of the springs (five switches for two masses), `none`: plain.
            #[arg(long, default_value = "none", value_parser = parse_robust)]
            robust: Robust,
        },
        /// Solve for evenly spaced displacements (the paper's Figure 10).
        Sweep {
            #[command(flatten)]
            model: ModelArgs,
            #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
            from: f64,
            #[arg(long, default_value_t = 14.0, allow_negative_numbers = true)]
            to: f64,
            #[arg(long, default_value_t = 200)]
            steps: usize,
            /// Print CSV (header row, one row per displacement).
            #[arg(long)]
            csv: bool,
        },
        /// Solve many designs from a CSV file in parallel, one result row per design (the
        /// header names the columns as the JSON request does: masses, stiffness, damping,
        /// actuated, friction, static_friction, u_max, displacement, robust; missing columns
        /// take the paper's benchmark values).
        Batch {
            /// The design file.
            #[arg(long)]
            input: std::path::PathBuf,
            /// Where to write the results (default: standard output).
            #[arg(long)]
            output: Option<std::path::PathBuf>,
            /// Worker threads (default: one per core).
            #[arg(long)]
            threads: Option<usize>,
        },
        /// Robustness curves of the optimal input: the residual vibration and final position
        /// error it leaves when the real springs or the real friction are `ratio` times the
        /// model's (exact simulations, input held fixed).
        Sensitivity {
            #[command(flatten)]
            model: ModelArgs,
            /// Displacement d of every mass.
            #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
            displacement: f64,
            /// Smallest ratio real / model.
            #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
            from: f64,
            /// Largest ratio real / model.
            #[arg(long, default_value_t = 1.5, allow_negative_numbers = true)]
            to: f64,
            /// Number of ratios, evenly spaced.
            #[arg(long, default_value_t = 21)]
            points: usize,
            /// Print CSV (header row, one row per ratio).
            #[arg(long, conflicts_with = "json")]
            csv: bool,
            /// Print one JSON object (`stiffness` and `friction` curves).
            #[arg(long)]
            json: bool,
            /// `stiffness`: the curves of the profile robust to the springs, beside the plain
            /// profile's (`plain` in JSON, `plain_*` columns in CSV); `none`: plain only.
            #[arg(long, default_value = "none", value_parser = parse_robust)]
            robust: Robust,
        },
    }

    /// The model; defaults are the paper's benchmark (eq. (26)).
    #[derive(Args)]
    struct ModelArgs {
        /// Masses m1,..,mp.
        #[arg(long, value_delimiter = ',', default_value = "1,2", allow_negative_numbers = true)]
        masses: Vec<f64>,
        /// Spring stiffnesses, one per spring (p - 1 values).
        #[arg(long, value_delimiter = ',', default_value = "1", allow_negative_numbers = true)]
        stiffness: Vec<f64>,
        /// Damper coefficients, one per spring (default: undamped).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        damping: Vec<f64>,
        /// Coulomb (sliding) friction force on the actuated mass.
        #[arg(long, default_value_t = 0.4, allow_negative_numbers = true)]
        friction: f64,
        /// Static friction: the force a mass at rest must feel to break away (at least the
        /// sliding friction; default: equal to it).
        #[arg(long = "static-friction", allow_negative_numbers = true)]
        static_friction: Option<f64>,
        /// Input bound U.
        #[arg(long = "u-max", default_value_t = 1.0, allow_negative_numbers = true)]
        u_max: f64,
        /// The mass (1-based) carrying the input and the friction.
        #[arg(long, default_value_t = 1)]
        actuated: usize,
    }

    impl ModelArgs {
        fn params(&self) -> SystemParams {
            SystemParams {
                masses: self.masses.clone(),
                stiffness: self.stiffness.clone(),
                damping: self.damping.clone(),
                actuated: self.actuated,
                friction: self.friction,
                static_friction: self.static_friction,
                u_max: self.u_max,
            }
        }

        fn system(&self) -> Result<System, ParameterError> {
            System::new(self.params())
        }
    }

    fn fail(e: SolveError) -> ExitCode {
        match e {
            SolveError::NoRobustProfile { .. } => eprintln!("frictopt: {e}; for the plain time-optimal profile, run the same command without --robust"),
            _ => eprintln!("frictopt: {e}"),
        }
        match e {
            SolveError::Parameter(_) => ExitCode::from(2),
            _ => ExitCode::from(1),
        }
    }

    fn list(v: &[f64]) -> String {
        v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", ")
    }

    /// `--robust`: `none` or `stiffness` (clap reports anything else as bad input, status 2).
    fn parse_robust(s: &str) -> Result<Robust, String> {
        Robust::parse(s).map_err(|e| e.reason)
    }

    /// `static_excess`: static friction above sliding (a graze then is a tangential stop, where
    /// the mass sticks).
    fn summary(sol: &Solution, static_excess: bool) -> String {
        let c = &sol.certificate;
        let f = &sol.frictionless;
        let stuck = sol.stuck_intervals.iter().map(|iv| format!("[{:.6}, {:.6}]", iv[0], iv[1])).collect::<Vec<_>>().join(", ");
        format!(
            "displacement      {d}\n\
             final time        {tf:.6}\n\
             region            {region}\n\
             control switches  {sw}\n\
             velocity zeros    {vz}\n\
             stuck intervals   {stuck}\n\
             net input         {g}\n\
             residual          {res:.2e} (largest final-state error of the exact simulation)\n\
             certificate       certified optimal (Pontryagin): {ok}; {h}{note}\n\
             friction ignored  frictionless optimum t_f = {ftf:.6}, switches {fsw}: final position error {pe:.4e}, residual vibration {rv:.4e}\n",
            d = sol.displacement,
            tf = sol.final_time,
            region = sol.region,
            sw = list(&sol.control_switches),
            vz = if sol.velocity_zeros.is_empty() { "none".into() } else { list(&sol.velocity_zeros) },
            stuck = if stuck.is_empty() { "none".into() } else { stuck },
            g = transfer_function(&sol.net_input),
            res = sol.residual,
            ok = match (c.certified, c.grazes.is_empty()) {
                (false, _) => "no".to_string(),
                (true, true) => "yes".to_string(),
                (true, false) => format!(
                    "yes, at a grazing stop (the pushed mass's velocity just touches zero near t = {}{})",
                    list(&c.grazes.iter().map(|w| 0.5 * (w[0] + w[1])).collect::<Vec<_>>()),
                    if static_excess && sol.stuck_intervals.iter().any(|s| c.grazes.iter().any(|w| w[0] <= s[0] && s[0] <= w[1])) { " and it sticks there" } else { "" }
                ),
            },
            h = if c.max_abs_hamiltonian.is_finite() { format!("max |H| = {:.2e}", c.max_abs_hamiltonian) } else { "H not propagated".into() },
            note = c.note.as_ref().map(|n| format!(" ({n})")).unwrap_or_default(),
            ftf = f.final_time,
            fsw = list(&f.control_switches),
            pe = f.position_error,
            rv = f.residual_vibration,
        ) + &sol.robust.as_ref().map(|r| format!(
            "robust            to the stiffness: t_f = {:.6} against {:.6} for the plain optimum (+{:.1}%); flexible part of dx/dk {:.1e}, rigid part [{:.3e}, {:.3e}]{}\n",
            sol.final_time, r.plain_final_time, 100.0 * r.price, r.flexible_sensitivity, r.rigid_sensitivity[0], r.rigid_sensitivity[1],
            if r.exactly_robust { " (exactly robust)" } else { " (not exactly robust: the pushed mass stops)" }
        )).unwrap_or_default()
    }

    /// `frictopt batch`: bad rows are named on stderr by their line and answered in their
    /// result row; a progress bar on stderr for long runs (hidden when stderr is not a terminal).
    fn batch(input: &std::path::Path, output: Option<&std::path::Path>, threads: Option<usize>) -> ExitCode {
        use frictopt::batch::{read_designs, results_csv, solve_all};
        let text = match std::fs::read_to_string(input) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("frictopt: cannot read {}: {e}", input.display());
                return ExitCode::from(2);
            }
        };
        let designs = match read_designs(&text) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("frictopt: {}: {e}", input.display());
                return ExitCode::from(2);
            }
        };
        let mut pool = rayon::ThreadPoolBuilder::new();
        if let Some(n) = threads {
            if n == 0 {
                eprintln!("frictopt: invalid parameter `threads`: must be at least 1");
                return ExitCode::from(2);
            }
            pool = pool.num_threads(n);
        }
        let pool = match pool.build() {
            Ok(p) => p,
            Err(e) => {
                eprintln!("frictopt: cannot start the worker threads: {e}");
                return ExitCode::from(1);
            }
        };
        let bar = indicatif::ProgressBar::new(designs.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} designs, {per_sec}, eta {eta}") {
            bar.set_style(style);
        }
        let started = std::time::Instant::now();
        let outcomes = pool.install(|| solve_all(&designs, || bar.inc(1)));
        bar.finish_and_clear();
        for o in &outcomes {
            if let Err(e) = &o.result {
                eprintln!("line {}: {e}", o.line);
            }
        }
        let csv = results_csv(&outcomes);
        let written = match output {
            Some(path) => std::fs::write(path, csv).map_err(|e| format!("cannot write {}: {e}", path.display())),
            None => {
                print!("{csv}");
                Ok(())
            }
        };
        if let Err(e) = written {
            eprintln!("frictopt: {e}");
            return ExitCode::from(1);
        }
        let secs = started.elapsed().as_secs_f64();
        let failed = outcomes.iter().filter(|o| o.result.is_err()).count();
        eprintln!(
            "frictopt: {} designs in {secs:.2} s ({:.0} per second on {} threads), {failed} without a solution",
            outcomes.len(),
            outcomes.len() as f64 / secs.max(1e-9),
            pool.current_num_threads()
        );
        ExitCode::SUCCESS
    }

    pub fn main() -> ExitCode {
        let cli = match Cli::try_parse() {
            Ok(c) => c,
            Err(e) => {
                // Help and version go to stdout with status 0; usage errors are bad input (2).
                let code = if e.use_stderr() { 2 } else { 0 };
                let _ = e.print();
                return ExitCode::from(code);
            }
        };
        match cli.command {
            Command::Solve { model, displacement, json, csv, samples, robust } => {
                let problem = Problem { system: model.params(), displacement, robust };
                if csv {
                    let sampled = problem.system().map_err(SolveError::from).and_then(|sys| match robust {
                        Robust::None => solve_sampled(&sys, displacement, None, samples),
                        Robust::Stiffness => frictopt::robust::solve_robust_sampled(&sys, displacement, None, samples, frictopt::Effort::Thorough),
                    });
                    return match sampled {
                        Ok(s) => {
                            print!("{}", s.series.to_csv());
                            ExitCode::SUCCESS
                        }
                        Err(e) => fail(e),
                    };
                }
                match problem.solve(None) {
                    Ok(sol) if json => {
                        println!("{}", serde_json::to_string_pretty(&sol).expect("a solution serialises"));
                        ExitCode::SUCCESS
                    }
                    Ok(sol) => {
                        let sticks = problem.system().is_ok_and(|sys| sys.has_static_excess());
                        print!("{}", summary(&sol, sticks));
                        ExitCode::SUCCESS
                    }
                    Err(e) => fail(e),
                }
            }
            Command::Batch { input, output, threads } => batch(&input, output.as_deref(), threads),
            Command::Sensitivity { model, displacement, from, to, points, csv, json, robust } => {
                let problem = Problem { system: model.params(), displacement, robust };
                let run = || -> Result<Robustness, SolveError> {
                    let system = problem.system()?;
                    let r = ratios(from, to, points)?;
                    robustness_on(&system, &problem.solve(None)?, &r)
                };
                let rb = match run() {
                    Ok(rb) => rb,
                    Err(e) => return fail(e),
                };
                if json {
                    println!("{}", serde_json::to_string_pretty(&rb).expect("curves serialise"));
                } else if csv {
                    print!("{}", rb.to_csv());
                } else {
                    if let Some(p) = &rb.plain {
                        println!("robust: t_f = {:.6}, plain {:.6} (+{:.1}%); the plain profile's curves follow the robust one's", rb.final_time, p.final_time, 100.0 * (rb.final_time / p.final_time - 1.0));
                    }
                    println!("{:>8}  {:>20} {:>20}  {:>20} {:>20}", "ratio", "stiffness: vibration", "position error", "friction: vibration", "position error");
                    for (s, f) in rb.stiffness.points.iter().zip(&rb.friction.points) {
                        println!(
                            "{:>8.4}  {:>20.4e} {:>20.4e}  {:>20.4e} {:>20.4e}",
                            s.ratio, s.residual_vibration, s.position_error, f.residual_vibration, f.position_error
                        );
                    }
                    if let Some(p) = &rb.plain {
                        println!("plain profile:");
                        for (s, f) in p.stiffness.points.iter().zip(&p.friction.points) {
                            println!(
                                "{:>8.4}  {:>20.4e} {:>20.4e}  {:>20.4e} {:>20.4e}",
                                s.ratio, s.residual_vibration, s.position_error, f.residual_vibration, f.position_error
                            );
                        }
                    }
                }
                ExitCode::SUCCESS
            }
            Command::Sweep { model, from, to, steps, csv } => {
                let system = match model.system() {
                    Ok(s) => s,
                    Err(e) => return fail(e.into()),
                };
                let sw = match sweep(&system, from, to, steps) {
                    Ok(s) => s,
                    Err(e) => return fail(e),
                };
                if csv {
                    print!("{}", sw.to_csv());
                } else {
                    println!("{:>12} {:>12} {:>6}  control switches | velocity zeros | stuck", "d", "t_f", "region");
                    for p in &sw.points {
                        let st = p.stuck_intervals.iter().map(|s| format!("[{:.4}, {:.4}]", s[0], s[1])).collect::<Vec<_>>().join(" ");
                        println!(
                            "{:>12.6} {:>12.6} {:>6}  {} | {} | {}",
                            p.displacement,
                            p.final_time,
                            p.region.to_string(),
                            list(&p.control_switches),
                            list(&p.velocity_zeros),
                            st
                        );
                    }
                    for b in &sw.boundaries {
                        println!("region {} -> {} at d = {:.6}", b.from, b.to, b.displacement);
                    }
                }
                for d in &sw.failures {
                    eprintln!("frictopt: no solution found at d = {d}");
                }
                if sw.points.is_empty() {
                    return ExitCode::from(1);
                }
                ExitCode::SUCCESS
            }
        }
    }
}
