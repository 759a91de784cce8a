//! Mobilizer kinds: the joint transform `X_FM(q)`, the velocity map (angular velocity
//! and M-origin velocity of M in F per mobility, expressed in F), and the velocity-product
//! (bias) acceleration, all as Simbody defines them.

use sinew_model::math::function::Function;
use sinew_model::math::spatial::{axis_angle, body_fixed_xyz, rot_x, rot_y, rot_z, Mat3, Transform, Vec3};
use sinew_model::JointKind;

/// Maximum mobilities of one mobilizer.
pub const MAX_DOF: usize = 6;

/// One axis of a function-based (`CustomJoint`) mobilizer.
#[derive(Clone, Debug)]
pub struct FunctionAxis {
    /// Unit axis (rotation axes in the frame after the previous rotations; translations in F).
    pub axis: Vec3,
    /// Global mobility indices of the function's arguments.
    pub args: Vec<usize>,
    /// The function.
    pub function: Function,
}

/// Mobilizer kinds.
#[derive(Clone, Debug)]
pub enum MobilizerKind {
    /// No mobility.
    Weld,
    /// `R_z(q)`.
    Pin,
    /// Translation `(q, 0, 0)`.
    Slider,
    /// `R_x(q0) R_y(q1)`, u = q-dot.
    Universal,
    /// Body-fixed XYZ, u = q-dot.
    Gimbal,
    /// Body-fixed XYZ, u = angular velocity in F.
    Ball,
    /// Ball plus translation `(q3, q4, q5)` in F; u = (omega, v) in F.
    Free,
    /// `R_z(q0)`, translation `(q1, q2, 0)`.
    Planar,
    /// Ball rotation with origin at `diag(radii) * (R z)`; u = angular velocity in F.
    Ellipsoid {
        /// Semi-axes, m.
        radii_m: Vec3,
    },
    /// Function-based: three successive rotations and three translations.
    Custom(Box<[FunctionAxis; 6]>),
}

/// Pose and velocity map of a mobilizer at some q.
#[derive(Clone, Copy, Debug)]
pub struct MobilizerState {
    /// X_FM.
    pub x_fm: Transform,
    /// Per mobility: angular velocity of M in F per unit u, expressed in F.
    pub s_ang: [Vec3; MAX_DOF],
    /// Per mobility: velocity of M's origin in F per unit u, expressed in F.
    pub s_lin: [Vec3; MAX_DOF],
    /// CustomJoint only (zero otherwise), kept for [`MobilizerKind::bias`] at the same q:
    /// per transform axis the derivatives of its function by each argument.
    pub axis_grad: [[f64; MAX_DOF]; 6],
    /// CustomJoint only: per transform axis the second derivative of a one-argument
    /// function (0 for other functions).
    pub axis_d2: [f64; 6],
    /// CustomJoint only: the three rotation axes after the previous rotations, in F (unit).
    pub axis_dir: [Vec3; 3],
}

impl Default for MobilizerState {
    fn default() -> Self {
        MobilizerState {
            x_fm: Transform::identity(),
            s_ang: [Vec3::zeros(); MAX_DOF],
            s_lin: [Vec3::zeros(); MAX_DOF],
            axis_grad: [[0.0; MAX_DOF]; 6],
            axis_d2: [0.0; 6],
            axis_dir: [Vec3::zeros(); 3],
        }
    }
}

const EX: Vec3 = Vec3::new(1.0, 0.0, 0.0);
const EY: Vec3 = Vec3::new(0.0, 1.0, 0.0);
const EZ: Vec3 = Vec3::new(0.0, 0.0, 1.0);

