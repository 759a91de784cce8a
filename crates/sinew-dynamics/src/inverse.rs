//! Recursive Newton-Euler inverse dynamics in ground coordinates, the mass matrix,
//! and the bias (Coriolis, centrifugal, gravity) forces.

use crate::spatial::{Motion, Wrench};
use nalgebra::DMatrix;
use sinew_kinematics::{KinematicsData, Tree};
use sinew_model::math::spatial::{Mat3, Vec3};

/// Forces applied to the system: wrenches on nodes (ground, about the ground origin)
/// and generalized forces on mobilities.
#[derive(Clone, Debug)]
pub struct AppliedLoads {
    /// Per node.
    pub node_wrench: Vec<Wrench>,
    /// Per mobility (N m or N).
    pub mobility: Vec<f64>,
}

impl AppliedLoads {
    /// No loads, sized for a tree.
    pub fn new(tree: &Tree) -> Self {
        AppliedLoads { node_wrench: vec![Wrench::zero(); tree.node_count()], mobility: vec![0.0; tree.nu] }
    }
    /// Removes every load.
    pub fn clear(&mut self) {
        self.node_wrench.iter_mut().for_each(|w| *w = Wrench::zero());
        self.mobility.iter_mut().for_each(|x| *x = 0.0);
    }
    /// Adds a ground force `f` at ground point `p` on `node`.
    pub fn add_point_force(&mut self, node: sinew_kinematics::NodeId, p: &Vec3, f: &Vec3) {
        let w = &mut self.node_wrench[node.idx()];
        *w = w.add(&Wrench::at_point(p, f));
    }
}

/// Per-thread dynamics scratch; sized once.
#[derive(Clone, Debug)]
pub struct DynamicsData {
    /// Spatial acceleration of every node (ground, about the origin).
    pub node_acc: Vec<Motion>,
    /// Spatial force each mobilizer transmits to its child subtree (ground, about the origin),
    /// valid after [`inverse_dynamics`].
    pub joint_wrench: Vec<Wrench>,
    /// Mass matrix (nu x nu), valid after [`mass_matrix`].
    pub mass: DMatrix<f64>,
    zero_u: Vec<f64>,
    unit: Vec<f64>,
    col: Vec<f64>,
    /// Per node: subtree mass (kg), first moment (kg m) and inertia about the ground origin.
    composite: Vec<(f64, Vec3, Mat3)>,
    /// Per node: mass centre in ground (m) and central inertia in ground axes (kg m²), valid
    /// after [`mass_matrix`] (for [`mass_matrix_and_bias`]).
    body_com: Vec<Vec3>,
    body_inertia: Vec<Mat3>,
    /// [`mass_matrix_rows`] of the tree.
    mass_rows: Vec<Vec<usize>>,
}

impl DynamicsData {
    /// Buffers for a tree.
    pub fn new(tree: &Tree) -> Self {
        DynamicsData {
            node_acc: vec![Motion::zero(); tree.node_count()],
            joint_wrench: vec![Wrench::zero(); tree.node_count()],
            mass: DMatrix::zeros(tree.nu, tree.nu),
            zero_u: vec![0.0; tree.nu],
            unit: vec![0.0; tree.nu],
            col: vec![0.0; tree.nu],
            composite: vec![(0.0, Vec3::zeros(), Mat3::zeros()); tree.node_count()],
            body_com: vec![Vec3::zeros(); tree.node_count()],
            body_inertia: vec![Mat3::zeros(); tree.node_count()],
            mass_rows: mass_matrix_rows(tree),
        }
    }
}

/// Node spatial accelerations for speeds `u` and accelerations `udot` (kinematics at q, u updated).
pub fn node_accelerations(tree: &Tree, kin: &KinematicsData, q: &[f64], u: &[f64], udot: &[f64], acc: &mut [Motion]) {
    accelerations(tree, kin, q, u, udot, true, acc)
}

