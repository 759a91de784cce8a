//! Muscle and device paths: the current (wrapped) path, its length, lengthening speed,
//! and the generalized force of a unit tension (OpenSim `GeometryPath`, primer section 2).
//!
//! [`PathSet`] is compiled once per model (immutable); [`PathData`] holds one path's
//! per-thread scratch and results.

use crate::forward::KinematicsData;
use crate::tree::{NodeId, Tree};
use sinew_model::math::function::Function;
use sinew_model::math::spatial::{Transform, Vec3};
use sinew_model::{ForceId, GeometryPath, Model, PathPointKind, Quadrant, WrapMethod, WrapShape};
use sinew_wrap::{wrap_segment, WrapMemory, WrapStatus};

/// A path point resolved to a tree node.
#[derive(Clone, Debug)]
pub struct CompiledPoint {
    /// Node carrying the point.
    pub node: NodeId,
    /// Kind and location (in the node frame).
    pub kind: PathPointKind,
}

/// A path wrap resolved to its surface and node.
#[derive(Clone, Debug)]
pub struct CompiledWrap {
    /// Node carrying the surface.
    pub node: NodeId,
    /// Surface frame in the node frame.
    pub frame_in_node: Transform,
    /// Shape.
    pub shape: WrapShape,
    /// Side restriction.
    pub quadrant: Quadrant,
    /// Ellipsoid method.
    pub method: WrapMethod,
    /// First and last candidate point (0-based, inclusive) in the full point list.
    pub range: (usize, usize),
    /// Inactive surfaces are skipped.
    pub active: bool,
}

/// One compiled path.
#[derive(Clone, Debug)]
pub struct CompiledPath {
    /// Points in order.
    pub points: Vec<CompiledPoint>,
    /// Wraps in order.
    pub wraps: Vec<CompiledWrap>,
}

impl CompiledPath {
    /// Compiles a geometry path of a model.
    pub fn new(model: &Model, tree: &Tree, path: &GeometryPath) -> CompiledPath {
        let points = path.points.iter().map(|p| CompiledPoint { node: tree.node_of(p.body), kind: p.kind.clone() }).collect();
        let n = path.points.len();
        let wraps = path
            .wraps
            .iter()
            .map(|w| {
                let wo = &model.wrap_objects[w.wrap.idx()];
                let start = if w.range[0] < 1 { 0 } else { (w.range[0] - 1) as usize };
                let end = if w.range[1] < 1 { n - 1 } else { ((w.range[1] - 1) as usize).min(n - 1) };
                CompiledWrap {
                    node: tree.node_of(wo.body),
                    frame_in_node: wo.frame_in_body,
                    shape: wo.shape,
                    quadrant: wo.quadrant,
                    method: w.method,
                    range: (start, end),
                    active: wo.active,
                }
            })
            .collect();
        CompiledPath { points, wraps }
    }

    /// Number of points the current path can hold.
    pub fn capacity(&self) -> usize {
        self.points.len() + 2 * self.wraps.len()
    }
}

/// Every path-based force of a model, compiled.
#[derive(Clone, Debug)]
pub struct PathSet {
    /// The force each path belongs to.
    pub force: Vec<ForceId>,
    /// Compiled paths, same order as `force`.
    pub paths: Vec<CompiledPath>,
}

impl PathSet {
    /// Compiles the paths of every path-based force (muscles, springs, path actuators) that applies force.
    pub fn new(model: &Model, tree: &Tree) -> PathSet {
        let force: Vec<ForceId> = model.path_forces().collect();
        let paths = force.iter().map(|f| CompiledPath::new(model, tree, model.forces[f.idx()].kind.path().expect("path force"))).collect();
        PathSet { force, paths }
    }
    /// Index of a force's path in this set.
    pub fn index_of(&self, f: ForceId) -> Option<usize> {
        self.force.iter().position(|x| *x == f)
    }
}

/// Origin of a point of the current path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointSource {
    /// A point of the path's point list.
    Point(usize),
    /// First (`false`) or second (`true`) tangent point of path wrap `w`.
    Wrap(usize, bool),
}

