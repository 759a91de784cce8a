//! Frames of the 3-D view (`sinew view`, the study report's viewer): body poses, muscle paths
//! through their current wrap points, wrap surfaces, and the devices' paths with tension,
//! attachment points and interface forces, per frame of a motion — computed with the same
//! kinematics and path code as the analyses (`sinew_kinematics::{Tree, KinematicsData, path}`),
//! so what is drawn is what was evaluated.
//!
//! File format (`view_frames_<motion>.bin`, read by `sinew_report::viewer`): the 8 bytes
//! `SNWVIEW1`, a `u32` little-endian header length `h` (a multiple of 4), `h` bytes of JSON
//! header (space padded), then Float32 little-endian data. The header gives the layout: `frames`,
//! `bodies` (name, parent index, mass centre and the joint frame origins in the body frame),
//! `paths` (name, capacity), `wraps` (body, shape, dimensions, frame in body as 9 column-major
//! rotation + 3 translation), `scenes` (name, activation section or null, devices: name,
//! capacity, attachment and slot counts, slot anchors) and `sections` (float offsets):
//! - `time`: `frames` values, s;
//! - `poses`: per frame and body, rotation (column-major) then translation (ground, m);
//! - `paths`: per frame and path, the count then `capacity` xyz points (ground, m; unused slots 0);
//! - per scene `activation`: per frame and path, the SO activation (-1 where not a muscle);
//! - per scene device `data`: per frame, tension (N), count, `capacity` xyz path points, the
//!   attachment points (the device's listed points, ground), and per interface slot the force
//!   it applies there (ground, N).
//!
//! Meshes (`view_meshes.bin`, [`write_meshes`]): `SNWMESH1`, header length, JSON header
//! (`meshes`: body, file, vertex and triangle counts and float/index offsets), then Float32
//! vertices in the body frame (scale and offset frame applied) followed by Uint32 triangles.

use crate::device::Device;
use crate::runner::Engine;
use sinew_analyses::motion::States;
use sinew_analyses::so::ActuatorKind;
use sinew_kinematics::path::{PathData, PathSet, PointSource};
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::io::vtp::{read_vtp, MeshRef};
use sinew_model::math::spatial::{Transform, Vec3};
use sinew_model::{Model, WrapShape};
use std::io::Write;
use std::path::Path;

/// A device drawn in a scene: its path per frame, tension and interface forces.
#[derive(Clone, Debug, Default)]
pub struct DeviceTrack {
    /// Device name.
    pub name: String,
    /// Points the path can hold (listed points + 2 per wrap).
    pub capacity: usize,
    /// Number of listed (attachment) points.
    pub attachments: usize,
    /// Interface slots: name and anchor (`("point", k)` for the k-th attachment, `("wrap", w)`
    /// for model wrap object `w`).
    pub slots: Vec<(String, &'static str, usize)>,
    /// Per frame: tension, count, capacity xyz, attachments xyz, slot forces xyz.
    pub data: Vec<f32>,
    /// The attachment points (ground, m) at the first, middle and last frames, in full
    /// precision: written in the header so that a viewer test can check what is drawn.
    pub check: Vec<(usize, Vec<[f64; 3]>)>,
}

/// One scene: no device, or a design's devices, with the SO activations.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Name shown in the viewer.
    pub name: String,
    /// Activation per frame and path (-1 if the path is not an SO muscle), or empty.
    pub activation: Vec<f32>,
    /// Devices.
    pub devices: Vec<DeviceTrack>,
}

/// The frames of a view of one motion.
#[derive(Clone, Debug, Default)]
pub struct ViewFrames {
    /// Title (motion name).
    pub title: String,
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Body names.
    pub body_names: Vec<String>,
    /// Parent body index per body (-1 for ground).
    pub body_parent: Vec<i32>,
    /// Mass centre per body (body frame, m).
    pub body_com: Vec<[f64; 3]>,
    /// Per body, the origins (body frame, m) of the joint frames fixed to it: first its own
    /// joint's child frame (if any), then its children joints' parent frames.
    pub body_joints: Vec<Vec<[f64; 3]>>,
    /// Per frame and body, 9 rotation (column-major) + 3 translation values (ground).
    pub poses: Vec<f32>,
    /// Path names.
    pub path_names: Vec<String>,
    /// Per path, points it can hold.
    pub path_capacity: Vec<usize>,
    /// Per frame and path, count + capacity xyz (ground, m).
    pub paths: Vec<f32>,
    /// Scenes (the first is the model without device).
    pub scenes: Vec<Scene>,
}

fn push_transform(out: &mut Vec<f32>, t: &Transform) {
    for c in 0..3 {
        for r in 0..3 {
            out.push(t.rotation[(r, c)] as f32);
        }
    }
    out.extend(t.translation_m.iter().map(|v| *v as f32));
}

