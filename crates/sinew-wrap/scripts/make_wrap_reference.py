#!/usr/bin/env python3
"""Generate OpenSim 4.6 reference data for the sinew-wrap conformance test.

Builds tiny OpenSim models in Python: ground + two bodies on FreeJoints, a
PathSpring with one path point at each body origin, and one wrap object (of
each type, with and without quadrants, every ellipsoid method), optionally
with a second dummy PathWrap (a tiny sphere far away that never wraps) so that
the path has two PathWraps and OpenSim's `singleWrap` flag is false. For many
deterministic pseudo-random end-point pairs it records OpenSim's path length,
the two wrap points (PathWrapPoint locations) and the wrap length, all
expressed in the wrap object's own frame.

Usage:   python3.11 make_wrap_reference.py [OUT.csv]
         (needs `pip install opensim==4.6`)
Default output: ../tests/data/opensim_wrap_reference.csv (next to this script).

CSV columns (numbers printed with repr(), i.e. round-trip exact):
  id, shape (cylinder|sphere|ellipsoid|torus), d0, d1, d2 (cylinder: radius,
  length, 0; sphere: radius, 0, 0; ellipsoid: semi-axes; torus: inner, outer,
  0), quadrant (all, +x, -y, ...), method (hybrid|midpoint|axial), single
  (1 = one PathWrap, 0 = two), p1x p1y p1z p2x p2y p2z (segment end points in
  the wrap frame, m), wrapped (1 if OpenSim inserted wrap points), length
  (OpenSim GeometryPath length, m), wrap_length (m, 0 if not wrapped),
  r1x r1y r1z r2x r2y r2z (wrap points in the wrap frame, m; 0 if not wrapped).
"""
import math
import os
import random
import sys

import opensim as osim

# Keep OpenSim from writing opensim.log into the working directory.
osim.Logger.removeFileSink()


HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OUT = os.path.join(HERE, "..", "tests", "data", "opensim_wrap_reference.csv")


def v3(x):
    return osim.Vec3(float(x[0]), float(x[1]), float(x[2]))


def tolist(v):
    return [v.get(0), v.get(1), v.get(2)]


class Rig:
    """One model: a wrap surface on ground and a two-point PathSpring."""

    def __init__(self, shape, dims, quadrant, method, single, rot=(0, 0, 0), trans=(0, 0, 0)):
        self.shape, self.dims, self.quadrant, self.method, self.single = shape, dims, quadrant, method, single
        m = osim.Model()
        m.setName("wrap_ref")
        self.bodies = []
        for k in (1, 2):
            b = osim.Body("b%d" % k, 1.0, osim.Vec3(0), osim.Inertia(1))
            m.addBody(b)
            m.addJoint(osim.FreeJoint("j%d" % k, m.getGround(), b))
            self.bodies.append(b)
        if shape == "cylinder":
            wo = osim.WrapCylinder()
            wo.set_radius(dims[0])
            wo.set_length(dims[1])
        elif shape == "sphere":
            wo = osim.WrapSphere()
            wo.set_radius(dims[0])
        elif shape == "ellipsoid":
            wo = osim.WrapEllipsoid()
            wo.set_dimensions(v3(dims))
        elif shape == "torus":
            wo = osim.WrapTorus()
            wo.set_inner_radius(dims[0])
            wo.set_outer_radius(dims[1])
        else:
            raise ValueError(shape)
        wo.setName("surf")
        wo.set_xyz_body_rotation(v3(rot))
        wo.set_translation(v3(trans))
        if quadrant != "all":
            wo.set_quadrant(quadrant)
        m.getGround().addWrapObject(wo)
        if not single:
            dummy = osim.WrapSphere()
            dummy.setName("dummy")
            dummy.set_radius(0.001)
            dummy.set_translation(osim.Vec3(50.0, 50.0, 50.0))
            m.getGround().addWrapObject(dummy)
        ps = osim.PathSpring("ps", 0.1, 1.0, 0.0)
        gp = ps.updGeometryPath()
        gp.appendNewPathPoint("p1", self.bodies[0], osim.Vec3(0))
        gp.appendNewPathPoint("p2", self.bodies[1], osim.Vec3(0))
        gp.addPathWrap(wo)
        pw = gp.getWrapSet().get(0)
        pw.setMethod({"hybrid": 0, "midpoint": 1, "axial": 2}[method])
        if not single:
            gp.addPathWrap(dummy)
            gp.updWrapSet().get(1).setName("pathwrap_dummy")
        m.addForce(ps)
        self.model = m
        self.state = m.initSystem()
        self.ps = ps
        self.wo = osim.WrapObject.safeDownCast(m.getGround().getWrapObject("surf"))
        self.X = self.wo.getTransform()
        cs = m.getCoordinateSet()
        self.coords = [[cs.get("j%d_coord_%d" % (k, i)) for i in range(6)] for k in (1, 2)]

    def to_ground(self, p_w):
        return tolist(self.X.shiftFrameStationToBase(v3(p_w)))

    def to_wrap(self, p_g):
        return tolist(self.X.shiftBaseStationToFrame(v3(p_g)))

    def run(self, p1_w, p2_w):
        s = self.state
        for k, p_w in enumerate((p1_w, p2_w)):
            g = self.to_ground(p_w)
            for i in range(3):
                self.coords[k][3 + i].setValue(s, g[i], False)
        self.model.realizePosition(s)
        gp = self.ps.getGeometryPath()
        length = gp.getLength(s)
        cp = gp.getCurrentPath(s)
        pts = [cp.get(i) for i in range(cp.getSize())]
        ends = [self.to_wrap(tolist(pts[0].getLocationInGround(s))),
                self.to_wrap(tolist(pts[-1].getLocationInGround(s)))]
        r, wrap_len = [], 0.0
        for p in pts:
            w = osim.PathWrapPoint.safeDownCast(p)
            if w is not None and w.getWrapObject().getName() == "surf":
                # Wrap points are stations of the wrap object's body (ground here).
                r.append(self.to_wrap(tolist(p.getLocation(s))))
                wrap_len += w.getWrapLength(s)
        if len(r) not in (0, 2):
            raise RuntimeError("unexpected wrap points")
        return ends, length, (r if r else None), wrap_len


