//! `.trc` marker files read as OpenSim 4.6's TRCFileAdapter reads them: row count, marker labels,
//! times, units, data rate and every position (missing markers included), on the gait2354
//! pipeline's walking and static trials. Reference: `scripts/make_trc_reference.py`
//! (`tests/data/trc_reference.json`).

use sinew_model::io::trc::MarkerTrajectories;

#[test]
fn pipeline_marker_files_match_opensim() {
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/trc_reference.json")).expect("trc reference");
    let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
    let files = reference.as_object().unwrap();
    assert_eq!(files.len(), 2);
    for (rel, r) in files {
        let m = MarkerTrajectories::read(&sinew_model::reference::opensim_models().join(rel)).unwrap_or_else(|e| panic!("{e}"));
        let labels: Vec<&str> = r["labels"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        assert_eq!(m.marker_names, labels, "{rel}");
        assert_eq!(m.units, r["units"].as_str().unwrap());
        assert_eq!(m.data_rate_hz, r["data_rate"].as_f64().unwrap());
        let times: Vec<f64> = r["time"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(m.time_s, times, "{rel}");
        let scale = match m.units.as_str() {
            "mm" => 1e-3,
            _ => 1.0,
        };
        let (mut max_diff, mut missing, mut values) = (0.0f64, 0, 0);
        for (f, row) in r["positions"].as_array().unwrap().iter().enumerate() {
            for (k, p) in row.as_array().unwrap().iter().enumerate() {
                let xyz: Vec<Option<f64>> = p.as_array().unwrap().iter().map(|v| v.as_f64()).collect();
                match (m.positions_m[f][k], xyz.iter().all(Option::is_some)) {
                    (Some(s), true) => {
                        for c in 0..3 {
                            max_diff = max_diff.max((s[c] - xyz[c].unwrap() * scale).abs());
                        }
                        values += 1;
                    }
                    (None, false) => missing += 1,
                    (s, _) => panic!("{rel}: frame {f}, marker {}: sinew {s:?}, OpenSim {xyz:?}", labels[k]),
                }
            }
        }
        println!(
            "{rel}: {} frames x {} markers, {values} positions max |sinew - OpenSim 4.6| = {max_diff:.1e} m, {missing} missing in both",
            m.time_s.len(),
            labels.len()
        );
        assert!(max_diff == 0.0, "{rel}: {max_diff:e} m");
    }
}