/// A point of the current path.
#[derive(Clone, Copy, Debug)]
pub struct CurrentPoint {
    /// Where it comes from.
    pub source: PointSource,
    /// Node it is fixed to.
    pub node: NodeId,
    /// Location in the node frame, m.
    pub in_node: Vec3,
    /// Location in ground, m: the node pose applied to [`Self::in_node`]. This is where
    /// path forces act and velocities are taken (OpenSim's `getLocation` on the parent frame).
    pub in_ground: Vec3,
    /// OpenSim's `Point::getLocationInGround`, used for the segment lengths and
    /// directions, m. Equal to [`Self::in_ground`] except for a tangent point whose
    /// location changed after its first ground evaluation during the path computation:
    /// OpenSim caches that value (Stage::Position) and `PathWrapPoint::setLocation`
    /// does not invalidate it, so it stays frozen (see `PathData::apply_wraps`).
    pub cached_ground: Vec3,
}

/// A point force of a unit tension on the path.
#[derive(Clone, Copy, Debug)]
pub struct UnitPointForce {
    /// Node the force acts on.
    pub node: NodeId,
    /// Application point in ground, m.
    pub point: Vec3,
    /// Force in ground per newton of tension.
    pub force: Vec3,
}

/// Per-thread scratch and results of one path.
#[derive(Clone, Debug)]
pub struct PathData {
    /// The current path (active points plus tangent points).
    pub current: Vec<CurrentPoint>,
    /// On-surface length of each wrap (valid while its points are in `current`), m.
    pub wrap_length: Vec<f64>,
    /// OpenSim's per-wrap memory.
    pub wrap_memory: Vec<WrapMemory>,
    /// Path length, m.
    pub length_m: f64,
    /// Lengthening speed, m/s (after [`PathData::compute_speed`]).
    pub lengthening_speed_mps: f64,
    /// Point forces of a unit tension (after [`PathData::compute_forces`]).
    pub unit_forces: Vec<UnitPointForce>,
    /// Generalized forces on coordinates of moving path points per unit tension: (mobility, value).
    pub unit_mobility_forces: Vec<(usize, f64)>,
    /// Generalized force per unit tension, = -dL/du under exact tangency (length nu).
    pub unit_generalized_force: Vec<f64>,
    order: Vec<usize>,
    result: Vec<WrapStatus>,
    /// OpenSim's ground-location cache of each wrap's two tangent points (see
    /// [`CurrentPoint::cached_ground`]); cleared at the start of every path computation.
    ground_cache: Vec<[Option<Vec3>; 2]>,
}

/// Activity of a conditional point, as OpenSim tests it.
#[inline]
fn conditional_active(q: f64, range: [f64; 2]) -> bool {
    range[0] - 1e-5 <= q && q <= range[1] + 1e-5
}

fn moving_location(functions: &[Function; 3], x: f64) -> Vec3 {
    Vec3::new(functions[0].eval(x).value, functions[1].eval(x).value, functions[2].eval(x).value)
}

fn moving_derivative(functions: &[Function; 3], x: f64) -> Vec3 {
    Vec3::new(functions[0].eval(x).d1, functions[1].eval(x).d1, functions[2].eval(x).d1)
}

impl PathData {
    /// Buffers for a compiled path.
    pub fn new(path: &CompiledPath, nu: usize) -> Self {
        let cap = path.capacity();
        let nw = path.wraps.len();
        PathData {
            current: Vec::with_capacity(cap),
            wrap_length: vec![0.0; nw],
            wrap_memory: vec![WrapMemory::default(); nw],
            length_m: 0.0,
            lengthening_speed_mps: 0.0,
            unit_forces: Vec::with_capacity(2 * cap),
            unit_mobility_forces: Vec::with_capacity(2 * cap),
            unit_generalized_force: vec![0.0; nu],
            order: (0..nw).collect(),
            result: vec![WrapStatus::NoWrap; nw],
            ground_cache: vec![[None; 2]; nw],
        }
    }