fn push_path(out: &mut Vec<f32>, d: &PathData, cap: usize) {
    let n = d.current.len().min(cap);
    out.push(n as f32);
    for p in &d.current[..n] {
        out.extend(p.in_ground.iter().map(|v| *v as f32));
    }
    out.extend(std::iter::repeat_n(0.0, 3 * (cap - n)));
}

impl ViewFrames {
    /// The model (bodies, muscle paths) at the given `rows` of `states`, without any device.
    pub fn of_model(model: &Model, tree: &Tree, paths: &PathSet, states: &States, rows: &[usize], title: &str) -> ViewFrames {
        let mut kin = KinematicsData::new(tree);
        let mut v = ViewFrames::skeleton(model, paths, title);
        let mut pd: Vec<PathData> = paths.paths.iter().map(|p| PathData::new(p, tree.nu)).collect();
        for &r in rows {
            let q = &states.q[r];
            kin.update_positions(tree, q);
            v.add_frame(model, tree, paths, &kin, q, states.time[r], &mut pd);
        }
        v.scenes.push(Scene { name: "model".into(), ..Default::default() });
        v
    }

    /// A study's motion `mi`: the scene without device and, for design `x`, the scene with its
    /// devices; activations from the engine's static optimization of each.
    pub fn of_study(engine: &Engine, x: Option<&[f64]>, mi: usize) -> ViewFrames {
        let model = &engine.study.model;
        let (tree, paths) = (&engine.tree, &engine.paths);
        let mc = &engine.motions[mi];
        let states = &engine.study.motions[mi].states;
        let mut v = ViewFrames::skeleton(model, paths, &mc.name);
        let mut pd: Vec<PathData> = paths.paths.iter().map(|p| PathData::new(p, tree.nu)).collect();
        for (fi, fr) in mc.frames.iter().enumerate() {
            v.add_frame(model, tree, paths, &mc.kin[fi], &states.q[fr.row], fr.time, &mut pd);
        }
        let mut scenes = vec![("no device".to_string(), Vec::new())];
        if let Some(x) = x {
            scenes.push(("best design".to_string(), engine.study.devices_at(tree, x)));
        }
        for (name, devices) in scenes {
            let scene = v.scene(engine, mi, name, &devices);
            v.scenes.push(scene);
        }
        v
    }

