//! `harness bench` (and `cargo xtask bench`): the paper's campaign on one core per plant
//! solver, one table: real-time factor, the cost per communication step of each FMU's
//! doStep and of the master, and the doStep wall-time distribution.

use crate::cosim::{Fmus, Percentiles};
use crate::error::Result;
use crate::paper::{self, run_many_with, CampaignOptions};
use crate::report;
use std::fmt::Write;

/// The solvers compared: a label and the plant parameters that select it (each at its
/// default tolerance, `solver.tolerance` = 0).
pub const SOLVERS: [(&str, &[(&str, f64)]); 2] = [
    ("ROS34PW2, rtol 1e-4 (default)", &[]),
    ("DP5, rtol 1e-6 (reference)", &[("solver.method", 1.0)]),
];

/// One row of the table.
#[derive(Debug, Clone)]
pub struct BenchRow {
    pub solver: &'static str,
    pub real_time_factor: f64,
    pub plant_us_per_step: f64,
    pub controller_us_per_step: f64,
    pub master_us_per_step: f64,
    pub plant: Percentiles,
    pub controller: Percentiles,
}

/// Runs the campaign once per solver on one thread.
pub fn run(fmus: &Fmus) -> Result<Vec<BenchRow>> {
    let opts = CampaignOptions {
        jobs: 1,
        ..Default::default()
    };
    SOLVERS
        .iter()
        .map(|&(solver, params)| {
            let mut scenarios = paper::scenarios();
            for s in &mut scenarios {
                for &(k, v) in params {
                    s.plant.insert(k.to_string(), v);
                }
            }
            let c = run_many_with(&scenarios, fmus, &opts)?;
            let s = report::summary(&c);
            let steps: usize = c.runs.iter().map(|r| r.timing.steps).sum();
            let per = |f: fn(&crate::cosim::StepTiming) -> f64| {
                c.runs.iter().map(|r| f(&r.timing)).sum::<f64>() / steps.max(1) as f64 * 1e6
            };
            Ok(BenchRow {
                solver,
                real_time_factor: s.real_time_factor,
                plant_us_per_step: per(|t| t.plant_do_step_s),
                controller_us_per_step: per(|t| t.controller_do_step_s),
                master_us_per_step: per(|t| t.loop_s - t.controller_do_step_s - t.plant_do_step_s),
                plant: s.do_step_timing.plant,
                controller: s.do_step_timing.controller,
            })
        })
        .collect()
}

/// The machine, as /proc/cpuinfo names it, and its core count.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores")
}

/// The table (markdown).
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| solver | real-time factor (campaign, 1 core) | plant doStep us/step | plant p99.9 / max us | controller doStep us/step | controller p99.9 / max us | master us/step |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {:.0} | {:.2} | {:.1} / {:.0} | {:.2} | {:.1} / {:.0} | {:.2} |",
            r.solver,
            r.real_time_factor,
            r.plant_us_per_step,
            r.plant.p99_9_us,
            r.plant.max_us,
            r.controller_us_per_step,
            r.controller.p99_9_us,
            r.controller.max_us,
            r.master_us_per_step
        );
    }
    s
}