    /// Makes `self` an exact copy of `other` (buffers of the same path), reusing its
    /// allocations: after the first copy nothing allocates. A design study replays a path's
    /// per-frame results with it when a design's path geometry repeats (see the design runner).
    pub fn copy_from(&mut self, other: &PathData) {
        self.current.clone_from(&other.current);
        self.wrap_length.clone_from(&other.wrap_length);
        self.wrap_memory.clone_from(&other.wrap_memory);
        self.length_m = other.length_m;
        self.lengthening_speed_mps = other.lengthening_speed_mps;
        self.unit_forces.clone_from(&other.unit_forces);
        self.unit_mobility_forces.clone_from(&other.unit_mobility_forces);
        self.unit_generalized_force.clone_from(&other.unit_generalized_force);
        self.order.clone_from(&other.order);
        self.result.clone_from(&other.result);
        self.ground_cache.clone_from(&other.ground_cache);
    }

    /// Copies the results of `other` (buffers of the same path): the current path, wrap lengths,
    /// length, lengthening speed and unit forces, not the wrap memory nor the path builder's
    /// scratch, so a later `compute_geometry` on `self` starts from `self`'s own wrap memory.
    /// Allocation-free after the first copy.
    pub fn copy_results_from(&mut self, other: &PathData) {
        self.current.clone_from(&other.current);
        self.wrap_length.clone_from(&other.wrap_length);
        self.length_m = other.length_m;
        self.lengthening_speed_mps = other.lengthening_speed_mps;
        self.unit_forces.clone_from(&other.unit_forces);
        self.unit_mobility_forces.clone_from(&other.unit_mobility_forces);
        self.unit_generalized_force.clone_from(&other.unit_generalized_force);
    }

    fn point_is_active(p: &CompiledPoint, q: &[f64]) -> bool {
        match &p.kind {
            PathPointKind::Conditional { coord, range, .. } => conditional_active(q[coord.idx()], *range),
            _ => true,
        }
    }

    fn point_in_node(p: &CompiledPoint, model: &Model, q: &[f64]) -> Vec3 {
        match &p.kind {
            PathPointKind::Fixed { location_m } | PathPointKind::Conditional { location_m, .. } => *location_m,
            PathPointKind::Moving { coord, functions, frame_in_body } => {
                let c = &model.coordinates[coord.idx()];
                let x = q[coord.idx()].clamp(c.range[0], c.range[1]);
                frame_in_body.apply(&moving_location(functions, x))
            }
        }
    }

    /// Builds the current path and its length for coordinates `q` (needs
    /// [`KinematicsData::update_positions`] for the same `q`).
    pub fn compute_geometry(&mut self, model: &Model, path: &CompiledPath, kin: &KinematicsData, q: &[f64]) {
        self.current.clear();
        for (i, p) in path.points.iter().enumerate() {
            if Self::point_is_active(p, q) {
                let loc = Self::point_in_node(p, model, q);
                let g = kin.station_in_ground(p.node, &loc);
                self.current.push(CurrentPoint { source: PointSource::Point(i), node: p.node, in_node: loc, in_ground: g, cached_ground: g });
            }
        }
        for c in self.ground_cache.iter_mut() {
            *c = [None; 2];
        }
        self.apply_wraps(path, kin, q);
        self.length_m = self.current_length();
    }

    /// OpenSim's `getLocationInGround` of current point `j`: a tangent point's first
    /// evaluation (its location at that moment) is cached for the rest of the path
    /// computation, later moves of the tangent point do not change it.
    fn cached_ground(&mut self, j: usize) -> Vec3 {
        let p = &mut self.current[j];
        if let PointSource::Wrap(w, second) = p.source {
            let g = *self.ground_cache[w][second as usize].get_or_insert(p.in_ground);
            p.cached_ground = g;
        }
        p.cached_ground
    }