def rand_dir(rng):
    while True:
        v = [rng.uniform(-1, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in v))
        if 0.1 < n <= 1.0:
            return [x / n for x in v]


def sample_cylinder(rng, R, L):
    """End points on roughly opposite sides of the axis, z within about the length."""
    f1 = rng.uniform(0, 2 * math.pi)
    f2 = f1 + math.pi + rng.uniform(-1.2, 1.2)
    d1 = R * rng.uniform(1.1, 5.0)
    d2 = R * rng.uniform(1.1, 5.0)
    z1 = rng.uniform(-0.8, 0.8) * L
    z2 = rng.uniform(-0.8, 0.8) * L
    return ([d1 * math.cos(f1), d1 * math.sin(f1), z1], [d2 * math.cos(f2), d2 * math.sin(f2), z2])


def sample_blob(rng, size):
    """End points on roughly opposite sides of a centred blob of the given size."""
    u = rand_dir(rng)
    w = rand_dir(rng)
    d1 = size * rng.uniform(1.3, 4.0)
    d2 = size * rng.uniform(1.3, 4.0)
    mix = rng.uniform(0.0, 0.6)
    dir2 = [-(1 - mix) * u[i] + mix * w[i] for i in range(3)]
    n = math.sqrt(sum(x * x for x in dir2))
    p1 = [d1 * u[i] for i in range(3)]
    p2 = [d2 * dir2[i] / n for i in range(3)]
    return p1, p2


def sample_torus(rng, ri, ro):
    """End points above and below the torus, the line passing through/near the tube."""
    f = rng.uniform(0, 2 * math.pi)
    rho1 = ro + rng.uniform(-2.5, 1.0) * ri
    rho2 = ro + rng.uniform(-2.5, 1.0) * ri
    f2 = f + rng.uniform(-0.3, 0.3)
    h1 = rng.uniform(2, 10) * ri
    h2 = rng.uniform(2, 10) * ri
    return ([rho1 * math.cos(f), rho1 * math.sin(f), -h1], [rho2 * math.cos(f2), rho2 * math.sin(f2), h2])


def sample_near(rng, size, reach=1.8):
    """End points close to a centred blob (more quadrant far-side / long wraps)."""
    u = rand_dir(rng)
    w = rand_dir(rng)
    d1 = size * rng.uniform(1.02, reach)
    d2 = size * rng.uniform(1.02, reach)
    mix = rng.uniform(0.0, 1.0)
    dir2 = [-(1 - mix) * u[i] + mix * w[i] for i in range(3)]
    n = math.sqrt(sum(x * x for x in dir2))
    return [d1 * u[i] for i in range(3)], [d2 * dir2[i] / n for i in range(3)]