fn accelerations(tree: &Tree, kin: &KinematicsData, q: &[f64], u: &[f64], udot: &[f64], with_velocity: bool, acc: &mut [Motion]) {
    acc[0] = Motion::zero();
    for (mi, m) in tree.mobilizers.iter().enumerate() {
        let p = m.parent.idx();
        if !with_velocity {
            let mut a = acc[p];
            for k in 0..m.dof {
                let g = m.first_mobility + k;
                a = a.add(&Motion { w: kin.twist_w[g], v: kin.twist_v0[g] }.scale(udot[g]));
            }
            acc[m.child.idx()] = a;
            continue;
        }
        let vp = Motion { w: kin.node_omega[p], v: kin.node_v0[p] };
        let st = &kin.mobilizer_state[mi];
        // `mobilizer_frame[mi]` is `node_pose[p] ∘ parent_frame` as the kinematics computed it,
        // so this is the translation of `node_pose[p] ∘ parent_frame ∘ x_fm` bit for bit
        // without the two rotation products.
        let x_gf = &kin.mobilizer_frame[mi];
        let r = x_gf.rotation;
        let o_m = x_gf.rotation * st.x_fm.translation_m + x_gf.translation_m;
        let mut rel = Motion::zero();
        let mut rel_dot = Motion::zero();
        let mut w_rel = Vec3::zeros();
        let mut v_rel = Vec3::zeros();
        for k in 0..m.dof {
            let g = m.first_mobility + k;
            let s = Motion { w: kin.twist_w[g], v: kin.twist_v0[g] };
            rel = rel.add(&s.scale(u[g]));
            rel_dot = rel_dot.add(&s.scale(udot[g]));
            w_rel += r * st.s_ang[k] * u[g];
            v_rel += r * st.s_lin[k] * u[g];
        }
        let (ab, lb) = m.kind.bias(q, u, m.first_mobility, st);
        let alpha = r * ab;
        let internal = Motion { w: alpha, v: r * lb - alpha.cross(&o_m) - w_rel.cross(&v_rel) };
        let a = acc[p].add(&rel_dot).add(&vp.cross_motion(&rel)).add(&internal);
        acc[m.child.idx()] = a;
    }
}

/// Inverse dynamics: `tau = M(q) udot + C(q, u) - tau_applied` per mobility, where
/// tau_applied includes gravity (if `gravity`), `loads` and their mobility forces.
/// Also fills `data.joint_wrench` (the spatial force each mobilizer applies to its child subtree).
#[allow(clippy::too_many_arguments)]
pub fn inverse_dynamics(
    tree: &Tree,
    kin: &KinematicsData,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
    gravity: bool,
    loads: Option<&AppliedLoads>,
    data: &mut DynamicsData,
    tau: &mut [f64],
) {
    rnea(tree, kin, q, u, udot, gravity, true, loads, data, tau, false)
}