    /// OpenSim's `calcLengthAfterPathComputation`: straight segments between the
    /// (cached) ground locations, plus the on-surface length of each wrap.
    fn current_length(&mut self) -> f64 {
        let mut len = 0.0;
        if self.current.is_empty() {
            return len;
        }
        let mut g0 = self.cached_ground(0);
        for j in 1..self.current.len() {
            let g1 = self.cached_ground(j);
            match (self.current[j - 1].source, self.current[j].source) {
                (PointSource::Wrap(a, false), PointSource::Wrap(b, true)) if a == b => len += self.wrap_length[a],
                _ => len += (g0 - g1).norm(),
            }
            g0 = g1;
        }
        len
    }

    fn remove_wrap_points(&mut self, w: usize) {
        if let Some(j) = self.current.iter().position(|p| p.source == PointSource::Wrap(w, false)) {
            self.current.remove(j);
            self.current.remove(j);
        }
    }

    /// OpenSim's `GeometryPath::applyWrapObjects`.
    ///
    /// The wrap calls take the segment ends from their current body-frame locations
    /// (`getLocation`), but every length (the convergence test, `calcPathLengthChange`,
    /// the final length) uses `Point::getLocationInGround`, which OpenSim caches at
    /// Stage::Position. `PathWrapPoint::setLocation` does not invalidate that cache, so
    /// a tangent point keeps the ground location of its first evaluation in this
    /// computation (usually the first pass) while the iteration moves it and updates
    /// its wrap length. With two or more wraps that interact (e.g. `med_gas_r` of the
    /// gait model, a 5.6 mm effect) this changes both the converged path and its
    /// length; we reproduce it with `ground_cache` / [`CurrentPoint::cached_ground`].
    fn apply_wraps(&mut self, path: &CompiledPath, kin: &KinematicsData, q: &[f64]) {
        let nw = path.wraps.len();
        if nw == 0 {
            return;
        }
        for (i, o) in self.order.iter_mut().enumerate() {
            *o = i;
        }
        let single = nw == 1;
        let max_iter = if nw < 2 { 1 } else { 8 };
        let mut last_length = f64::INFINITY;
        for kk in 0..max_iter {
            for i in 0..nw {
                self.result[i] = WrapStatus::NoWrap;
                let wi = self.order[i];
                let w = &path.wraps[wi];
                self.remove_wrap_points(wi);
                if !w.active {
                    continue;
                }
                // First and last active point of the range, and their places in the current path.
                let Some(jf) = (w.range.0..=w.range.1).find(|&j| Self::point_is_active(&path.points[j], q)) else { return };
                let Some(jr) = (w.range.0..=w.range.1).rev().find(|&j| Self::point_is_active(&path.points[j], q)) else { return };
                let start = self.current.iter().position(|p| p.source == PointSource::Point(jf));
                let end = self.current.iter().position(|p| p.source == PointSource::Point(jr));
                let (Some(start), Some(end)) = (start, end) else { return };
                let x_gw = kin.node_pose[w.node.idx()].compose(&w.frame_in_node);
                let mut best: Option<(usize, Vec3, Vec3, f64)> = None;
                let mut min_change = f64::INFINITY;
                for pt1 in start..end {
                    let (a, b) = (self.current[pt1], self.current[pt1 + 1]);
                    if let (PointSource::Wrap(wa, _), PointSource::Wrap(wb, _)) = (a.source, b.source) {
                        if wa == wb {
                            continue;
                        }
                    }
                    let p1 = x_gw.apply_inverse(&a.in_ground);
                    let p2 = x_gw.apply_inverse(&b.in_ground);
                    let r = wrap_segment(&w.shape, w.quadrant, w.method, &p1, &p2, single, &mut self.wrap_memory[wi]);
                    self.result[i] = r.status;
                    match r.status {
                        WrapStatus::MandatoryWrap => {
                            best = Some((pt1 + 1, r.r1, r.r2, r.length_m));
                            break;
                        }
                        WrapStatus::Wrapped => {
                            // OpenSim's calcPathLengthChange, on the cached ground locations of the
                            // segment ends (this is also what first caches them).
                            let g1 = self.cached_ground(pt1);
                            let g2 = self.cached_ground(pt1 + 1);
                            let straight = (g1 - g2).norm();
                            let change = (g1 - x_gw.apply(&r.r1)).norm() + r.length_m + (g2 - x_gw.apply(&r.r2)).norm() - straight;
                            if change < min_change {
                                min_change = change;
                                best = Some((pt1 + 1, r.r1, r.r2, r.length_m));
                            }
                        }
                        _ => {}
                    }
                }
                if let Some((at, r1, r2, len)) = best {
                    let in_node1 = w.frame_in_node.apply(&r1);
                    let in_node2 = w.frame_in_node.apply(&r2);
                    self.wrap_length[wi] = len;
                    let (g1, g2) = (x_gw.apply(&r1), x_gw.apply(&r2));
                    let c1 = self.ground_cache[wi][0].unwrap_or(g1);
                    let c2 = self.ground_cache[wi][1].unwrap_or(g2);
                    self.current
                        .insert(at, CurrentPoint { source: PointSource::Wrap(wi, false), node: w.node, in_node: in_node1, in_ground: g1, cached_ground: c1 });
                    self.current.insert(
                        at + 1,
                        CurrentPoint { source: PointSource::Wrap(wi, true), node: w.node, in_node: in_node2, in_ground: g2, cached_ground: c2 },
                    );
                }
            }
            let length = self.current_length();
            if (length - last_length).abs() < 0.0005 {
                break;
            }
            last_length = length;
            if kk == 0 && nw > 1 && self.result[0] == WrapStatus::NoWrap && self.result[1] == WrapStatus::InsideRadius {
                self.order[0] = 1;
                self.order[1] = 0;
                self.remove_wrap_points(0);
            }
        }
    }

