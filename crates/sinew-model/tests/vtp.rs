//! The VTK PolyData reader (`sinew_model::io::vtp`) on the meshes written by
//! `scripts/make_view_test_meshes.py` (ASCII polygons, inline base64 strips, appended base64 with
//! 64-bit headers and Int64 cells, appended raw Float64), the models' `<Mesh>` lists, and bad files.

use sinew_model::io::vtp::{model_meshes, parse_vtp, read_vtp, VtpError};
use sinew_model::reference::{opensim_models, opensim_reference};
use std::path::{Path, PathBuf};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/vtp")
}

#[test]
fn reads_every_encoding_of_the_generated_meshes() {
    let expected: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(data().join("expected.json")).unwrap()).unwrap();
    let map = expected.as_object().unwrap();
    assert_eq!(map.len(), 4);
    for (name, e) in map {
        let m = read_vtp(&data().join(name)).unwrap_or_else(|err| panic!("{name}: {err}"));
        assert_eq!(m.vertices.len() as u64, e["vertices"].as_u64().unwrap(), "{name} vertices");
        assert_eq!(m.triangles.len() as u64, e["triangles"].as_u64().unwrap(), "{name} triangles");
        let mut worst = 0.0f64;
        for (got, key) in [(m.vertices[0], "first"), (*m.vertices.last().unwrap(), "last")] {
            for k in 0..3 {
                worst = worst.max((got[k] - e[key][k].as_f64().unwrap()).abs());
            }
        }
        // Float32 files hold the coordinates to float precision (<= 0.3 m, so 3e-8 m).
        println!("{name}: {} vertices, {} triangles, max first/last vertex error {worst:.2e} m", m.vertices.len(), m.triangles.len());
        assert!(worst <= 3e-8, "{name}: vertex error {worst}");
        assert!(m.triangles.iter().flatten().all(|i| (*i as usize) < m.vertices.len()));
    }
}

#[test]
fn lists_the_meshes_of_arm26_and_gait2392() {
    let arm = model_meshes(&opensim_models().join("Models/Arm26/arm26.osim")).unwrap();
    assert_eq!(arm.len(), 36, "arm26 has 36 <Mesh> entries");
    assert!(arm.iter().any(|m| m.body == "r_humerus" && m.mesh_file == "arm_r_humerus.vtp"));
    assert!(arm.iter().any(|m| m.body == "base" && m.mesh_file == "ground_ribs.vtp"));
    let gait = model_meshes(&opensim_models().join("Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim")).unwrap();
    assert!(gait.iter().any(|m| m.body == "femur_r" && m.mesh_file == "femur_r.vtp"), "{:?}", gait.iter().map(|m| (&m.body, &m.mesh_file)).collect::<Vec<_>>());
    assert!(gait.iter().any(|m| m.body == "pelvis" && m.mesh_file == "sacrum.vtp"));
    println!("arm26: {} meshes, gait2392: {} meshes", arm.len(), gait.len());
    // A model of the reference data too (scale factors parsed).
    let r = model_meshes(&opensim_reference().join("arm26/arm26.osim")).unwrap();
    assert!(r.iter().all(|m| m.scale.iter().all(|s| s.is_finite() && *s > 0.0)));
}

fn err_of(text: &str) -> String {
    match parse_vtp(text.as_bytes(), Path::new("bad.vtp")) {
        Ok(m) => panic!("accepted: {m:?}"),
        Err(e) => e.to_string(),
    }
}

const HEAD: &str = "<VTKFile type=\"PolyData\" byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\">\n";

#[test]
fn bad_files_give_typed_errors_with_file_and_line() {
    match read_vtp(Path::new("no/such/mesh.vtp")) {
        Err(VtpError::Io { path, .. }) => assert!(path.ends_with("mesh.vtp")),
        other => panic!("{other:?}"),
    }
    assert!(err_of("<VTKFile><PolyData>").contains("malformed XML"));
    assert!(err_of("<VTKFile type=\"UnstructuredGrid\"/>").contains("not PolyData"));
    let e = err_of("<VTKFile type=\"PolyData\" compressor=\"vtkZLibDataCompressor\"/>");
    assert!(e.contains("bad.vtp:1") && e.contains("compressed"), "{e}");
    let pts = "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0</DataArray></Points>\n";
    let cells = |c: &str, o: &str| {
        format!("<Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">{c}</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">{o}</DataArray></Polys>\n")
    };
    let ok = format!("{HEAD}{pts}{}</Piece></PolyData></VTKFile>", cells("0 1 2", "3"));
    assert_eq!(parse_vtp(ok.as_bytes(), Path::new("ok.vtp")).unwrap().triangles, vec![[0, 1, 2]]);
    let e = err_of(&format!("{HEAD}{pts}{}</Piece></PolyData></VTKFile>", cells("0 1 7", "3")));
    assert!(e.contains("bad.vtp:") && e.contains("point index 7"), "{e}");
    let e = err_of(&format!("{HEAD}{pts}{}</Piece></PolyData></VTKFile>", cells("0 1 2", "9")));
    assert!(e.contains("offset 9"), "{e}");
    let e = err_of(&format!("{HEAD}{}{}</Piece></PolyData></VTKFile>", pts.replace("0 1 0<", "0 x 0<"), cells("0 1 2", "3")));
    assert!(e.contains("'x' is not a number") && e.contains("bad.vtp:4"), "{e}");
    let e = err_of(&format!("{HEAD}{}{}</Piece></PolyData></VTKFile>", pts.replace(" 0 1 0<", "<"), cells("0 1 2", "3")));
    assert!(e.contains("6 values for 3 points"), "{e}");
    let e = err_of(&format!(
        "{HEAD}{}{}</Piece></PolyData></VTKFile>",
        pts.replace("format=\"ascii\">0 0 0 1 0 0 0 1 0", "format=\"binary\">!!!!"),
        cells("0 1 2", "3")
    ));
    assert!(e.contains("not base64"), "{e}");
    let e = err_of(&format!("{HEAD}{}{}</Piece></PolyData></VTKFile>", pts.replace("0 1 0<", "0 NaN 0<"), cells("0 1 2", "3")));
    assert!(e.contains("non-finite"), "{e}");
}