/// The recursive Newton-Euler pass; with `body_cached` the mass centres and inertias in ground are taken from
/// `data.body_com` / `data.body_inertia` (written by [`mass_matrix`] at the same q with the
/// same expressions, so the result is bit-identical).
#[allow(clippy::too_many_arguments)]
fn rnea(
    tree: &Tree,
    kin: &KinematicsData,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
    gravity: bool,
    with_velocity: bool,
    loads: Option<&AppliedLoads>,
    data: &mut DynamicsData,
    tau: &mut [f64],
    body_cached: bool,
) {
    accelerations(tree, kin, q, u, udot, with_velocity, &mut data.node_acc);
    let g = if gravity { tree.gravity } else { Vec3::zeros() };
    // Body (node) inertial wrenches minus applied wrenches.
    for n in 1..tree.node_count() {
        let mass = &tree.node_mass[n];
        let mut w = Wrench::zero();
        if mass.mass_kg > 0.0 {
            let pose = &kin.node_pose[n];
            let (c, ic) = if body_cached {
                (data.body_com[n], data.body_inertia[n])
            } else {
                (pose.apply(&mass.com_m), pose.rotation * mass.inertia_com * pose.rotation.transpose())
            };
            let (omega, v0) = if with_velocity { (kin.node_omega[n], kin.node_v0[n]) } else { (Vec3::zeros(), Vec3::zeros()) };
            let a = &data.node_acc[n];
            let a_c = a.v + a.w.cross(&c) + omega.cross(&(v0 + omega.cross(&c)));
            let f = (a_c - g) * mass.mass_kg;
            let n_c = ic * a.w + omega.cross(&(ic * omega));
            w = Wrench { m: n_c + c.cross(&f), f };
        }
        if let Some(l) = loads {
            w = w.sub(&l.node_wrench[n]);
        }
        data.joint_wrench[n] = w;
    }
    // Backward pass.
    for m in tree.mobilizers.iter().rev() {
        let c = m.child.idx();
        let w = data.joint_wrench[c];
        for k in 0..m.dof {
            let gi = m.first_mobility + k;
            tau[gi] = kin.twist_w[gi].dot(&w.m) + kin.twist_v0[gi].dot(&w.f);
        }
        let p = m.parent.idx();
        if p != 0 {
            data.joint_wrench[p] = data.joint_wrench[p].add(&w);
        }
    }
    if let Some(l) = loads {
        for (t, f) in tau.iter_mut().zip(&l.mobility) {
            *t -= f;
        }
    }
}

/// The mass matrix M(q) into `data.mass` (kinematics positions updated; velocities ignored).
///
/// Composite-rigid-body algorithm in ground coordinates: every subtree's inertia about the
/// ground origin is a sum (mass, first moment, inertia about the origin), and with all twists
/// already in ground `M[i][j] = S_i . (I_subtree(j) S_j)` for mobility `i` at or above `j`.
pub fn mass_matrix(tree: &Tree, kin: &KinematicsData, _q: &[f64], data: &mut DynamicsData) {
    // Own inertias about the ground origin.
    for n in 0..tree.node_count() {
        let mass = &tree.node_mass[n];
        data.composite[n] = if n > 0 && mass.mass_kg > 0.0 {
            let pose = &kin.node_pose[n];
            let c = pose.apply(&mass.com_m);
            let ic = pose.rotation * mass.inertia_com * pose.rotation.transpose();
            data.body_com[n] = c;
            data.body_inertia[n] = ic;
            let i_o = ic + (Mat3::identity() * c.dot(&c) - c * c.transpose()) * mass.mass_kg;
            (mass.mass_kg, c * mass.mass_kg, i_o)
        } else {
            (0.0, Vec3::zeros(), Mat3::zeros())
        };
    }
    for m in tree.mobilizers.iter().rev() {
        let (c, p) = (m.child.idx(), m.parent.idx());
        if p != 0 {
            let (mc, hc, ic) = data.composite[c];
            let e = &mut data.composite[p];
            e.0 += mc;
            e.1 += hc;
            e.2 += ic;
        }
    }
    data.mass.fill(0.0);
    for m in tree.mobilizers.iter() {
        let (mass, h, i_o) = data.composite[m.child.idx()];
        for k in 0..m.dof {
            let j = m.first_mobility + k;
            let (w, v0) = (kin.twist_w[j], kin.twist_v0[j]);
            // Momentum (about the origin) of the subtree moving with unit speed of mobility j.
            let f = v0 * mass - h.cross(&w);
            let mo = h.cross(&v0) + i_o * w;
            let nu = data.mass.nrows();
            let mass = data.mass.as_mut_slice();
            for &i in &data.mass_rows[j] {
                let v = kin.twist_w[i].dot(&mo) + kin.twist_v0[i].dot(&f);
                mass[j * nu + i] = v;
                mass[i * nu + j] = v;
            }
        }
    }
}

