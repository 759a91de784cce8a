//! Times path lengths and moment arms per frame (issue 15's comparison with MuJoCo's tendon
//! lengths and actuator moments), printed as JSON on stdout.
//!
//! Per frame: positions of the tree at `q`, then for every path its wrapped geometry and length
//! ([`PathData::compute_geometry`]) and its generalized force per unit tension
//! ([`PathData::compute_forces`]), which for a model without coupled coordinates is OpenSim's
//! generalized-force moment arm about every coordinate at once (one pass per path, not one per
//! coordinate). Speeds are not computed (MuJoCo's position stage has none either).
//!
//! Usage: `path_lengths_moment_arms MODEL.osim QFILE COORDS REPEATS [MUSCLE_CLASS]`, where QFILE holds
//! `frames ncoords` then one row of the listed coordinates' values (rad or m) per frame and
//! COORDS names them (comma separated); the other coordinates stay at their defaults. One
//! untimed pass, then REPEATS timed passes; the median per-frame time is reported. MUSCLE_CLASS
//! reads every muscle as that class (as `sinew bench --muscle-type`; arm26 needs
//! `Thelen2003Muscle_Deprecated`).

use sinew_kinematics::path::{PathData, PathSet};
use sinew_kinematics::{KinematicsData, Tree};
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: path_lengths_moment_arms MODEL.osim QFILE COORDS REPEATS");
        std::process::exit(2);
    }
    let options = sinew_model::io::osim::LoadOptions { muscle_type: args.get(5).cloned() };
    let model = sinew_model::io::osim::load_osim_with(std::path::Path::new(&args[1]), &options).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[1]);
        std::process::exit(1)
    });
    let text = std::fs::read_to_string(&args[2]).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[2]);
        std::process::exit(1)
    });
    let coords: Vec<usize> = args[3]
        .split(',')
        .map(|n| {
            model.coord_id(n).map(|c| c.idx()).unwrap_or_else(|| {
                eprintln!("{}: no coordinate '{n}'", args[1]);
                std::process::exit(1)
            })
        })
        .collect();
    let repeats: usize = args[4].parse().unwrap_or(7).max(1);
    let mut nums = text.split_whitespace().map(|v| v.parse::<f64>());
    let mut next = |what: &str| match nums.next() {
        Some(Ok(v)) => v,
        _ => {
            eprintln!("{}: bad or missing number ({what})", args[2]);
            std::process::exit(1)
        }
    };
    let (nf, nc) = (next("frames") as usize, next("columns") as usize);
    if nc != coords.len() {
        eprintln!("{}: {nc} columns but {} coordinates named", args[2], coords.len());
        std::process::exit(1);
    }
    let default: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let qs: Vec<Vec<f64>> = (0..nf)
        .map(|_| {
            let mut q = default.clone();
            for &c in &coords {
                q[c] = next("value");
            }
            q
        })
        .collect();
    let tree = Tree::new(&model);
    let set = PathSet::new(&model, &tree);
    let mut kin = KinematicsData::new(&tree);
    let mut data: Vec<PathData> = set.paths.iter().map(|p| PathData::new(p, tree.nu)).collect();
    let mut pass = || {
        let mut check = 0.0;
        for q in &qs {
            kin.update_positions(&tree, q);
            for (p, d) in set.paths.iter().zip(data.iter_mut()) {
                d.compute_geometry(&model, p, &kin, q);
                d.compute_forces(&model, &tree, p, &kin, q);
                check += d.length_m + d.unit_generalized_force[coords[0]];
            }
        }
        black_box(check)
    };
    let check = pass();
    let mut per_frame_us: Vec<f64> = (0..repeats)
        .map(|_| {
            let t0 = Instant::now();
            black_box(pass());
            t0.elapsed().as_secs_f64() * 1e6 / nf.max(1) as f64
        })
        .collect();
    per_frame_us.sort_by(|a, b| a.total_cmp(b));
    println!(
        "{{\"frames\": {nf}, \"paths\": {}, \"coordinates\": {}, \"per_frame_us\": {}, \"min_per_frame_us\": {}, \"check\": {check}}}",
        set.paths.len(),
        tree.nu,
        per_frame_us[per_frame_us.len() / 2],
        per_frame_us[0]
    );
}