    /// Ground velocity of a current-path point.
    fn point_velocity(&self, _model: &Model, path: &CompiledPath, kin: &KinematicsData, p: &CurrentPoint, q: &[f64], u: &[f64]) -> Vec3 {
        let mut v = kin.point_velocity(p.node, &p.in_ground);
        if let PointSource::Point(i) = p.source {
            if let PathPointKind::Moving { coord, functions, frame_in_body } = &path.points[i].kind {
                let d = frame_in_body.rotation * moving_derivative(functions, q[coord.idx()]);
                v += kin.node_pose[p.node.idx()].rotation * d * u[coord.idx()];
            }
        }
        v
    }

    /// Lengthening speed for speeds `u` (after [`Self::compute_geometry`] and
    /// [`KinematicsData::update_velocities`]).
    pub fn compute_speed(&mut self, model: &Model, path: &CompiledPath, kin: &KinematicsData, q: &[f64], u: &[f64]) {
        let mut speed = 0.0;
        for i in 0..self.current.len().saturating_sub(1) {
            let (a, b) = (self.current[i], self.current[i + 1]);
            let d = a.cached_ground - b.cached_ground;
            let dv = self.point_velocity(model, path, kin, &a, q, u) - self.point_velocity(model, path, kin, &b, q, u);
            let n = d.norm();
            speed += if n > f64::EPSILON { dv.dot(&d) / n } else { dv.norm() };
        }
        self.lengthening_speed_mps = speed;
    }

    /// Force a unit tension applies where the path meets bodies (ground frame, N per N of
    /// tension), one slot per path point (`0..points.len()`) and one per wrap surface
    /// (`points.len() + w`, both tangent points together: the net contact force on the surface's
    /// body). A point's force pulls toward both its neighbours, also those on the same body:
    /// such pairs cancel in the body's net load (`compute_forces` skips them) but load the cuff,
    /// strap or bracket at that point. Inactive points and wraps get zero. `out` must have
    /// `path.points.len() + path.wraps.len()` entries. Valid after [`Self::compute_geometry`].
    pub fn interface_forces(&self, path: &CompiledPath, out: &mut [Vec3]) {
        out.iter_mut().for_each(|v| *v = Vec3::zeros());
        let n = self.current.len();
        for k in 0..n {
            let here = &self.current[k];
            let mut f = Vec3::zeros();
            for j in [k.wrapping_sub(1), k + 1] {
                let same_wrap =
                    matches!((here.source, self.current.get(j).map(|p| p.source)), (PointSource::Wrap(a, _), Some(PointSource::Wrap(b, _))) if a == b);
                if j < n && !same_wrap {
                    let d = self.current[j].cached_ground - here.cached_ground;
                    let len = d.norm();
                    if len > 0.0 {
                        f += d / len;
                    }
                }
            }
            let slot = match here.source {
                PointSource::Point(i) => i,
                PointSource::Wrap(w, _) => path.points.len() + w,
            };
            out[slot] += f;
        }
    }

