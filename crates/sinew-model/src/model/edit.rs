//! Edits of a loaded [`Model`] made before the per-thread layers are built (the
//! [`Model`] is immutable once a `Tree` has been compiled from it): adding a hand-held or
//! strapped-on load welded to a body.
//!
//! Combining mass properties is exact rigid-body algebra: the combined mass is the sum,
//! the combined mass centre the mass-weighted mean, and the combined inertia about the new
//! mass centre the sum of both inertias shifted there by the parallel-axis theorem
//! `I_c = I_i + m_i (|d_i|^2 1 - d_i d_i^T)`, `d_i = c_i - c`. Everything is in the body frame.

use crate::error::{Error, Result};
use crate::math::spatial::{Mat3, Vec3};
use crate::model::Model;

/// Adds a rigid load of `mass_kg` with mass centre `com_in_body_m` (body frame, m) and
/// inertia `inertia_com_kgm2` (about the load's own mass centre, body axes, kg m^2) to
/// `body`, as if it were welded to it (a `WeldJoint` to a new body gives the same dynamics).
///
/// Call it before compiling a `Tree` from the model. Errors: unknown body, ground,
/// a negative or non-finite mass, a non-finite mass centre, or a non-symmetric or
/// non-finite inertia.
pub fn add_welded_load(model: &mut Model, body: &str, mass_kg: f64, com_in_body_m: Vec3, inertia_com_kgm2: Mat3) -> Result<()> {
    let id = model.body_id(body).ok_or_else(|| {
        let names: Vec<&str> = model.bodies.iter().skip(1).map(|b| b.name.as_str()).collect();
        Error::Invalid(format!("add_welded_load: model '{}' has no body '{body}' (bodies: {})", model.name, names.join(", ")))
    })?;
    if id.0 == 0 {
        return Err(Error::Invalid("add_welded_load: a load cannot be added to ground".into()));
    }
    if !(mass_kg >= 0.0 && mass_kg.is_finite()) {
        return Err(Error::Invalid(format!("add_welded_load: mass must be finite and >= 0 kg, is {mass_kg}")));
    }
    if !com_in_body_m.iter().all(|x| x.is_finite()) {
        return Err(Error::Invalid(format!("add_welded_load: mass centre {:?} m is not finite", com_in_body_m.as_slice())));
    }
    if !inertia_com_kgm2.iter().all(|x| x.is_finite())
        || (inertia_com_kgm2 - inertia_com_kgm2.transpose()).abs().max() > 1e-12 * inertia_com_kgm2.abs().max().max(1.0)
    {
        return Err(Error::Invalid("add_welded_load: inertia must be a finite symmetric matrix".into()));
    }
    let b = &mut model.bodies[id.idx()];
    let (m, c, i) = combine_mass_properties((b.mass_kg, b.mass_center_m, b.inertia_com_kgm2), (mass_kg, com_in_body_m, inertia_com_kgm2));
    b.mass_kg = m;
    b.mass_center_m = c;
    b.inertia_com_kgm2 = i;
    Ok(())
}

/// Combines two sets of mass properties `(mass kg, mass centre m, inertia about that mass
/// centre kg m^2)` given in the same frame: total mass, common mass centre, and the inertia
/// about the common mass centre (parallel-axis theorem). With zero total mass the result is
/// `(0, first mass centre, 0)`.
pub fn combine_mass_properties(a: (f64, Vec3, Mat3), b: (f64, Vec3, Mat3)) -> (f64, Vec3, Mat3) {
    let (ma, ca, ia) = a;
    let (mb, cb, ib) = b;
    let m = ma + mb;
    if m <= 0.0 {
        return (0.0, ca, Mat3::zeros());
    }
    let c = (ca * ma + cb * mb) / m;
    let shift = |mass: f64, d: Vec3| -> Mat3 { (Mat3::identity() * d.norm_squared() - d * d.transpose()) * mass };
    let i = ia + shift(ma, ca - c) + ib + shift(mb, cb - c);
    (m, c, i)
}

/// Inertia of a uniform solid disk (cylinder of negligible thickness) of `mass_kg` and
/// `radius_m` about its centre, with its symmetry axis along `axis` (0 = x, 1 = y, 2 = z):
/// `m r^2 / 2` about the axis, `m r^2 / 4` about the two diameters.
pub fn solid_disk_inertia(mass_kg: f64, radius_m: f64, axis: usize) -> Mat3 {
    let mut d = Vec3::repeat(mass_kg * radius_m * radius_m / 4.0);
    d[axis.min(2)] = mass_kg * radius_m * radius_m / 2.0;
    Mat3::from_diagonal(&d)
}

