//! A small cache of recent [`crate::wrap_segment`] calls, kept in each
//! [`crate::WrapMemory`].
//!
//! Not in OpenSim. A wrap result is a pure function of the call's inputs and of
//! the one memory value the computation reads (the ellipsoid's last surface point
//! `c1`); the path builder often repeats calls exactly (the multi-wrap iteration
//! re-evaluates unchanged segments, and a segment whose end points do not move in
//! the wrap frame gives the same call in every frame of a motion). A call whose
//! inputs and memory value are bitwise equal to a remembered one returns the
//! remembered result and leaves the memory as that call did, so results are
//! identical to recomputing.

use crate::{Quadrant, Vec3, WrapMethod, WrapResult, WrapShape};

/// Number of remembered calls per memory (a path builder evaluates a wrap on a
/// few segments per pass).
const ENTRIES: usize = 4;

/// Bit pattern of everything a wrap computation reads.
#[derive(Clone, Copy, Debug, Eq)]
pub(crate) struct CallKey([u64; 13]);

impl PartialEq for CallKey {
    /// Equal bit patterns, compared word by word without a `memcmp` call (the cache is looked
    /// up on every wrap call).
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.0.iter().zip(&other.0).fold(0u64, |acc, (a, b)| acc | (a ^ b)) == 0
    }
}

impl CallKey {
    /// Key of a call with these arguments and memory value `prev_c1`.
    #[inline]
    pub(crate) fn new(shape: &WrapShape, quadrant: Quadrant, method: WrapMethod, p1: &Vec3, p2: &Vec3, single_wrap: bool, prev_c1: &Option<Vec3>) -> CallKey {
        let (kind, dims) = match *shape {
            WrapShape::Cylinder { radius_m, length_m } => (0u64, [radius_m, length_m, 0.0]),
            WrapShape::Sphere { radius_m } => (1, [radius_m, 0.0, 0.0]),
            WrapShape::Ellipsoid { dimensions_m } => (2, [dimensions_m[0], dimensions_m[1], dimensions_m[2]]),
            WrapShape::Torus { inner_radius_m, outer_radius_m } => (3, [inner_radius_m, outer_radius_m, 0.0]),
        };
        let quad = match quadrant {
            Quadrant::All => 0u64,
            Quadrant::Axis { axis, positive } => 1 | (axis as u64) << 1 | (positive as u64) << 9,
        };
        let method = match method {
            WrapMethod::Hybrid => 0u64,
            WrapMethod::Midpoint => 1,
            WrapMethod::Axial => 2,
        };
        let c1 = prev_c1.unwrap_or_else(Vec3::zeros);
        let tag = kind | quad << 2 | method << 12 | (single_wrap as u64) << 14 | (prev_c1.is_some() as u64) << 15;
        CallKey([
            tag,
            dims[0].to_bits(),
            dims[1].to_bits(),
            dims[2].to_bits(),
            p1[0].to_bits(),
            p1[1].to_bits(),
            p1[2].to_bits(),
            p2[0].to_bits(),
            p2[1].to_bits(),
            p2[2].to_bits(),
            c1[0].to_bits(),
            c1[1].to_bits(),
            c1[2].to_bits(),
        ])
    }
}

/// One remembered call: its key, result and the memory value it left.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CachedCall {
    pub key: CallKey,
    pub result: WrapResult,
    pub prev_c1_after: Option<Vec3>,
}

/// The last [`ENTRIES`] distinct calls (replaced round-robin).
#[derive(Clone, Default)]
pub(crate) struct CallCache {
    entries: [Option<CachedCall>; ENTRIES],
    next: usize,
}

impl CallCache {
    /// The remembered call with this key, if any.
    #[inline]
    pub(crate) fn get(&self, key: &CallKey) -> Option<&CachedCall> {
        self.entries.iter().flatten().find(|e| e.key == *key)
    }

    /// Remember a call (replacing the oldest entry when full).
    #[inline]
    pub(crate) fn insert(&mut self, call: CachedCall) {
        self.entries[self.next] = Some(call);
        self.next = (self.next + 1) % ENTRIES;
    }
}

impl std::fmt::Debug for CallCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.entries.iter().flatten().count();
        write!(f, "CallCache({n} calls)")
    }
}
