//! sinew-wrap: OpenSim-compatible wrap-surface geometry.
//!
//! This crate computes how one straight path segment wraps over one wrap
//! surface (cylinder, sphere, ellipsoid or torus), reproducing the numbers of
//! OpenSim 4.6's `WrapCylinder`, `WrapSphere`, `WrapEllipsoid` and `WrapTorus`
//! (including their approximations and quirks, see the module docs of each
//! surface). Everything is pure geometry in the wrap surface's own frame; the
//! caller (the path builder) does the frame transforms, the `PathWrap` point
//! range, the choice of the best segment and the multi-wrap iteration.
//!
//! Units: metres. All functions are allocation-free and never panic; for finite
//! inputs the returned points and lengths are finite.

#![warn(missing_docs)]

mod cylinder;
mod ellipsoid;
mod math;
mod sphere;
mod torus;

pub use sinew_model::math::spatial::Vec3;
pub use sinew_model::model::{Quadrant, WrapMethod, WrapShape};

/// Outcome of wrapping one segment over one surface (OpenSim's `WrapAction`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapStatus {
    /// The segment does not touch the surface (or the wrap was rejected).
    NoWrap,
    /// One of the segment end points lies inside the surface; no wrap.
    InsideRadius,
    /// The segment wraps; the caller should still compare it with other
    /// candidate segments and keep the one with the smallest length change.
    Wrapped,
    /// The straight segment intersects the surface; this segment must wrap
    /// (OpenSim takes the first such segment of the path range).
    MandatoryWrap,
}

impl WrapStatus {
    /// True for [`WrapStatus::Wrapped`] and [`WrapStatus::MandatoryWrap`].
    pub fn is_wrapped(self) -> bool {
        matches!(self, WrapStatus::Wrapped | WrapStatus::MandatoryWrap)
    }
}

/// Result of [`wrap_segment`], in the wrap surface's frame (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrapResult {
    /// Outcome.
    pub status: WrapStatus,
    /// First tangent point (nearer `p1`), m, wrap frame. Equal to `p1` when not wrapped.
    pub r1: Vec3,
    /// Second tangent point (nearer `p2`), m, wrap frame. Equal to `p2` when not wrapped.
    pub r2: Vec3,
    /// Length of the path over the surface between `r1` and `r2` (OpenSim's
    /// `wrap_path_length`), m. 0 when not wrapped. Can be negative for a
    /// quadrant-constrained far-side sphere wrap (an OpenSim quirk kept on purpose).
    pub length_m: f64,
}

impl WrapResult {
    /// A non-wrapping result with the given status (`r1 = p1`, `r2 = p2`, length 0).
    pub fn not_wrapped(status: WrapStatus, p1: &Vec3, p2: &Vec3) -> Self {
        WrapResult {
            status,
            r1: *p1,
            r2: *p2,
            length_m: 0.0,
        }
    }

    /// Total wrapped length `|p1 - r1| + length_m + |r2 - p2|` of the segment, m.
    /// For a non-wrapping result this is `|p2 - p1|`.
    pub fn total_length(&self, p1: &Vec3, p2: &Vec3) -> f64 {
        if self.status.is_wrapped() {
            (p1 - self.r1).norm() + self.length_m + (self.r2 - p2).norm()
        } else {
            (p2 - p1).norm()
        }
    }

    /// Length change caused by the wrap, `total_length - |p2 - p1|`, m (OpenSim's
    /// `calcPathLengthChange`, used to pick the best of several `Wrapped` segments).
    pub fn length_change(&self, p1: &Vec3, p2: &Vec3) -> f64 {
        self.total_length(p1, p2) - (p2 - p1).norm()
    }
}

/// Per (path, wrap) memory that OpenSim keeps between calls (only used in
/// degenerate cases). Holds the tangent points of the last successful wrap
/// (wrap frame, m) and the ellipsoid's last surface point `c1`, which OpenSim
/// keeps when a closest-point iteration fails to converge. `wrap_segment` updates
/// it after every successful wrap; the caller may [`WrapMemory::clear`] it when
/// the `PathWrap` ends up not wrapping (OpenSim resets its previous result then).
/// (OpenSim's sphere "reuse the previous points" fallback multiplies them by a
/// NaN factor in 4.6, so it never produces a wrap; we return `NoWrap` there.)
#[derive(Default, Clone, Debug)]
pub struct WrapMemory {
    prev: Option<(Vec3, Vec3)>,
    /// Last ellipsoid surface point `c1` (scaled ellipsoid units), see `ellipsoid`.
    prev_c1: Option<Vec3>,
}

impl WrapMemory {
    /// Forget the previous wrap.
    pub fn clear(&mut self) {
        self.prev = None;
        self.prev_c1 = None;
    }

