//! Surfaces on a rectangular grid and their level lines (marching squares).

/// Values `z[i][j]` at nodes `(xs[i], ys[j])`; NaN where there is no value.
#[derive(Clone, Debug)]
pub struct Surface {
    /// Node x coordinates, ascending.
    pub xs: Vec<f64>,
    /// Node y coordinates, ascending.
    pub ys: Vec<f64>,
    /// `z[i][j]` at `(xs[i], ys[j])`.
    pub z: Vec<Vec<f64>>,
}

/// A line segment in data coordinates.
pub type Segment = [(f64, f64); 2];

impl Surface {
    /// Smallest and largest finite value.
    pub fn range(&self) -> Option<(f64, f64)> {
        let mut r: Option<(f64, f64)> = None;
        for v in self.z.iter().flatten().filter(|v| v.is_finite()) {
            r = Some(r.map_or((*v, *v), |(a, b)| (a.min(*v), b.max(*v))));
        }
        r
    }

    /// The level line `z = level` as segments, by marching squares with linear interpolation
    /// along cell edges; cells with a missing corner are skipped, and saddle cells are resolved
    /// by the cell-centre mean.
    pub fn contour(&self, level: f64) -> Vec<Segment> {
        let mut out = Vec::new();
        if self.xs.len() < 2 || self.ys.len() < 2 {
            return out;
        }
        for i in 0..self.xs.len() - 1 {
            for j in 0..self.ys.len() - 1 {
                // Corners counter-clockwise from bottom-left.
                let p = [(self.xs[i], self.ys[j]), (self.xs[i + 1], self.ys[j]), (self.xs[i + 1], self.ys[j + 1]), (self.xs[i], self.ys[j + 1])];
                let v = [self.z[i][j], self.z[i + 1][j], self.z[i + 1][j + 1], self.z[i][j + 1]];
                if v.iter().any(|v| !v.is_finite()) {
                    continue;
                }
                let above: Vec<bool> = v.iter().map(|&z| z >= level).collect();
                // Edge k joins corner k and k+1.
                let cross = |k: usize| -> (f64, f64) {
                    let (a, b) = (k, (k + 1) % 4);
                    let t = if v[b] == v[a] { 0.5 } else { ((level - v[a]) / (v[b] - v[a])).clamp(0.0, 1.0) };
                    (p[a].0 + t * (p[b].0 - p[a].0), p[a].1 + t * (p[b].1 - p[a].1))
                };
                let edges: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
                match edges.len() {
                    2 => out.push([cross(edges[0]), cross(edges[1])]),
                    4 => {
                        let centre_above = v.iter().sum::<f64>() / 4.0 >= level;
                        // Corners 0 and 2 share a state; pair the edges around the corners that
                        // differ from the centre.
                        if above[0] == centre_above {
                            out.push([cross(0), cross(1)]);
                            out.push([cross(2), cross(3)]);
                        } else {
                            out.push([cross(3), cross(0)]);
                            out.push([cross(1), cross(2)]);
                        }
                    }
                    _ => {}
                }
            }
        }
        out
    }
}

/// Viridis colour map (matplotlib's), sampled at 11 stops and interpolated linearly.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    const S: [(f64, f64, f64); 11] = [
        (68.0, 1.0, 84.0),
        (72.0, 36.0, 117.0),
        (65.0, 68.0, 135.0),
        (53.0, 95.0, 141.0),
        (42.0, 120.0, 142.0),
        (33.0, 145.0, 140.0),
        (34.0, 168.0, 132.0),
        (68.0, 191.0, 112.0),
        (122.0, 209.0, 81.0),
        (189.0, 223.0, 38.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let f = t * (S.len() - 1) as f64;
    let k = (f.floor() as usize).min(S.len() - 2);
    let u = f - k as f64;
    let (a, b) = (S[k], S[k + 1]);
    let m = |x: f64, y: f64| (x + u * (y - x)).round() as u8;
    (m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane() -> Surface {
        // z = x on a 3 x 3 grid over [0, 2]^2.
        let xs = vec![0.0, 1.0, 2.0];
        let ys = vec![0.0, 1.0, 2.0];
        let z = xs.iter().map(|&x| ys.iter().map(|_| x).collect()).collect();
        Surface { xs, ys, z }
    }

    #[test]
    fn contour_of_a_plane_is_a_straight_line() {
        let s = plane();
        let segs = s.contour(0.5);
        assert_eq!(segs.len(), 2);
        for seg in &segs {
            for p in seg {
                assert!((p.0 - 0.5).abs() < 1e-12, "{p:?}");
            }
        }
        assert!(s.contour(5.0).is_empty());
        assert_eq!(s.range(), Some((0.0, 2.0)));
    }

    #[test]
    fn missing_corners_are_skipped() {
        let mut s = plane();
        s.z[0][0] = f64::NAN;
        assert_eq!(s.contour(0.5).len(), 1);
    }

    #[test]
    fn saddle_gives_two_segments() {
        let s = Surface { xs: vec![0.0, 1.0], ys: vec![0.0, 1.0], z: vec![vec![1.0, 0.0], vec![0.0, 1.0]] };
        assert_eq!(s.contour(0.5).len(), 2);
    }

    #[test]
    fn viridis_ends() {
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(viridis(f64::NAN), (68, 1, 84));
    }
}