def sample_cylinder_near(rng, R, L):
    f1 = rng.uniform(0, 2 * math.pi)
    f2 = f1 + rng.uniform(-math.pi, math.pi)
    d1 = R * rng.uniform(1.02, 2.0)
    d2 = R * rng.uniform(1.02, 2.0)
    z1 = rng.uniform(-0.4, 0.4) * L
    z2 = rng.uniform(-0.4, 0.4) * L
    return ([d1 * math.cos(f1), d1 * math.sin(f1), z1], [d2 * math.cos(f2), d2 * math.sin(f2), z2])


def is_far_sphere(r, wlen, dims):
    return r is not None and wlen < 0.0


def is_long_cylinder(r, wlen, dims):
    return r is not None and wlen > 1.1 * math.pi * dims[0]


def frans_outside_chord(p1, p2, dims):
    """True if the chord through the ellipsoid does not cross the coordinate plane
    of the most parallel axis (the axial method then starts from the chord ends)."""
    d = [p1[i] - p2[i] for i in range(3)]
    f1 = [d[i] / dims[i] for i in range(3)]
    f2 = [p2[i] / dims[i] for i in range(3)]
    aa = sum(x * x for x in f1)
    bb = 2 * sum(f1[i] * f2[i] for i in range(3))
    cc = sum(x * x for x in f2) - 1
    disc = bb * bb - 4 * aa * cc
    if disc < 0:
        return False
    l1 = (-bb + math.sqrt(disc)) / (2 * aa)
    l2 = (-bb - math.sqrt(disc)) / (2 * aa)
    r1 = [p2[i] + l1 * d[i] for i in range(3)]
    r2 = [p2[i] + l2 * d[i] for i in range(3)]
    best = max(range(3), key=lambda i: (abs(d[i]), -i))
    if r2[best] == r1[best]:
        return False
    t = -r1[best] / (r2[best] - r1[best])
    return not (0.0 < t < 1.0)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else DEFAULT_OUT
    rng = random.Random(20240611)
    # (shape, dims, quadrant, method, single, rot, trans, n, sampler, hunt)
    # hunt = (predicate, n_hits): keep sampling until n_hits rows satisfy the
    # predicate (a rare branch, e.g. a far-side wrap) and n - n_hits do not.
    blob = lambda dims: (lambda rng: sample_blob(rng, max(dims)))
    near = lambda dims: (lambda rng: sample_near(rng, max(dims)))
    configs = []
    cyl = (0.05, 0.3, 0.0)
    cyl_s = lambda rng: sample_cylinder(rng, cyl[0], cyl[1])
    cyl_n = lambda rng: sample_cylinder_near(rng, cyl[0], cyl[1])
    for q in ("all", "+x", "-y", "+y"):
        for single in (True, False):
            configs.append(("cylinder", cyl, q, "hybrid", single, (0, 0, 0), (0, 0, 0), 20, cyl_s, None))
    for q in ("+x", "-y"):
        for single in (True, False):
            configs.append(("cylinder", cyl, q, "hybrid", single, (0, 0, 0), (0, 0, 0), 8, cyl_n,
                            (is_long_cylinder, 5)))
    cyl2 = (0.03, 0.2, 0.0)
    cyl2_s = lambda rng: sample_cylinder(rng, cyl2[0], cyl2[1])
    configs.append(("cylinder", cyl2, "all", "hybrid", True, (0.4, -0.2, 0.7), (0.01, 0.02, -0.03), 16, cyl2_s, None))
    configs.append(("cylinder", cyl2, "-x", "hybrid", False, (0.4, -0.2, 0.7), (0.01, 0.02, -0.03), 16, cyl2_s, None))
    sph = (0.05, 0.0, 0.0)
    for q in ("all", "+y", "-x", "+z"):
        configs.append(("sphere", sph, q, "hybrid", True, (0, 0, 0), (0, 0, 0), 22, blob(sph), None))
    for q in ("+y", "-x", "+z"):
        configs.append(("sphere", sph, q, "hybrid", True, (0, 0, 0), (0, 0, 0), 10, near(sph), (is_far_sphere, 5)))
    sph2 = (0.04, 0.0, 0.0)
    configs.append(("sphere", sph2, "all", "hybrid", False, (0.3, 0.5, -0.2), (0.02, 0.0, 0.01), 12, blob(sph2), None))
    ell = (0.04, 0.07, 0.1)
    for meth in ("hybrid", "midpoint", "axial"):
        for q in ("all", "+x", "-z"):
            configs.append(("ellipsoid", ell, q, meth, True, (0, 0, 0), (0, 0, 0), 13, blob(ell), None))
    for meth in ("hybrid", "midpoint", "axial"):
        for q in ("+x", "-z"):
            configs.append(("ellipsoid", ell, q, meth, True, (0, 0, 0), (0, 0, 0), 10,
                            lambda rng: sample_near(rng, 0.07, 1.6), None))
    for q in ("all", "+x"):
        configs.append(("ellipsoid", ell, q, "axial", True, (0, 0, 0), (0, 0, 0), 6,
                        lambda rng: sample_near(rng, 0.07, 1.6), ("frans_outside", 6)))
    ell2 = (0.06, 0.05, 0.03)
    configs.append(("ellipsoid", ell2, "all", "hybrid", True, (0.2, 0.1, -0.4), (0.0, 0.01, 0.02), 14, blob(ell2), None))
    configs.append(("ellipsoid", ell2, "+y", "hybrid", False, (0.2, 0.1, -0.4), (0.0, 0.01, 0.02), 14, blob(ell2), None))
    tor = (0.01, 0.05, 0.0)
    tor_s = lambda rng: sample_torus(rng, tor[0], tor[1])
    for q in ("all", "+x"):
        for single in (True, False):
            configs.append(("torus", tor, q, "hybrid", single, (0, 0, 0), (0, 0, 0), 22, tor_s, None))

    rows = []
    header = ("id shape d0 d1 d2 quadrant method single p1x p1y p1z p2x p2y p2z "
              "wrapped length wrap_length r1x r1y r1z r2x r2y r2z").split()
    counts = {}
    for (shape, dims, q, meth, single, rot, trans, n, sampler, hunt) in configs:
        rig = Rig(shape, dims, q, meth, single, rot, trans)
        hits, others, tries = 0, 0, 0
        n_hits = hunt[1] if hunt else 0
        while hits + others < n and tries < 20000:
            tries += 1
            p1, p2 = sampler(rng)
            if hunt and hunt[0] == "frans_outside":
                if frans_outside_chord(p1, p2, dims) != (hits < n_hits):
                    continue
            ends, length, r, wlen = rig.run(p1, p2)
            if not (math.isfinite(length) and all(math.isfinite(x) for e in ends for x in e)):
                print("skipping non-finite OpenSim result", shape, q, meth, p1, p2, length)
                continue
            if r is not None and not all(math.isfinite(x) for e in r for x in e):
                print("skipping non-finite wrap points", shape, q, meth, p1, p2)
                continue
            if hunt and hunt[0] == "frans_outside":
                if r is None:
                    continue
                if hits < n_hits:
                    hits += 1
                else:
                    others += 1
            elif hunt:
                if hunt[0](r, wlen, dims):
                    if hits >= n_hits:
                        continue
                    hits += 1
                else:
                    if others >= n - n_hits:
                        continue
                    others += 1
            else:
                others += 1
            key = (shape, r is not None)
            counts[key] = counts.get(key, 0) + 1
            rr = r if r is not None else [[0] * 3, [0] * 3]
            row = [len(rows), shape] + list(dims) + [q, meth, 1 if single else 0] + ends[0] + ends[1] + \
                [1 if r is not None else 0, length, wlen] + rr[0] + rr[1]
            rows.append(row)
        if hunt and hits < n_hits:
            print("warning: only %d rare-branch rows for" % hits, shape, q, meth, single)

    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w") as f:
        f.write("# OpenSim %s wrap reference, generated by scripts/make_wrap_reference.py\n" % osim.__version__)
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(x if isinstance(x, str) else repr(float(x)) if not isinstance(x, int) else str(x)
                             for x in row) + "\n")
    print("wrote %d cases to %s" % (len(rows), out))
    for k in sorted(counts):
        print("  %-10s wrapped=%-5s %d" % (k[0], k[1], counts[k]))

    # Degenerate case check (not part of the data): a sphere segment through the
    # centre, first on a fresh path, then right after a successful wrap. OpenSim's
    # fallback reuses the previous r1/r2 times a NaN scale factor, so the candidate
    # has a NaN length change and is never chosen: the path does not wrap.
    rig = Rig("sphere", sph, "all", "hybrid", True)
    _, length, r, _ = rig.run([-0.2, 0.0, 0.0], [0.2, 0.0, 0.0])
    print("sphere through centre (fresh): OpenSim length", length, "wrap points", r)
    _, length, r, _ = rig.run([-0.2, 0.01, 0.0], [0.2, 0.01, 0.0])
    print("sphere near centre: OpenSim length", length, "wrapped", r is not None)
    _, length, r, _ = rig.run([-0.2, 0.0, 0.0], [0.2, 0.0, 0.0])
    print("sphere through centre (after a wrap): OpenSim length", length, "wrap points", r)


if __name__ == "__main__":
    main()