    /// Tangent points `(r1, r2)` of the last successful wrap, wrap frame, m.
    pub fn previous(&self) -> Option<(Vec3, Vec3)> {
        self.prev
    }

    /// Record the tangent points of a successful wrap (wrap frame, m).
    pub fn store(&mut self, r1: &Vec3, r2: &Vec3) {
        self.prev = Some((*r1, *r2));
    }
}

/// Quadrant restriction in OpenSim's internal form: `sign == 0` means no restriction.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Side {
    pub axis: usize,
    pub sign: i32,
}

impl Side {
    pub(crate) fn from_quadrant(q: Quadrant) -> Side {
        match q {
            Quadrant::All => Side { axis: 0, sign: 0 },
            Quadrant::Axis { axis, positive } if axis <= 2 => Side {
                axis: axis as usize,
                sign: if positive { 1 } else { -1 },
            },
            Quadrant::Axis { .. } => Side { axis: 0, sign: 0 },
        }
    }

    pub(crate) fn constrained(&self) -> bool {
        self.sign != 0
    }
}

/// Raw outcome of a surface routine before sanitising.
pub(crate) struct Raw {
    pub status: WrapStatus,
    pub r1: Vec3,
    pub r2: Vec3,
    pub length: f64,
}

impl Raw {
    pub(crate) fn none(status: WrapStatus) -> Raw {
        Raw {
            status,
            r1: Vec3::zeros(),
            r2: Vec3::zeros(),
            length: 0.0,
        }
    }
}

