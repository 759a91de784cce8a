//! The mobilizer tree compiled from a model: nodes (bodies and massless intermediate
//! frames) connected by mobilizers, in parent-first order.

use crate::mobilizer::MobilizerKind;
use sinew_model::math::spatial::{rot_z, Mat3, Transform, Vec3};
use sinew_model::{BodyId, CoordId, JointKind, Model};

/// Index of a node (a body or a massless intermediate frame) of the [`Tree`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct NodeId(pub u32);

impl NodeId {
    /// As `usize`.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

/// A mobilizer: `X_G,child = X_G,parent * parent_frame * X_FM(q) * child_frame_inv`.
#[derive(Clone, Debug)]
pub struct Mobilizer {
    /// Kind and parameters.
    pub kind: MobilizerKind,
    /// Parent node.
    pub parent: NodeId,
    /// Child node.
    pub child: NodeId,
    /// X_PF: the frame F in the parent node.
    pub parent_frame: Transform,
    /// X_CM^-1: the child node's frame in M (so `X_G,child = X_G,M * child_in_m`).
    pub child_in_m: Transform,
    /// First mobility index (= coordinate index) of this mobilizer.
    pub first_mobility: usize,
    /// Number of mobilities.
    pub dof: usize,
}

/// Mass properties of a node (zero for intermediate frames).
#[derive(Clone, Copy, Debug)]
pub struct NodeMass {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Mass centre in the node frame, m.
    pub com_m: Vec3,
    /// Inertia about the mass centre in node axes, kg m^2.
    pub inertia_com: Mat3,
}

/// The compiled tree. Immutable; shared by all threads.
#[derive(Clone, Debug)]
pub struct Tree {
    /// Mobilizers in parent-first order; mobilizer `i` has child node `i + 1`.
    pub mobilizers: Vec<Mobilizer>,
    /// Mass properties per node (node 0 = ground).
    pub node_mass: Vec<NodeMass>,
    /// Node of each model body.
    pub body_node: Vec<NodeId>,
    /// Mobilizer whose child is each node (None for ground).
    pub node_mobilizer: Vec<Option<usize>>,
    /// Mobilizer owning each mobility.
    pub mobility_mobilizer: Vec<usize>,
    /// Number of mobilities (= model coordinates).
    pub nu: usize,
    /// Gravity in ground, m/s^2.
    pub gravity: Vec3,
}

impl Tree {
    /// Compiles a model's joints into mobilizers.
    pub fn new(model: &Model) -> Tree {
        let mut t = Tree {
            mobilizers: Vec::new(),
            node_mass: vec![NodeMass { mass_kg: 0.0, com_m: Vec3::zeros(), inertia_com: Mat3::zeros() }],
            body_node: vec![NodeId(0); model.bodies.len()],
            node_mobilizer: vec![None],
            mobility_mobilizer: vec![0; model.coordinates.len()],
            nu: model.coordinates.len(),
            gravity: model.gravity_mps2,
        };
        for j in &model.joints {
            let parent = t.body_node[j.parent.idx()];
            let first = j.coords.start as usize;
            match &j.kind {
                JointKind::Scapulothoracic { radii_m, winging_origin_m, winging_direction_rad } => {
                    // Ellipsoid mobilizer to a massless node B1 (F rotated by +90 deg about z,
                    // radii swizzled), then a pin about the winging axis to the child body.
                    let quarter = Transform::new(rot_z(std::f64::consts::FRAC_PI_2), Vec3::zeros());
                    let b1 = t.push_node(None);
                    t.push_mobilizer(Mobilizer {
                        kind: MobilizerKind::Ellipsoid { radii_m: Vec3::new(radii_m.y, radii_m.x, radii_m.z) },
                        parent,
                        child: b1,
                        parent_frame: j.parent_frame.compose(&quarter),
                        child_in_m: quarter.inverse(),
                        first_mobility: first,
                        dof: 3,
                    });
                    let w = winging_frame(*winging_origin_m, *winging_direction_rad);
                    let child = t.push_node(Some(&model.bodies[j.child.idx()]));
                    t.body_node[j.child.idx()] = child;
                    t.push_mobilizer(Mobilizer {
                        kind: MobilizerKind::Pin,
                        parent: b1,
                        child,
                        parent_frame: w,
                        child_in_m: j.child_frame.compose(&w).inverse(),
                        first_mobility: first + 3,
                        dof: 1,
                    });
                }
                kind => {
                    let child = t.push_node(Some(&model.bodies[j.child.idx()]));
                    t.body_node[j.child.idx()] = child;
                    t.push_mobilizer(Mobilizer {
                        kind: MobilizerKind::from_joint(kind),
                        parent,
                        child,
                        parent_frame: j.parent_frame,
                        child_in_m: j.child_frame.inverse(),
                        first_mobility: first,
                        dof: j.dof(),
                    });
                }
            }
        }
        t
    }

    fn push_node(&mut self, body: Option<&sinew_model::Body>) -> NodeId {
        let id = NodeId(self.node_mass.len() as u32);
        self.node_mass.push(match body {
            Some(b) => NodeMass { mass_kg: b.mass_kg, com_m: b.mass_center_m, inertia_com: b.inertia_com_kgm2 },
            None => NodeMass { mass_kg: 0.0, com_m: Vec3::zeros(), inertia_com: Mat3::zeros() },
        });
        self.node_mobilizer.push(None);
        id
    }

    fn push_mobilizer(&mut self, m: Mobilizer) {
        let i = self.mobilizers.len();
        self.node_mobilizer[m.child.idx()] = Some(i);
        for k in m.first_mobility..m.first_mobility + m.dof {
            self.mobility_mobilizer[k] = i;
        }
        self.mobilizers.push(m);
    }

    /// Number of nodes (including ground).
    pub fn node_count(&self) -> usize {
        self.node_mass.len()
    }

    /// Node of a body.
    #[inline]
    pub fn node_of(&self, body: BodyId) -> NodeId {
        self.body_node[body.idx()]
    }

    /// Mobilizer owning a coordinate's mobility.
    pub fn mobilizer_of(&self, c: CoordId) -> usize {
        self.mobility_mobilizer[c.idx()]
    }

    /// True if mobility `k` moves node `n` (its mobilizer is on the path from ground to `n`).
    pub fn mobility_moves(&self, k: usize, n: NodeId) -> bool {
        let target = self.mobility_mobilizer[k];
        let mut node = n;
        while let Some(m) = self.node_mobilizer[node.idx()] {
            if m == target {
                return true;
            }
            node = self.mobilizers[m].parent;
        }
        false
    }
}

/// The winging pin's frame in B1: origin `(o_x, o_y, 0)`, z axis along `(-sin w, cos w, 0)`.
fn winging_frame(origin: [f64; 2], w: f64) -> Transform {
    let z = Vec3::new(-w.sin(), w.cos(), 0.0);
    let x = Vec3::new(0.0, 0.0, 1.0).cross(&z).normalize();
    let y = z.cross(&x);
    Transform::new(Mat3::from_columns(&[x, y, z]), Vec3::new(origin[0], origin[1], 0.0))
}