/// Inertia of a uniform solid sphere (ball) of `mass_kg` and `radius_m` about its centre:
/// `2 m r^2 / 5` about every axis.
pub fn solid_sphere_inertia(mass_kg: f64, radius_m: f64) -> Mat3 {
    Mat3::identity() * (0.4 * mass_kg * radius_m * radius_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Body;

    fn one_body_model() -> Model {
        let ground = Body { name: "ground".into(), mass_kg: 0.0, mass_center_m: Vec3::zeros(), inertia_com_kgm2: Mat3::zeros(), parent_joint: None };
        let hand = Body {
            name: "hand".into(),
            mass_kg: 0.5,
            mass_center_m: Vec3::new(0.0, -0.08, 0.0),
            inertia_com_kgm2: Mat3::new(1e-3, 1e-4, 0.0, 1e-4, 5e-4, 0.0, 0.0, 0.0, 1e-3),
            parent_joint: None,
        };
        Model {
            name: "m".into(),
            source: None,
            document_version: 40000,
            gravity_mps2: Vec3::new(0.0, -9.80665, 0.0),
            bodies: vec![ground, hand],
            joints: vec![],
            coordinates: vec![],
            constraints: vec![],
            warnings: vec![],
            wrap_objects: vec![],
            forces: vec![],
            markers: vec![],
        }
    }

    /// Inertia about `p` of point masses, the reference for the parallel-axis algebra.
    fn point_inertia(points: &[(f64, Vec3)], p: Vec3) -> Mat3 {
        points.iter().fold(Mat3::zeros(), |acc, (m, x)| {
            let d = x - p;
            acc + (Mat3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
    }

    #[test]
    fn combined_properties_match_point_mass_sums() {
        // Two clouds of point masses: their exact combined COM and inertia are sums over all points.
        let a_pts = [(0.2, Vec3::new(0.01, -0.05, 0.02)), (0.3, Vec3::new(-0.02, -0.1, 0.0)), (0.1, Vec3::new(0.0, -0.07, -0.03))];
        let b_pts = [(1.5, Vec3::new(0.03, -0.2, 0.01)), (1.5, Vec3::new(-0.03, -0.16, 0.05))];
        let props = |pts: &[(f64, Vec3)]| {
            let m: f64 = pts.iter().map(|p| p.0).sum();
            let c = pts.iter().fold(Vec3::zeros(), |s, p| s + p.1 * p.0) / m;
            (m, c, point_inertia(pts, c))
        };
        let all: Vec<(f64, Vec3)> = a_pts.iter().chain(b_pts.iter()).copied().collect();
        let (m, c, i) = combine_mass_properties(props(&a_pts), props(&b_pts));
        let (m_ref, c_ref, i_ref) = props(&all);
        assert!((m - m_ref).abs() < 1e-15);
        assert!((c - c_ref).norm() < 1e-15, "{c:?} vs {c_ref:?}");
        assert!((i - i_ref).abs().max() < 1e-15, "{i} vs {i_ref}");
    }

    #[test]
    fn disk_welded_to_hand() {
        // A 3 kg disk of radius 0.1 m, axis along x, centred 0.12 m below the hand origin.
        let mut model = one_body_model();
        let disk_i = solid_disk_inertia(3.0, 0.1, 0);
        assert!((disk_i - Mat3::from_diagonal(&Vec3::new(0.015, 0.0075, 0.0075))).abs().max() < 1e-17);
        let c_disk = Vec3::new(0.0, -0.12, 0.0);
        add_welded_load(&mut model, "hand", 3.0, c_disk, disk_i).unwrap();
        let b = &model.bodies[1];
        assert!((b.mass_kg - 3.5).abs() < 1e-15);
        // COM: (0.5 * -0.08 + 3 * -0.12) / 3.5
        let cy = (0.5 * -0.08 + 3.0 * -0.12) / 3.5;
        assert!((b.mass_center_m - Vec3::new(0.0, cy, 0.0)).norm() < 1e-15);
        // Shift along y only: Ixx and Izz gain m d^2, Iyy unchanged; products unchanged.
        let (d_hand, d_disk) = (-0.08 - cy, -0.12 - cy);
        let gain = 0.5 * d_hand * d_hand + 3.0 * d_disk * d_disk;
        let expect = Mat3::new(1e-3 + 0.015 + gain, 1e-4, 0.0, 1e-4, 5e-4 + 0.0075, 0.0, 0.0, 0.0, 1e-3 + 0.0075 + gain);
        assert!((b.inertia_com_kgm2 - expect).abs().max() < 1e-15, "{}", b.inertia_com_kgm2);
    }

    #[test]
    fn ball_and_bad_inputs() {
        let mut model = one_body_model();
        add_welded_load(&mut model, "hand", 5.0, Vec3::new(0.02, -0.1, 0.0), solid_sphere_inertia(5.0, 0.06)).unwrap();
        let b = &model.bodies[1];
        assert!((b.mass_kg - 5.5).abs() < 1e-15);
        assert!(b.inertia_com_kgm2[(0, 1)] != 1e-4, "an off-axis shift must change the product of inertia");
        assert!(add_welded_load(&mut model, "foot", 1.0, Vec3::zeros(), Mat3::zeros()).unwrap_err().to_string().contains("'foot'"));
        assert!(add_welded_load(&mut model, "ground", 1.0, Vec3::zeros(), Mat3::zeros()).is_err());
        assert!(add_welded_load(&mut model, "hand", -1.0, Vec3::zeros(), Mat3::zeros()).is_err());
        assert!(add_welded_load(&mut model, "hand", 1.0, Vec3::zeros(), Mat3::new(1.0, 2.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)).is_err());
    }
}