/// Wrap the straight segment `p1 -> p2` over one surface.
///
/// * `shape`: the surface, centred at the origin of its own frame (cylinder and
///   torus axis = local z).
/// * `quadrant`: side restriction of the wrap object.
/// * `method`: `PathWrap` method; only used by the ellipsoid.
/// * `p1`, `p2`: segment end points in the wrap surface's frame, m.
/// * `single_wrap`: true when the owning path has exactly one `PathWrap`
///   (OpenSim then skips the cylinder/torus tangency refinement).
/// * `memory`: per (path, wrap) memory, used only in degenerate cases.
///
/// Returns the status, the tangent points `r1` (nearer `p1`) and `r2` in the
/// same frame, and the on-surface length between them (m).
pub fn wrap_segment(
    shape: &WrapShape,
    quadrant: Quadrant,
    method: WrapMethod,
    p1: &Vec3,
    p2: &Vec3,
    single_wrap: bool,
    memory: &mut WrapMemory,
) -> WrapResult {
    let finite = |v: &Vec3| v.iter().all(|x| x.is_finite());
    if !finite(p1) || !finite(p2) {
        return WrapResult::not_wrapped(WrapStatus::NoWrap, p1, p2);
    }
    let side = Side::from_quadrant(quadrant);
    let raw = match *shape {
        WrapShape::Cylinder { radius_m, length_m } => {
            if !(radius_m > 0.0 && radius_m.is_finite() && length_m >= 0.0) {
                return WrapResult::not_wrapped(WrapStatus::NoWrap, p1, p2);
            }
            cylinder::wrap(radius_m, length_m, side, p1, p2, single_wrap)
        }
        WrapShape::Sphere { radius_m } => {
            if !(radius_m > 0.0 && radius_m.is_finite()) {
                return WrapResult::not_wrapped(WrapStatus::NoWrap, p1, p2);
            }
            sphere::wrap(radius_m, side, p1, p2)
        }
        WrapShape::Ellipsoid { dimensions_m } => {
            if !dimensions_m.iter().all(|d| *d > 0.0 && d.is_finite()) {
                return WrapResult::not_wrapped(WrapStatus::NoWrap, p1, p2);
            }
            ellipsoid::wrap(&dimensions_m, side, method, p1, p2, &mut memory.prev_c1)
        }
        WrapShape::Torus {
            inner_radius_m,
            outer_radius_m,
        } => {
            if !(inner_radius_m > 0.0
                && inner_radius_m.is_finite()
                && outer_radius_m > 0.0
                && outer_radius_m.is_finite())
            {
                return WrapResult::not_wrapped(WrapStatus::NoWrap, p1, p2);
            }
            torus::wrap(inner_radius_m, outer_radius_m, side, p1, p2, single_wrap)
        }
    };
    if !raw.status.is_wrapped() {
        return WrapResult::not_wrapped(raw.status, p1, p2);
    }
    if !(finite(&raw.r1) && finite(&raw.r2) && raw.length.is_finite()) {
        return WrapResult::not_wrapped(WrapStatus::NoWrap, p1, p2);
    }
    memory.store(&raw.r1, &raw.r2);
    WrapResult {
        status: raw.status,
        r1: raw.r1,
        r2: raw.r2,
        length_m: raw.length,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_input_is_no_wrap() {
        let mut m = WrapMemory::default();
        let p1 = Vec3::new(f64::NAN, 0.0, 0.0);
        let p2 = Vec3::new(1.0, 0.0, 0.0);
        for shape in [
            WrapShape::Sphere { radius_m: 0.1 },
            WrapShape::Cylinder {
                radius_m: 0.1,
                length_m: 1.0,
            },
            WrapShape::Ellipsoid {
                dimensions_m: Vec3::new(0.1, 0.2, 0.3),
            },
            WrapShape::Torus {
                inner_radius_m: 0.01,
                outer_radius_m: 0.05,
            },
        ] {
            let r = wrap_segment(
                &shape,
                Quadrant::All,
                WrapMethod::Hybrid,
                &p1,
                &p2,
                true,
                &mut m,
            );
            assert_eq!(r.status, WrapStatus::NoWrap);
        }
    }

    /// Deterministic pseudo-random inputs, including degenerate ones (equal end
    /// points, points on the axes / surface, collinear with the centre, very large
    /// and very small coordinates): never a panic, never a non-finite output.
    #[test]
    fn robust_on_random_and_degenerate_inputs() {
        let mut state: u64 = 0x2545_f491_4f6c_dd1d;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let shapes = [
            WrapShape::Sphere { radius_m: 0.05 },
            WrapShape::Cylinder {
                radius_m: 0.05,
                length_m: 0.3,
            },
            WrapShape::Ellipsoid {
                dimensions_m: Vec3::new(0.04, 0.07, 0.1),
            },
            WrapShape::Torus {
                inner_radius_m: 0.01,
                outer_radius_m: 0.05,
            },
        ];
        let quadrants = [
            Quadrant::All,
            Quadrant::Axis {
                axis: 0,
                positive: true,
            },
            Quadrant::Axis {
                axis: 1,
                positive: false,
            },
            Quadrant::Axis {
                axis: 2,
                positive: true,
            },
        ];
        let methods = [WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial];
        let special = [
            Vec3::zeros(),
            Vec3::new(0.2, 0.0, 0.0),
            Vec3::new(-0.2, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 0.2),
            Vec3::new(0.0, 0.0, -0.2),
            Vec3::new(0.05, 0.0, 0.0),
            Vec3::new(0.0, 0.07, 0.0),
            Vec3::new(0.04, 0.0, 0.0),
            Vec3::new(1e6, -1e6, 1e6),
            Vec3::new(1e-12, 1e-12, -1e-12),
        ];
        let mut n_wrapped = 0;
        for k in 0..4000 {
            let scale = [0.02, 0.1, 0.3, 2.0][k % 4];
            let mut p1 = Vec3::new(rnd(), rnd(), rnd()) * scale;
            let mut p2 = Vec3::new(rnd(), rnd(), rnd()) * scale;
            match k % 7 {
                0 => p2 = p1,
                1 => p1 = special[k % special.len()],
                2 => p2 = -p1 * 1.5,
                3 => {
                    p1 = special[k % special.len()];
                    p2 = special[(k / 7) % special.len()];
                }
                _ => {}
            }
            for shape in &shapes {
                let mut mem = WrapMemory::default();
                for single in [true, false] {
                    let q = quadrants[(k / 3) % 4];
                    let m = methods[k % 3];
                    let r = wrap_segment(shape, q, m, &p1, &p2, single, &mut mem);
                    assert!(r.length_m.is_finite(), "{shape:?} {p1:?} {p2:?}");
                    assert!(r.r1.iter().chain(r.r2.iter()).all(|x| x.is_finite()));
                    assert!(r.total_length(&p1, &p2).is_finite());
                    if r.status.is_wrapped() {
                        n_wrapped += 1;
                    }
                }
            }
        }
        assert!(n_wrapped > 1000);
    }

    #[test]
    fn invalid_dimensions_are_no_wrap() {
        let mut m = WrapMemory::default();
        let p1 = Vec3::new(-1.0, 0.01, 0.0);
        let p2 = Vec3::new(1.0, 0.01, 0.0);
        for shape in [
            WrapShape::Sphere { radius_m: 0.0 },
            WrapShape::Cylinder {
                radius_m: -0.1,
                length_m: 1.0,
            },
            WrapShape::Ellipsoid {
                dimensions_m: Vec3::new(0.1, 0.0, 0.3),
            },
            WrapShape::Torus {
                inner_radius_m: 0.0,
                outer_radius_m: 0.05,
            },
        ] {
            let r = wrap_segment(
                &shape,
                Quadrant::All,
                WrapMethod::Hybrid,
                &p1,
                &p2,
                true,
                &mut m,
            );
            assert_eq!(r.status, WrapStatus::NoWrap);
            assert!(r.total_length(&p1, &p2).is_finite());
        }
    }
}