    /// Point forces and generalized force of a unit tension (OpenSim `produceForces`):
    /// a segment whose ends are on different bodies pulls each end toward the other.
    pub fn compute_forces(&mut self, _model: &Model, tree: &Tree, path: &CompiledPath, kin: &KinematicsData, q: &[f64]) {
        self.unit_forces.clear();
        self.unit_mobility_forces.clear();
        let moving_dpdq = |p: &CurrentPoint| -> Option<(usize, Vec3)> {
            if let PointSource::Point(i) = p.source {
                if let PathPointKind::Moving { coord, functions, frame_in_body } = &path.points[i].kind {
                    let d = kin.node_pose[p.node.idx()].rotation * (frame_in_body.rotation * moving_derivative(functions, q[coord.idx()]));
                    return Some((coord.idx(), d));
                }
            }
            None
        };
        for i in 0..self.current.len().saturating_sub(1) {
            let (a, b) = (self.current[i], self.current[i + 1]);
            if a.node == b.node {
                continue;
            }
            let d = b.cached_ground - a.cached_ground;
            let n = d.norm();
            let dir = if n > 0.0 { d / n } else { Vec3::repeat(f64::NAN) };
            self.unit_forces.push(UnitPointForce { node: a.node, point: a.in_ground, force: dir });
            self.unit_forces.push(UnitPointForce { node: b.node, point: b.in_ground, force: -dir });
            if let Some((c, dp)) = moving_dpdq(&a) {
                self.unit_mobility_forces.push((c, dp.dot(&dir)));
            }
            if let Some((c, dp)) = moving_dpdq(&b) {
                self.unit_mobility_forces.push((c, -dp.dot(&dir)));
            }
        }
        let g = &mut self.unit_generalized_force;
        g.iter_mut().for_each(|x| *x = 0.0);
        for f in &self.unit_forces {
            if f.force.iter().all(|x| x.is_finite()) {
                kin.add_point_force(tree, f.node, &f.point, &f.force, g);
            }
        }
        for (c, v) in &self.unit_mobility_forces {
            g[*c] += v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::io::osim::load_osim;

    /// `med_gas_r` of the gait model wraps over two interacting cylinders
    /// (`GasMed_at_shank_r`, `Gastroc_at_condyles_r`). OpenSim 4.6 values (Python wheel,
    /// `initializeState`, the listed coordinates set, the others at their defaults):
    /// the length, and for each point of the current path its `getLocationInGround`
    /// (cached: stale for the tangent points) and its parent frame applied to
    /// `getLocation` (fresh). The tolerance leaves room for the ~2e-7 m that OpenSim's
    /// 6-digit re-printing of the joint frames of this 3.0-format model causes.
    #[test]
    fn two_interacting_wraps_use_opensims_cached_ground_locations() {
        let r = sinew_model::reference::opensim_reference();
        let model = load_osim(&r.join("wrapping/subject_walk_armless_18musc.osim")).unwrap();
        let tree = Tree::new(&model);
        let set = PathSet::new(&model, &tree);
        let pi = set.index_of(model.force_id("med_gas_r").unwrap()).unwrap();
        // (coordinate values, length, per current-path point: (cached, fresh) ground location)
        type Pt = ([f64; 3], [f64; 3]);
        type Case<'a> = (&'a [(&'a str, f64)], f64, [Pt; 6]);
        let cases: [Case; 2] = [
            (
                &[
                    ("hip_flexion_r", 0.5030974026611353),
                    ("hip_adduction_r", -0.07687715724616814),
                    ("hip_rotation_r", -0.20026977992166214),
                    ("knee_angle_r", 0.00841382489241359),
                    ("knee_angle_r_beta", 0.00841382489241359),
                    ("ankle_angle_r", 0.04688672976203865),
                ],
                0.5275156281174773,
                [
                    ([0.11512453032250324, 0.538713378455018, 0.1024280836493439], [0.11512453032250324, 0.538713378455018, 0.1024280836493439]),
                    ([0.10658223933349321, 0.5229305181661481, 0.09998053892972225], [0.10655234393475806, 0.5229262627497939, 0.10011926166731028]),
                    ([0.103869007607014, 0.5144643633387622, 0.09907094761365771], [0.10383908999078643, 0.5145795336210046, 0.09929048738990606]),
                    ([0.09564680086940686, 0.44930240088756385, 0.09480213832265205], [0.09444024642443842, 0.4439809669698851, 0.09520018862001928]),
                    ([0.10243918270478801, 0.4026187680551936, 0.09633322954089253], [0.10220662857409218, 0.40270120873937804, 0.09703897223417667]),
                    ([0.2915453040889242, 0.06344743317082877, 0.1490118469427682], [0.2915453040889242, 0.06344743317082877, 0.1490118469427682]),
                ],
            ),
            (
                &[
                    ("hip_flexion_r", 0.5),
                    ("hip_adduction_r", -0.1),
                    ("hip_rotation_r", 0.05),
                    ("knee_angle_r", 0.2),
                    ("knee_angle_r_beta", 0.2),
                    ("ankle_angle_r", 0.2),
                ],
                0.5344524441710385,
                [
                    ([0.10988112651541136, 0.5359189109198925, 0.10855328915528104], [0.10988112651541136, 0.5359189109198925, 0.10855328915528104]),
                    ([0.10085040868810567, 0.520355262981664, 0.11065471313681441], [0.10085025302095278, 0.5203596645917041, 0.11069395587257322]),
                    ([0.09899042431113321, 0.516317629794514, 0.1112003284739477], [0.09899782544203216, 0.5163447719737806, 0.11124668429650897]),
                    ([0.07582234676272318, 0.4502943302921074, 0.12012895632609391], [0.07492399018687465, 0.4479737652238438, 0.12066480683822044]),
                    ([0.07479358717017341, 0.4064586293423644, 0.12678708577937364], [0.0747880656017247, 0.40651401045047414, 0.12698025404902333]),
                    ([0.20373753463218683, 0.03398558702733753, 0.18620578264634588], [0.20373753463218683, 0.03398558702733753, 0.18620578264634588]),
                ],
            ),
        ];
        let condyles = 1; // second PathWrap of the path
        let shank = 0;
        let expected_sources = [
            PointSource::Point(0),
            PointSource::Wrap(condyles, false),
            PointSource::Wrap(condyles, true),
            PointSource::Wrap(shank, false),
            PointSource::Wrap(shank, true),
            PointSource::Point(1),
        ];
        for (coords, length, points) in cases {
            let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
            for (name, v) in coords {
                q[model.coord_id(name).unwrap().idx()] = *v;
            }
            let mut kin = KinematicsData::new(&tree);
            kin.update_positions(&tree, &q);
            let mut d = PathData::new(&set.paths[pi], tree.nu);
            d.compute_geometry(&model, &set.paths[pi], &kin, &q);
            assert!((d.length_m - length).abs() < 1e-6, "length {} vs OpenSim {}", d.length_m, length);
            assert_eq!(d.current.iter().map(|p| p.source).collect::<Vec<_>>(), expected_sources);
            for (p, (cached, fresh)) in d.current.iter().zip(points) {
                assert!((p.cached_ground - Vec3::from(cached)).norm() < 1e-6, "{:?} cached {:?} vs {:?}", p.source, p.cached_ground, cached);
                assert!((p.in_ground - Vec3::from(fresh)).norm() < 1e-6, "{:?} fresh {:?} vs {:?}", p.source, p.in_ground, fresh);
            }
        }
    }
}