impl MobilizerKind {
    /// The mobilizer for a (non-composite) joint kind whose first mobility is `first`.
    pub fn from_joint(kind: &JointKind) -> MobilizerKind {
        match kind {
            JointKind::Weld => MobilizerKind::Weld,
            JointKind::Pin => MobilizerKind::Pin,
            JointKind::Slider => MobilizerKind::Slider,
            JointKind::Universal => MobilizerKind::Universal,
            JointKind::Gimbal => MobilizerKind::Gimbal,
            JointKind::Ball => MobilizerKind::Ball,
            JointKind::Free => MobilizerKind::Free,
            JointKind::Planar => MobilizerKind::Planar,
            JointKind::Ellipsoid { radii_m } => MobilizerKind::Ellipsoid { radii_m: *radii_m },
            JointKind::Custom(st) => {
                let axes = st.axes.clone().map(|a| FunctionAxis { axis: a.axis, args: a.coords.iter().map(|c| c.idx()).collect(), function: a.function });
                MobilizerKind::Custom(Box::new(axes))
            }
            JointKind::Scapulothoracic { .. } => unreachable!("composite joints are expanded by Tree::new"),
        }
    }

    /// Pose and velocity map at the global coordinate vector `q` (mobilities from `first`).
    pub fn state(&self, q: &[f64], first: usize) -> MobilizerState {
        let mut st = MobilizerState::default();
        match self {
            MobilizerKind::Weld => {}
            MobilizerKind::Pin => {
                st.x_fm.rotation = rot_z(q[first]);
                st.s_ang[0] = EZ;
            }
            MobilizerKind::Slider => {
                st.x_fm.translation_m = Vec3::new(q[first], 0.0, 0.0);
                st.s_lin[0] = EX;
            }
            MobilizerKind::Universal => {
                let r1 = rot_x(q[first]);
                st.x_fm.rotation = r1 * rot_y(q[first + 1]);
                st.s_ang[0] = EX;
                st.s_ang[1] = r1 * EY;
            }
            MobilizerKind::Gimbal => {
                let r1 = rot_x(q[first]);
                let r12 = r1 * rot_y(q[first + 1]);
                st.x_fm.rotation = r12 * rot_z(q[first + 2]);
                st.s_ang[0] = EX;
                st.s_ang[1] = r1 * EY;
                st.s_ang[2] = r12 * EZ;
            }
            MobilizerKind::Ball => {
                st.x_fm.rotation = body_fixed_xyz(Vec3::new(q[first], q[first + 1], q[first + 2]));
                st.s_ang[..3].copy_from_slice(&[EX, EY, EZ]);
            }
            MobilizerKind::Free => {
                st.x_fm.rotation = body_fixed_xyz(Vec3::new(q[first], q[first + 1], q[first + 2]));
                st.x_fm.translation_m = Vec3::new(q[first + 3], q[first + 4], q[first + 5]);
                st.s_ang[..3].copy_from_slice(&[EX, EY, EZ]);
                st.s_lin[3..6].copy_from_slice(&[EX, EY, EZ]);
            }
            MobilizerKind::Planar => {
                st.x_fm.rotation = rot_z(q[first]);
                st.x_fm.translation_m = Vec3::new(q[first + 1], q[first + 2], 0.0);
                st.s_ang[0] = EZ;
                st.s_lin[1] = EX;
                st.s_lin[2] = EY;
            }
            MobilizerKind::Ellipsoid { radii_m } => {
                let r = body_fixed_xyz(Vec3::new(q[first], q[first + 1], q[first + 2]));
                let n = r * EZ;
                st.x_fm = Transform::new(r, radii_m.component_mul(&n));
                for (k, e) in [EX, EY, EZ].iter().enumerate() {
                    st.s_ang[k] = *e;
                    st.s_lin[k] = radii_m.component_mul(&e.cross(&n));
                }
            }
            MobilizerKind::Custom(axes) => custom_state(axes, q, first, &mut st),
        }
        st
    }