/// Per mobility j, the mobilities i whose mass-matrix entry `(i, j)` [`mass_matrix`] computes:
/// j's own mobilizer's up to j, then every ancestor mobilizer's (the walk to the root).
fn mass_matrix_rows(tree: &Tree) -> Vec<Vec<usize>> {
    let mut rows = vec![Vec::new(); tree.nu];
    for (mi, m) in tree.mobilizers.iter().enumerate() {
        for k in 0..m.dof {
            let j = m.first_mobility + k;
            let mut walk = Some(mi);
            while let Some(a) = walk {
                let am = &tree.mobilizers[a];
                for kk in 0..am.dof {
                    let i = am.first_mobility + kk;
                    if !(a == mi && i > j) {
                        rows[j].push(i);
                    }
                }
                walk = tree.node_mobilizer[am.parent.idx()];
            }
        }
    }
    rows
}

/// The mass matrix ([`mass_matrix`]) and the bias forces `C(q, u)` with gravity (what
/// [`inverse_dynamics`] gives for zero accelerations, no loads) at once: the bodies' mass
/// centres and inertias in ground are computed once for both. Bit-identical to the two calls.
pub fn mass_matrix_and_bias(tree: &Tree, kin: &KinematicsData, q: &[f64], u: &[f64], data: &mut DynamicsData, bias: &mut [f64]) {
    mass_matrix(tree, kin, q, data);
    let zero = std::mem::take(&mut data.zero_u);
    rnea(tree, kin, q, u, &zero, true, true, None, data, bias, true);
    data.zero_u = zero;
}

/// Solves `M x = b` in place for a bitwise-symmetric positive definite `m` (`n = b.len()`,
/// the leading block; e.g. [`mass_matrix`], which writes both triangles): the same operations
/// in the same order as `sinew_model::math::cholesky::cholesky_solve_in_place`, so the same
/// bits, but the factor's rows are stored in `m`'s columns (upper triangle), which makes every
/// dot product contiguous. `m`'s upper triangle is overwritten by the factor (`L[i][k]` at
/// `(k, i)`). Returns false if a pivot is not positive and finite.
pub fn solve_symmetric_in_place(m: &mut DMatrix<f64>, b: &mut [f64]) -> bool {
    let n = b.len();
    let ld = m.nrows();
    debug_assert!(ld >= n && m.ncols() >= n);
    let a = m.as_mut_slice();
    // Column-major: entry (r, c) at c * ld + r. L[i][k] lives at (k, i), i.e. a[i * ld + k]:
    // row i of L is contiguous. Before it is written, (k, i) holds M[k][i] = M[i][k].
    for j in 0..n {
        let (head, tail) = a.split_at_mut((j + 1) * ld);
        let row_j = &mut head[j * ld..j * ld + j + 1];
        let mut d = row_j[j];
        for &l in &row_j[..j] {
            d -= l * l;
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        row_j[j] = d;
        let row_j = &row_j[..j];
        // Four rows at a time: each row's sum keeps its own order (the same bits), but four
        // independent chains hide the subtraction latency.
        let mut i = j + 1;
        while i + 4 <= n {
            let rows = &mut tail[(i - j - 1) * ld..(i - j + 3) * ld];
            let (r0, rest) = rows.split_at_mut(ld);
            let (r1, rest) = rest.split_at_mut(ld);
            let (r2, r3) = rest.split_at_mut(ld);
            let (mut s0, mut s1, mut s2, mut s3) = (r0[j], r1[j], r2[j], r3[j]);
            {
                let (a0, a1, a2, a3) = (&r0[..j], &r1[..j], &r2[..j], &r3[..j]);
                for k in 0..j {
                    let y = row_j[k];
                    s0 -= a0[k] * y;
                    s1 -= a1[k] * y;
                    s2 -= a2[k] * y;
                    s3 -= a3[k] * y;
                }
            }
            r0[j] = s0 / d;
            r1[j] = s1 / d;
            r2[j] = s2 / d;
            r3[j] = s3 / d;
            i += 4;
        }
        for i in i..n {
            let row_i = &mut tail[(i - j - 1) * ld..(i - j - 1) * ld + j + 1];
            let mut s = row_i[j];
            for (x, y) in row_i[..j].iter().zip(row_j) {
                s -= x * y;
            }
            row_i[j] = s / d;
        }
    }
    for i in 0..n {
        let row_i = &a[i * ld..i * ld + i + 1];
        let mut s = b[i];
        for (l, x) in row_i[..i].iter().zip(&b[..i]) {
            s -= l * x;
        }
        b[i] = s / row_i[i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * ld + i] * b[k];
        }
        b[i] = s / a[i * ld + i];
    }
    true
}

