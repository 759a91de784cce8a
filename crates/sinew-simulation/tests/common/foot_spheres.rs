//! Foot contact spheres for gait10dof18musc-like feet (calcn and toes bodies), shared by the
//! hybrid contact tests (`hybrid_contact_walking.rs`, `hybrid_contact_reactions.rs`) and the
//! hybrid study test of sinew-design (`#[path]` module).
#![allow(dead_code)] // each test uses part of it

/// Sphere centres in calcn / toes (Falisse et al. 2019, right foot; z mirrored for the left).
pub const SPHERES: [(&str, [f64; 3]); 6] = [
    ("calcn", [0.0019, -0.01, -0.0038]),
    ("calcn", [0.148, -0.01, -0.028]),
    ("calcn", [0.133, -0.01, 0.051]),
    ("calcn", [0.066, -0.01, 0.026]),
    ("toes", [0.06, -0.01, -0.0187]),
    ("toes", [0.045, -0.01, 0.06]),
];

/// An exo file's ground: the twelve spheres (SmoothSphereHalfSpace, Falisse's 1e6 Pa and 2 s/m,
/// radius 0.032 m) on a ground plane at `ground_height_m` (ground y, m).
pub fn spheres_toml(ground_height_m: f64) -> String {
    let mut s = format!("ground = \"spheres\"\n[contact]\nlaw = \"smooth_sphere_half_space\"\nground_height_m = {ground_height_m}\nstiffness_pa = 1e6\ndissipation_s_per_m = 2.0\n");
    for side in ["r", "l"] {
        for (k, (body, c)) in SPHERES.iter().enumerate() {
            let z = if side == "l" { -c[2] } else { c[2] };
            s += &format!("[[contact_sphere]]\nname = \"s{k}_{side}\"\nbody = \"{body}_{side}\"\ncentre_m = [{}, {}, {z}]\nradius_m = 0.032\n", c[0], c[1]);
        }
    }
    s
}