    /// Velocity-product acceleration of M in F (angular, and of M's origin), expressed in F,
    /// for speeds `u` and zero mobility accelerations; `st` is `self.state(q, first)` (a
    /// CustomJoint takes its axis functions' derivatives and rotation axes from it).
    pub fn bias(&self, _q: &[f64], u: &[f64], first: usize, st: &MobilizerState) -> (Vec3, Vec3) {
        match self {
            MobilizerKind::Weld | MobilizerKind::Pin | MobilizerKind::Slider | MobilizerKind::Ball | MobilizerKind::Free | MobilizerKind::Planar => {
                // Planar: omega along fixed z, translations along fixed axes: no bias.
                (Vec3::zeros(), Vec3::zeros())
            }
            MobilizerKind::Universal => {
                let w1 = st.s_ang[0] * u[first];
                (w1.cross(&st.s_ang[1]) * u[first + 1], Vec3::zeros())
            }
            MobilizerKind::Gimbal => {
                let w1 = st.s_ang[0] * u[first];
                let w2 = st.s_ang[1] * u[first + 1];
                let a = w1.cross(&st.s_ang[1]) * u[first + 1] + (w1 + w2).cross(&st.s_ang[2]) * u[first + 2];
                (a, Vec3::zeros())
            }
            MobilizerKind::Ellipsoid { radii_m } => {
                let w = Vec3::new(u[first], u[first + 1], u[first + 2]);
                let n = st.x_fm.rotation * EZ;
                (Vec3::zeros(), radii_m.component_mul(&w.cross(&w.cross(&n))))
            }
            MobilizerKind::Custom(axes) => custom_bias(axes, u, st),
        }
    }
}

/// Value, per-argument first derivatives, and (one-argument functions; 0 otherwise) the
/// second derivative of an axis function.
fn axis_eval(a: &FunctionAxis, q: &[f64]) -> (f64, [f64; MAX_DOF], f64) {
    let mut grad = [0.0; MAX_DOF];
    match a.args.len() {
        0 => (a.function.eval(0.0).value, grad, 0.0),
        1 => {
            let v = a.function.eval(q[a.args[0]]);
            grad[0] = v.d1;
            (v.value, grad, v.d2)
        }
        n => {
            let mut x = [0.0; MAX_DOF];
            for (k, &i) in a.args.iter().enumerate().take(MAX_DOF) {
                x[k] = q[i];
            }
            let v = a.function.eval_multi(&x[..n], &mut grad[..n]);
            (v, grad, 0.0) // only linear functions take several arguments
        }
    }
}

fn custom_state(axes: &[FunctionAxis; 6], q: &[f64], first: usize, st: &mut MobilizerState) {
    let mut r = Mat3::identity();
    let mut p = Vec3::zeros();
    for (i, a) in axes.iter().enumerate() {
        let (s, grad, d2) = axis_eval(a, q);
        st.axis_grad[i] = grad;
        st.axis_d2[i] = d2;
        if i < 3 {
            let dir = r * a.axis; // axis after the previous rotations, in F
            st.axis_dir[i] = dir;
            for (k, &arg) in a.args.iter().enumerate() {
                st.s_ang[arg - first] += dir * grad[k];
            }
            r *= axis_angle(&a.axis, s);
        } else {
            p += a.axis * s;
            for (k, &arg) in a.args.iter().enumerate() {
                st.s_lin[arg - first] += a.axis * grad[k];
            }
        }
    }
    st.x_fm = Transform::new(r, p);
}