    fn skeleton(model: &Model, paths: &PathSet, title: &str) -> ViewFrames {
        let nb = model.bodies.len();
        let mut joints: Vec<Vec<[f64; 3]>> = vec![Vec::new(); nb];
        let mut parent = vec![-1; nb];
        for j in &model.joints {
            let c = j.child.idx();
            parent[c] = j.parent.idx() as i32;
            joints[c].insert(0, j.child_frame.translation_m.into());
        }
        for j in &model.joints {
            joints[j.parent.idx()].push(j.parent_frame.translation_m.into());
        }
        let path_names = paths.force.iter().map(|f| model.forces[f.idx()].name.clone()).collect();
        ViewFrames {
            title: title.to_string(),
            body_names: model.bodies.iter().map(|b| b.name.clone()).collect(),
            body_parent: parent,
            body_com: model.bodies.iter().map(|b| b.mass_center_m.into()).collect(),
            body_joints: joints,
            path_names,
            path_capacity: paths.paths.iter().map(|p| p.capacity()).collect(),
            ..Default::default()
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn add_frame(&mut self, model: &Model, tree: &Tree, paths: &PathSet, kin: &KinematicsData, q: &[f64], time: f64, pd: &mut [PathData]) {
        self.time.push(time);
        for b in 0..model.bodies.len() {
            push_transform(&mut self.poses, &kin.node_pose[tree.body_node[b].idx()]);
        }
        for (k, p) in paths.paths.iter().enumerate() {
            pd[k].compute_geometry(model, p, kin, q);
            push_path(&mut self.paths, &pd[k], self.path_capacity[k]);
        }
    }

    fn scene(&self, engine: &Engine, mi: usize, name: String, devices: &[Device]) -> Scene {
        let model = &engine.study.model;
        let tree = &engine.tree;
        let mc = &engine.motions[mi];
        let states = &engine.study.motions[mi].states;
        let eval = engine.evaluate_motion(devices, mi, true);
        let series = eval.series.unwrap_or_default();
        let np = self.path_names.len();
        let mut activation = vec![-1.0f32; mc.frames.len() * np];
        for (fi, controls) in series.controls.iter().enumerate() {
            for (j, a) in engine.actuators.iter().enumerate() {
                if let ActuatorKind::Muscle { path, .. } = a.kind {
                    activation[fi * np + path] = controls.get(j).copied().unwrap_or(-1.0) as f32;
                }
            }
        }
        let mut tracks = Vec::new();
        for (di, d) in devices.iter().enumerate() {
            let Some(path) = d.path() else { continue };
            let slots_named = engine.interface_slots(di);
            let np_listed = path.points.len();
            let slots: Vec<(String, &'static str, usize)> = slots_named
                .iter()
                .enumerate()
                .map(|(k, (n, _))| {
                    if k < np_listed {
                        (n.clone(), "point", k)
                    } else {
                        let wname = n.strip_prefix("wrap_").unwrap_or(n);
                        (n.clone(), "wrap", model.wrap_objects.iter().position(|w| w.name == wname).unwrap_or(usize::MAX))
                    }
                })
                .collect();
            let cap = path.capacity();
            let mut data = d.scratch(tree.nu).path.unwrap_or_else(|| PathData::new(path, tree.nu));
            let mut out = Vec::new();
            let mut check = Vec::new();
            let nf = mc.frames.len();
            let check_frames = [0, nf / 2, nf.saturating_sub(1)];
            for (fi, fr) in mc.frames.iter().enumerate() {
                let q = &states.q[fr.row];
                data.compute_geometry(model, path, &mc.kin[fi], q);
                let tension = series.device.get(fi).and_then(|dv| dv.get(di)).map(|f| f[0]).unwrap_or(0.0);
                out.push(tension as f32);
                let n = data.current.len().min(cap);
                out.push(n as f32);
                for p in &data.current[..n] {
                    out.extend(p.in_ground.iter().map(|v| *v as f32));
                }
                out.extend(std::iter::repeat_n(0.0, 3 * (cap - n)));
                // Attachments: the listed points in ground (also when a conditional one is off).
                for (i, p) in path.points.iter().enumerate() {
                    let g = data.current.iter().find(|c| c.source == PointSource::Point(i)).map(|c| c.in_ground).unwrap_or_else(|| match &p.kind {
                        sinew_model::PathPointKind::Fixed { location_m } | sinew_model::PathPointKind::Conditional { location_m, .. } => {
                            mc.kin[fi].station_in_ground(p.node, location_m)
                        }
                        sinew_model::PathPointKind::Moving { .. } => Vec3::zeros(),
                    });
                    out.extend(g.iter().map(|v| *v as f32));
                    if check_frames.contains(&fi) {
                        if i == 0 {
                            check.push((fi, Vec::new()));
                        }
                        if let Some(c) = check.last_mut() {
                            c.1.push(g.into());
                        }
                    }
                }
                for k in 0..slots.len() {
                    let f = series.interfaces.get(fi).and_then(|dv| dv.get(di)).and_then(|s| s.get(k)).copied().unwrap_or([0.0; 3]);
                    out.extend(f.iter().map(|v| *v as f32));
                }
            }
            tracks.push(DeviceTrack { name: d.name().to_string(), capacity: cap, attachments: np_listed, slots, data: out, check });
        }
        Scene { name, activation: if series.controls.is_empty() { Vec::new() } else { activation }, devices: tracks }
    }

    /// Writes the frames in the format of the module docs, with the model's wrap surfaces.
    pub fn write(&self, model: &Model, w: &mut dyn Write) -> std::io::Result<()> {
        let mut data: Vec<f32> = Vec::new();
        let mut section = |v: &[f32]| {
            let off = data.len();
            data.extend_from_slice(v);
            off
        };
        let time: Vec<f32> = self.time.iter().map(|t| *t as f32).collect();
        let s_time = section(&time);
        let s_poses = section(&self.poses);
        let s_paths = section(&self.paths);
        let mut scenes = Vec::new();
        for sc in &self.scenes {
            let act = (!sc.activation.is_empty()).then(|| section(&sc.activation));
            let devs: Vec<_> = sc
                .devices
                .iter()
                .map(|d| {
                    let off = section(&d.data);
                    serde_json::json!({
                        "name": d.name, "capacity": d.capacity, "attachments": d.attachments,
                        "slots": d.slots.iter().map(|(n, k, i)| serde_json::json!({"name": n, "anchor": k, "index": if *i == usize::MAX { -1 } else { *i as i64 }})).collect::<Vec<_>>(),
                        "data": off,
                        "stride": 2 + 3 * d.capacity + 3 * d.attachments + 3 * d.slots.len(),
                        "check": d.check.iter().map(|(f, a)| serde_json::json!({"frame": f, "attachments": a})).collect::<Vec<_>>(),
                    })
                })
                .collect();
            scenes.push(serde_json::json!({"name": sc.name, "activation": act, "devices": devs}));
        }
        let wraps: Vec<_> = model
            .wrap_objects
            .iter()
            .map(|wo| {
                let (shape, dims) = match wo.shape {
                    WrapShape::Cylinder { radius_m, length_m } => ("cylinder", vec![radius_m, length_m]),
                    WrapShape::Sphere { radius_m } => ("sphere", vec![radius_m]),
                    WrapShape::Ellipsoid { dimensions_m } => ("ellipsoid", dimensions_m.iter().copied().collect()),
                    WrapShape::Torus { inner_radius_m, outer_radius_m } => ("torus", vec![inner_radius_m, outer_radius_m]),
                };
                let mut frame = Vec::new();
                push_transform(&mut frame, &wo.frame_in_body);
                serde_json::json!({"name": wo.name, "body": wo.body.idx(), "shape": shape, "dims": dims, "frame": frame, "active": wo.active})
            })
            .collect();
        let bodies: Vec<_> = (0..self.body_names.len())
            .map(|b| serde_json::json!({"name": self.body_names[b], "parent": self.body_parent[b], "com": self.body_com[b], "joints": self.body_joints[b]}))
            .collect();
        let header = serde_json::json!({
            "version": 1,
            "title": self.title,
            "frames": self.time.len(),
            "bodies": bodies,
            "paths": self.path_names.iter().zip(&self.path_capacity).map(|(n, c)| serde_json::json!({"name": n, "capacity": c})).collect::<Vec<_>>(),
            "path_stride": self.path_capacity.iter().map(|c| 1 + 3 * c).sum::<usize>(),
            "wraps": wraps,
            "scenes": scenes,
            "sections": {"time": s_time, "poses": s_poses, "paths": s_paths},
        });
        write_blob(b"SNWVIEW1", &header, &data, &[], w)
    }

    /// [`Self::write`] into bytes.
    pub fn to_bytes(&self, model: &Model) -> Vec<u8> {
        let mut b = Vec::new();
        self.write(model, &mut b).expect("writing to memory");
        b
    }
}

fn write_blob(magic: &[u8; 8], header: &serde_json::Value, floats: &[f32], ints: &[u32], w: &mut dyn Write) -> std::io::Result<()> {
    let mut h = serde_json::to_vec(header).map_err(std::io::Error::other)?;
    while h.len() % 4 != 0 {
        h.push(b' ');
    }
    w.write_all(magic)?;
    w.write_all(&(h.len() as u32).to_le_bytes())?;
    w.write_all(&h)?;
    let mut buf = Vec::with_capacity(4 * (floats.len() + ints.len()));
    for f in floats {
        buf.extend_from_slice(&f.to_le_bytes());
    }
    for i in ints {
        buf.extend_from_slice(&i.to_le_bytes());
    }
    w.write_all(&buf)
}

/// Reads the model's `<Mesh>` files from `dir` and writes them (in their bodies' frames) in the
/// mesh format of the module docs. Returns the files that could not be used (missing or
/// unreadable, with the reason), which are left out.
pub fn write_meshes(model: &Model, meshes: &[MeshRef], dir: &Path, w: &mut dyn Write) -> std::io::Result<Vec<String>> {
    let mut verts: Vec<f32> = Vec::new();
    let mut tris: Vec<u32> = Vec::new();
    let mut list = Vec::new();
    let mut skipped = Vec::new();
    for m in meshes {
        let Some(body) = model.bodies.iter().position(|b| b.name == m.body) else {
            skipped.push(format!("{}: no body '{}' in the model", m.mesh_file, m.body));
            continue;
        };
        let path = dir.join(&m.mesh_file);
        let mesh = match read_vtp(&path) {
            Ok(x) => x,
            Err(e) => {
                skipped.push(e.to_string());
                continue;
            }
        };
        let (v0, t0) = (verts.len(), tris.len());
        for v in &mesh.vertices {
            let p = m.frame_in_body.apply(&Vec3::new(v[0] * m.scale[0], v[1] * m.scale[1], v[2] * m.scale[2]));
            verts.extend(p.iter().map(|x| *x as f32));
        }
        for t in &mesh.triangles {
            tris.extend_from_slice(t);
        }
        list.push(serde_json::json!({
            "body": body, "body_name": m.body, "file": m.mesh_file,
            "vertex_offset": v0, "vertex_count": mesh.vertices.len(), "triangle_offset": t0, "triangle_count": mesh.triangles.len(),
        }));
    }
    let header = serde_json::json!({"version": 1, "meshes": list, "float_count": verts.len()});
    write_blob(b"SNWMESH1", &header, &verts, &tris, w)?;
    Ok(skipped)
}

/// The mesh folder OpenSim would look in beside a model file: `Geometry/` next to it, if it exists.
pub fn geometry_dir_beside(model_file: &Path) -> Option<std::path::PathBuf> {
    let d = model_file.parent()?.join("Geometry");
    d.is_dir().then_some(d)
}
