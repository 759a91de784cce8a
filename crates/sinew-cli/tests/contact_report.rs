//! Seed 004's contact-cuff study (`examples/studies/elbow_contact_cuffs_seed004.toml`): the
//! report plots the node forces around each cuff over time (`sinew_report::contact`), one heat
//! map per cuff (node x time of the normal force) read from `interfaces_<motion>.csv`, whose
//! pressure column is normal force / node area.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn seed004_contact_report_has_node_force_heat_maps_per_cuff() {
    let out = std::env::temp_dir().join(format!("sinew_contact_report_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["study", repo().join("examples/studies/elbow_contact_cuffs_seed004.toml").to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    println!("{}\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success());
    let csv_path = out.join("interfaces_biceps_curl.csv");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let cuffs = sinew_report::contact::parse_cuff_nodes(&csv, &csv_path).unwrap();
    let names: Vec<(&str, &str, usize)> = cuffs.iter().map(|c| (c.device.as_str(), c.cuff.as_str(), c.nodes.len())).collect();
    println!("cuffs in the interfaces CSV: {names:?}");
    assert_eq!(names, [("exo_elbow", "humerus", 12), ("exo_elbow", "forearm", 12)]);
    // The pressure column is the normal force over the node area (pi d w / 12), per node and frame.
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    for (cuff, d) in [("humerus", 0.103), ("forearm", 0.076)] {
        let area = std::f64::consts::PI * d * 0.15 / 12.0;
        for k in 1..=12 {
            let col = |c: &str| head.iter().position(|h| *h == format!("exo_elbow/{cuff}_n{k}/{c}")).unwrap();
            let (n, p) = (col("normal_N"), col("pressure_kPa"));
            for r in &rows {
                assert!((r[p] - r[n] / area * 1e-3).abs() <= 1e-9 * (1.0 + r[p].abs()), "{cuff} n{k}: {} kPa vs {} N", r[p], r[n]);
            }
        }
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h2 id=\"contact-nodes\">Contact node forces</h2>"));
    for c in &cuffs {
        let id = format!("contact-nodes-biceps-curl-exo-elbow-{}", c.cuff);
        let at = html.find(&format!("<figure id=\"{id}\"")).unwrap_or_else(|| panic!("no figure {id}"));
        let fig = &html[at..at + html[at..].find("</figure>").unwrap()];
        // One filled cell per node and frame (plus frame, colour bar and legend rectangles).
        let cells = fig.matches("<rect").count();
        let peak = c.normal_n.iter().flatten().fold(0.0f64, |a, b| a.max(*b));
        println!("{id}: {} nodes x {} frames, {cells} rectangles, peak normal force {peak:.3} N", c.nodes.len(), c.time.len());
        assert!(cells >= c.nodes.len() * c.time.len(), "{cells}");
        assert!(fig.contains("normal force (N)") && fig.contains(&sinew_report::figure::fmt_num(peak)));
        let stem = format!("contact_nodes_biceps_curl_exo_elbow_{}", c.cuff);
        for ext in ["svg", "png"] {
            assert!(out.join("plots").join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext}");
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}