/// The CustomJoint's bias from the axis derivatives and rotation axes `custom_state` kept.
fn custom_bias(axes: &[FunctionAxis; 6], u: &[f64], st: &MobilizerState) -> (Vec3, Vec3) {
    let mut omega = Vec3::zeros();
    let mut alpha = Vec3::zeros();
    let mut acc = Vec3::zeros();
    for (i, a) in axes.iter().enumerate() {
        let grad = &st.axis_grad[i];
        // The velocity-product second derivative sum_ij d2f/dqi dqj u_i u_j (one-argument
        // functions only: the others are linear).
        let sdd = if a.args.len() == 1 { st.axis_d2[i] * u[a.args[0]] * u[a.args[0]] } else { 0.0 };
        let mut sd = 0.0;
        for (k, &arg) in a.args.iter().enumerate() {
            sd += grad[k] * u[arg];
        }
        if i < 3 {
            let dir = st.axis_dir[i];
            alpha += omega.cross(&dir) * sd + dir * sdd;
            omega += dir * sd;
        } else {
            acc += a.axis * sdd;
        }
    }
    (alpha, acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn custom_example() -> MobilizerKind {
        let ax = |v: Vec3, args: Vec<usize>, f: Function| FunctionAxis { axis: v.normalize(), args, function: f };
        let spline = Function::simm_spline(vec![-1.0, 0.0, 0.5, 1.0, 2.0], vec![0.1, 0.0, -0.05, 0.02, 0.3]).unwrap();
        MobilizerKind::Custom(Box::new([
            ax(Vec3::new(0.2, 0.1, 1.0), vec![0], Function::Linear(vec![1.0, 0.0])),
            ax(Vec3::new(1.0, 0.3, 0.0), vec![1], Function::Linear(vec![-1.0, 0.1])),
            ax(Vec3::new(0.0, 1.0, 0.2), vec![0], spline.clone()),
            ax(Vec3::new(1.0, 0.0, 0.0), vec![0], spline),
            ax(Vec3::new(0.0, 1.0, 0.0), vec![1], Function::Polynomial(vec![0.3, -0.2, 0.01])),
            ax(Vec3::new(0.0, 0.0, 1.0), vec![], Function::Constant(0.02)),
        ]))
    }

    /// Velocity map and bias agree with finite differences of X_FM(q(t)).
    #[test]
    fn velocity_and_bias_match_finite_differences() {
        let kinds = [custom_example(), MobilizerKind::Gimbal, MobilizerKind::Universal, MobilizerKind::Ellipsoid { radii_m: Vec3::new(0.07, 0.15, 0.08) }];
        for kind in &kinds {
            let q0 = [0.3, -0.4, 0.7];
            let u = [0.9, -1.3, 0.5];
            let qa = [0.2, 0.6, -0.3]; // arbitrary q-dot for u = q-dot kinds
            let is_ball_like = matches!(kind, MobilizerKind::Ellipsoid { .. });
            // Path q(t) = q0 + qa t + ... ; for ball-like, integrate with omega = u in F.
            let pose = |t: f64| -> Transform {
                if is_ball_like {
                    // R(t) = exp([u] t) R0 with constant omega in F.
                    let st0 = kind.state(&q0, 0);
                    let w = Vec3::new(u[0], u[1], u[2]);
                    let rt = axis_angle(&w.normalize(), w.norm() * t) * st0.x_fm.rotation;
                    let e = sinew_model::math::spatial::to_body_fixed_xyz(&rt);
                    kind.state(&[e.x, e.y, e.z], 0).x_fm
                } else {
                    let q: Vec<f64> = (0..3).map(|i| q0[i] + qa[i] * t).collect();
                    kind.state(&q, 0).x_fm
                }
            };
            let speeds = if is_ball_like { u } else { qa };
            let st = kind.state(&q0, 0);
            let h = 1e-4;
            let (xm, x0, xp) = (pose(-h), pose(0.0), pose(h));
            let v_fd = (xp.translation_m - xm.translation_m) / (2.0 * h);
            let a_fd = (xp.translation_m - 2.0 * x0.translation_m + xm.translation_m) / (h * h);
            let rdot = (xp.rotation - xm.rotation) / (2.0 * h);
            let wx = rdot * x0.rotation.transpose();
            let w_fd = Vec3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
            let mut w = Vec3::zeros();
            let mut v = Vec3::zeros();
            for k in 0..3 {
                w += st.s_ang[k] * speeds[k];
                v += st.s_lin[k] * speeds[k];
            }
            assert!((w - w_fd).norm() < 1e-6, "{kind:?}: omega {w} vs {w_fd}");
            assert!((v - v_fd).norm() < 1e-6, "{kind:?}: v {v} vs {v_fd}");
            let (alpha, acc) = kind.bias(&q0, &speeds, 0, &st);
            assert!((acc - a_fd).norm() < 1e-5, "{kind:?}: a {acc} vs {a_fd}");
            // angular acceleration by differencing omega
            let omega_at = |t: f64| -> Vec3 {
                let x1 = pose(t + 1e-5);
                let x2 = pose(t - 1e-5);
                let m = (x1.rotation - x2.rotation) / 2e-5 * pose(t).rotation.transpose();
                Vec3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
            };
            let alpha_fd = (omega_at(1e-3) - omega_at(-1e-3)) / 2e-3;
            assert!((alpha - alpha_fd).norm() < 1e-4, "{kind:?}: alpha {alpha} vs {alpha_fd}");
        }
    }
}