/// The mass matrix column by column with the recursive Newton-Euler pass (unit accelerations,
/// no velocity or gravity): slower than [`mass_matrix`], kept as its independent check.
pub fn mass_matrix_by_columns(tree: &Tree, kin: &KinematicsData, q: &[f64], data: &mut DynamicsData) {
    let nu = tree.nu;
    let zero = std::mem::take(&mut data.zero_u);
    let mut unit = std::mem::take(&mut data.unit);
    let mut col = std::mem::take(&mut data.col);
    for k in 0..nu {
        unit.iter_mut().for_each(|x| *x = 0.0);
        unit[k] = 1.0;
        rnea(tree, kin, q, &zero, &unit, false, false, None, data, &mut col, false);
        for i in 0..nu {
            data.mass[(i, k)] = col[i];
        }
    }
    data.zero_u = zero;
    data.unit = unit;
    data.col = col;
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_model::math::cholesky::cholesky_solve_in_place;

    /// A symmetric positive definite n x n matrix (bitwise symmetric) from a small LCG.
    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let b = DMatrix::from_fn(n, n, |_, _| next());
        let mut a = &b * b.transpose() + DMatrix::identity(n, n) * (n as f64 * 0.1);
        for i in 0..n {
            for j in 0..i {
                a[(j, i)] = a[(i, j)];
            }
        }
        a
    }

    #[test]
    fn symmetric_solve_is_bit_identical_to_the_dense_cholesky() {
        for n in 1..=30 {
            let a = spd(n, n as u64 + 7);
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() * 3.0 - 1.0).collect();
            let (mut a1, mut x1) = (a.clone(), rhs.clone());
            let (mut a2, mut x2) = (a.clone(), rhs.clone());
            assert!(cholesky_solve_in_place(&mut a1, &mut x1));
            assert!(solve_symmetric_in_place(&mut a2, &mut x2));
            for i in 0..n {
                assert_eq!(x1[i].to_bits(), x2[i].to_bits(), "n = {n}, entry {i}: {} vs {}", x1[i], x2[i]);
            }
            // And it solves the system.
            let r = &a * nalgebra::DVector::from_vec(x2) - nalgebra::DVector::from_vec(rhs);
            assert!(r.amax() < 1e-10, "n = {n}: residual {}", r.amax());
        }
        // The leading block of a larger matrix, as the free-block solve uses it.
        let a = spd(12, 3);
        let (mut a1, mut x1) = (a.clone(), vec![1.0; 9]);
        let (mut a2, mut x2) = (a.clone(), vec![1.0; 9]);
        assert!(cholesky_solve_in_place(&mut a1, &mut x1));
        assert!(solve_symmetric_in_place(&mut a2, &mut x2));
        assert!(x1.iter().zip(&x2).all(|(p, q)| p.to_bits() == q.to_bits()));
    }

    #[test]
    fn symmetric_solve_refuses_an_indefinite_or_non_finite_matrix() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!solve_symmetric_in_place(&mut a, &mut [1.0, 1.0]));
        let mut a = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        assert!(!solve_symmetric_in_place(&mut a, &mut [1.0, 1.0]));
    }
}
