//! The 3-D view's frames (`sinew_design::view_frames`) against the engine: body poses equal the
//! kinematics of every frame, muscle paths equal the path code's current points, the device's
//! path starts and ends at its attachment points (the listed points' stations in ground, also
//! exported in full precision in the header), tensions equal the evaluated series; the mesh
//! file holds the generated `.vtp` meshes (`scripts/make_view_test_meshes.py`) in body frames.

use sinew_design::runner::Engine;
use sinew_design::study::Study;
use sinew_design::view_frames::{write_meshes, ViewFrames};
use sinew_kinematics::path::PathData;
use sinew_model::io::vtp::{model_meshes, read_vtp};
use sinew_model::math::spatial::Vec3;
use sinew_model::reference::opensim_models;
use std::path::Path;

fn workspace() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// Header JSON and the Float32 data of a view blob.
fn split(bytes: &[u8], magic: &[u8; 8]) -> (serde_json::Value, Vec<f32>, Vec<u8>) {
    assert_eq!(&bytes[..8], magic);
    let h = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
    assert_eq!(h % 4, 0);
    let header: serde_json::Value = serde_json::from_slice(&bytes[12..12 + h]).unwrap();
    let rest = bytes[12 + h..].to_vec();
    let floats = rest.chunks(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect();
    (header, floats, rest)
}

fn close(a: f32, b: f64) -> bool {
    (a as f64 - b).abs() <= 1e-6 * (1.0 + b.abs())
}

#[test]
fn frames_follow_the_engine() {
    let study = Study::load(&workspace().join("examples/studies/elbow_cable_grid.toml")).unwrap();
    let engine = Engine::new(study).unwrap();
    let x: Vec<f64> = engine.study.variables.iter().map(|v| 0.5 * (v.lower + v.upper)).collect();
    let view = ViewFrames::of_study(&engine, Some(&x), 0);
    let bytes = view.to_bytes(&engine.study.model);
    let (h, d, _) = split(&bytes, b"SNWVIEW1");
    let model = &engine.study.model;
    let mc = &engine.motions[0];
    let nf = mc.frames.len();
    let nb = model.bodies.len();
    assert_eq!(h["frames"].as_u64().unwrap() as usize, nf);
    assert_eq!(h["bodies"].as_array().unwrap().len(), nb);
    println!("{nf} frames, {nb} bodies, {} paths, {} bytes", engine.paths.paths.len(), bytes.len());

    // Body poses.
    let poses = h["sections"]["poses"].as_u64().unwrap() as usize;
    let mut worst = 0.0f64;
    for fi in 0..nf {
        for b in 0..nb {
            let t = &mc.kin[fi].node_pose[engine.tree.body_node[b].idx()];
            let o = poses + (fi * nb + b) * 12;
            for k in 0..3 {
                worst = worst.max((d[o + 9 + k] as f64 - t.translation_m[k]).abs());
                for r in 0..3 {
                    worst = worst.max((d[o + 3 * k + r] as f64 - t.rotation[(r, k)]).abs());
                }
            }
        }
    }
    println!("pose max |difference| {worst:.2e}");
    assert!(worst < 1e-6, "poses differ by {worst}");

    // Muscle paths at the last frame, from a fresh sequential pass of the path code.
    let states = &engine.study.motions[0].states;
    let mut pd: Vec<PathData> = engine.paths.paths.iter().map(|p| PathData::new(p, engine.tree.nu)).collect();
    for (fi, fr) in mc.frames.iter().enumerate() {
        for (k, p) in engine.paths.paths.iter().enumerate() {
            pd[k].compute_geometry(model, p, &mc.kin[fi], &states.q[fr.row]);
        }
    }
    let stride = h["path_stride"].as_u64().unwrap() as usize;
    let mut o = h["sections"]["paths"].as_u64().unwrap() as usize + (nf - 1) * stride;
    for (k, p) in engine.paths.paths.iter().enumerate() {
        let n = d[o] as usize;
        assert_eq!(n, pd[k].current.len(), "path {k} point count");
        for (i, c) in pd[k].current.iter().enumerate() {
            for a in 0..3 {
                assert!(close(d[o + 1 + 3 * i + a], c.in_ground[a]), "path {k} point {i}");
            }
        }
        o += 1 + 3 * p.capacity();
    }

    // The device: endpoints = attachment points = the listed points' stations in ground.
    let scenes = h["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 2);
    assert!(scenes[0]["devices"].as_array().unwrap().is_empty());
    let dev = &scenes[1]["devices"][0];
    let devices = engine.study.devices_at(&engine.tree, &x);
    let path = devices[0].path().expect("cable path");
    let (cap, na, ds) = (dev["capacity"].as_u64().unwrap() as usize, dev["attachments"].as_u64().unwrap() as usize, dev["stride"].as_u64().unwrap() as usize);
    assert_eq!(na, path.points.len());
    let eval = engine.evaluate_motion(&devices, 0, true);
    let series = eval.series.unwrap();
    let base = dev["data"].as_u64().unwrap() as usize;
    let mut worst = 0.0f64;
    for fi in 0..nf {
        let o = base + fi * ds;
        assert!(close(d[o], series.device[fi][0][0]), "tension at frame {fi}: {} vs {}", d[o], series.device[fi][0][0]);
        let n = d[o + 1] as usize;
        assert!(n >= 2 && n <= cap);
        for (i, p) in path.points.iter().enumerate() {
            let sinew_model::PathPointKind::Fixed { location_m } = &p.kind else { panic!("device points are fixed") };
            let g: Vec3 = mc.kin[fi].station_in_ground(p.node, location_m);
            for a in 0..3 {
                worst = worst.max((d[o + 2 + 3 * cap + 3 * i + a] as f64 - g[a]).abs());
            }
            if i == 0 || i + 1 == na {
                let at = if i == 0 { 0 } else { n - 1 };
                for a in 0..3 {
                    assert_eq!(d[o + 2 + 3 * at + a], g[a] as f32, "frame {fi}: device path end {i} is not its attachment");
                }
            }
        }
    }
    println!("attachment max |difference| {worst:.2e} m (float32)");
    assert!(worst < 1e-6);
    let checks = dev["check"].as_array().unwrap();
    assert_eq!(checks.len(), 3);
    for c in checks {
        let fi = c["frame"].as_u64().unwrap() as usize;
        for (i, p) in path.points.iter().enumerate() {
            let sinew_model::PathPointKind::Fixed { location_m } = &p.kind else { unreachable!() };
            let g = mc.kin[fi].station_in_ground(p.node, location_m);
            for a in 0..3 {
                // Written exactly (shortest round-trip text); serde_json's default parser may
                // miss by an ulp, so compare to 4 ulps.
                let v = c["attachments"][i][a].as_f64().unwrap();
                assert!((v - g[a]).abs() <= 4.0 * f64::EPSILON * g[a].abs().max(1e-300), "check point {i} at frame {fi}: {v} vs {}", g[a]);
            }
        }
    }
}

#[test]
fn mesh_file_holds_the_generated_meshes_in_body_frames() {
    let osim = opensim_models().join("Models/Arm26/arm26.osim");
    let model = sinew_model::io::osim::load_osim(&osim).unwrap();
    let refs = model_meshes(&osim).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-model/tests/data/vtp");
    let mut bytes = Vec::new();
    let skipped = write_meshes(&model, &refs, &dir, &mut bytes).unwrap();
    assert_eq!(skipped.len(), refs.len() - 4, "{skipped:?}");
    assert!(skipped.iter().all(|s| s.contains(".vtp") && s.contains("cannot read")), "{skipped:?}");
    let (h, d, raw) = split(&bytes, b"SNWMESH1");
    let meshes = h["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), 4);
    let nfloat = h["float_count"].as_u64().unwrap() as usize;
    for m in meshes {
        let file = m["file"].as_str().unwrap();
        let mesh = read_vtp(&dir.join(file)).unwrap();
        let r = refs.iter().find(|r| r.mesh_file == file).unwrap();
        let v0 = m["vertex_offset"].as_u64().unwrap() as usize;
        assert_eq!(m["vertex_count"].as_u64().unwrap() as usize, mesh.vertices.len());
        assert_eq!(m["body_name"].as_str().unwrap(), r.body);
        let p = r.frame_in_body.apply(&Vec3::new(mesh.vertices[0][0] * r.scale[0], mesh.vertices[0][1] * r.scale[1], mesh.vertices[0][2] * r.scale[2]));
        for a in 0..3 {
            assert!(close(d[v0 + a], p[a]), "{file} vertex 0");
        }
        let t0 = m["triangle_offset"].as_u64().unwrap() as usize;
        let i = 4 * (nfloat + t0);
        assert_eq!(u32::from_le_bytes(raw[i..i + 4].try_into().unwrap()), mesh.triangles[0][0]);
    }
}
