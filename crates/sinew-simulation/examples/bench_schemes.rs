//! Speed and state error of one integrator setting on one model, for `scripts/bench_forward.py`.
//!
//! `bench_schemes <model.osim> <reference_states.sto> <rkm|ros2|ros2-fixed|rk4> <accuracy or step s> <actuator=excitation>...`
//!
//! Equilibrates the muscles at t = 0, integrates to every time of the reference table (each a
//! `step_to` call, as the reference script calls OpenSim's `Manager::integrate`), best wall
//! time of 3 runs; prints `error <max error / range> evaluations <n> wall_s <s>` (ranges below
//! 1e-3 count as 1e-3).

use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::controls::ControlSource;
use sinew_simulation::{IntegratorOptions, Scheme, Simulator, Stepper};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        return Err("usage: bench_schemes <model.osim> <reference_states.sto> <rkm|ros2|ros2-fixed|rk4> <accuracy or step s> <actuator=excitation>...".into());
    }
    let sim = Simulator::new(load_osim(std::path::Path::new(&args[1]))?)?;
    let table = Table::read(std::path::Path::new(&args[2]))?;
    let v: f64 = args[4].parse()?;
    let scheme = match args[3].as_str() {
        "rkm" => Scheme::RungeKuttaMerson(IntegratorOptions { accuracy: v, ..Default::default() }),
        "ros2" => Scheme::AdaptiveRos2(IntegratorOptions { accuracy: v, ..Default::default() }),
        "ros2-fixed" => Scheme::SemiImplicitRos2 { step_s: v },
        "rk4" => Scheme::FixedStepRk4 { step_s: v },
        other => return Err(format!("unknown scheme '{other}'").into()),
    };
    let mut controls = sim.zero_controls();
    for a in &args[5..] {
        let (n, x) = a.split_once('=').ok_or_else(|| format!("'{a}' is not actuator=excitation"))?;
        controls.set(sim.actuator_names(), "command line", n, ControlSource::Constant(x.parse()?))?;
    }
    let mut data = sim.data();
    let mut y0 = sim.default_state();
    sim.equilibrate_muscles(&mut data, 0.0, &mut y0)?;
    let mut cols = Vec::new();
    for (n, &i) in sim.state_names().iter().zip(sim.state_name_index()) {
        let col = table.column(n).ok_or_else(|| format!("{}: no column '{n}'", args[2]))?;
        let (lo, hi) = col.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        cols.push((i, col, (hi - lo).max(1e-3)));
    }
    let mut best = f64::INFINITY;
    let (mut err, mut evals) = (0.0f64, 0);
    for _ in 0..3 {
        let mut y = y0.clone();
        let mut t = 0.0;
        let mut s = Stepper::new(&sim, scheme)?;
        let mut states = Vec::with_capacity(table.time.len());
        let t0 = std::time::Instant::now();
        for &tr in table.time.iter().skip(1) {
            s.step_to(&sim, &mut data, &controls, &mut t, &mut y, tr, |_, _| {})?;
            states.push(y.clone());
        }
        best = best.min(t0.elapsed().as_secs_f64());
        evals = s.evaluations();
        err = 0.0;
        for (row, y) in states.iter().enumerate() {
            for (i, col, range) in &cols {
                err = err.max((y[*i] - col[row + 1]).abs() / range);
            }
        }
    }
    println!("error {err:.4e} evaluations {evals} wall_s {best:.6}");
    Ok(())
}
