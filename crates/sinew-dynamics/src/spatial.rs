//! Spatial (Plücker) vectors in ground coordinates, about the ground origin.

use sinew_model::math::spatial::Vec3;

/// A spatial motion vector (twist or acceleration): angular part and linear part about the ground origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part (rad/s or rad/s^2), ground axes.
    pub w: Vec3,
    /// Linear part of the material point at the ground origin (m/s or m/s^2), ground axes.
    pub v: Vec3,
}

/// A spatial force: moment about the ground origin and force, ground axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// Moment about the ground origin, N m.
    pub m: Vec3,
    /// Force, N.
    pub f: Vec3,
}

impl Motion {
    /// Zero.
    pub fn zero() -> Self {
        Self::default()
    }
    /// Spatial cross product for motions: `self x_m other`.
    #[inline]
    pub fn cross_motion(&self, o: &Motion) -> Motion {
        Motion { w: self.w.cross(&o.w), v: self.w.cross(&o.v) + self.v.cross(&o.w) }
    }
    /// Velocity (or classical acceleration is not this) of the material point at `p`.
    #[inline]
    pub fn point_velocity(&self, p: &Vec3) -> Vec3 {
        self.v + self.w.cross(p)
    }
    /// Sum.
    #[inline]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion { w: self.w + o.w, v: self.v + o.v }
    }
    /// Scaled.
    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion { w: self.w * s, v: self.v * s }
    }
    /// Power with a wrench.
    #[inline]
    pub fn dot(&self, f: &Wrench) -> f64 {
        self.w.dot(&f.m) + self.v.dot(&f.f)
    }
}

impl Wrench {
    /// Zero.
    pub fn zero() -> Self {
        Self::default()
    }
    /// A pure force `f` applied at ground point `p`.
    #[inline]
    pub fn at_point(p: &Vec3, f: &Vec3) -> Wrench {
        Wrench { m: p.cross(f), f: *f }
    }
    /// Sum.
    #[inline]
    pub fn add(&self, o: &Wrench) -> Wrench {
        Wrench { m: self.m + o.m, f: self.f + o.f }
    }
    /// Difference.
    #[inline]
    pub fn sub(&self, o: &Wrench) -> Wrench {
        Wrench { m: self.m - o.m, f: self.f - o.f }
    }
    /// Moment about point `p` (ground).
    #[inline]
    pub fn moment_about(&self, p: &Vec3) -> Vec3 {
        self.m - p.cross(&self.f)
    }
}
