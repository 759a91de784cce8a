"""OpenSim 4.6 lengths of the 103 PathSprings of testGeometryPathWrapping_ShoulderWrappingWithPathSprings.osim
over a deterministic coordinate sweep (each unlocked coordinate through +-0.5 rad about its default,
within its range, 41 steps, the others at their defaults), every 4th frame kept.

Writes crates/sinew-analyses/tests/data/pathspring_sweep.sto (coordinates and lengths in one table).
Run with `pip install opensim==4.6`:  python3 scripts/make_pathspring_reference.py
"""
import os
import numpy as np
import opensim as osim

osim.Logger.setLevelString("error")
osim.Logger.removeFileSink()
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
shared = os.path.join(repo, "testdata")  # the repository's test data (testdata/PROVENANCE.tsv)
mf = os.path.join(shared, "opensim-reference", "wrapping", "testGeometryPathWrapping_ShoulderWrappingWithPathSprings.osim")
model = osim.Model(mf)
s = model.initSystem()
fs = model.getForceSet()
springs = [osim.PathSpring.safeDownCast(fs.get(i)) for i in range(fs.getSize()) if fs.get(i).getConcreteClassName() == "PathSpring"]
cs = model.getCoordinateSet()
free = [cs.get(i) for i in range(cs.getSize()) if not cs.get(i).getDefaultLocked()]
defaults = {c.getName(): c.getDefaultValue() for c in free}
rows = []
k = 0
for c in free:
    lo = max(c.getRangeMin(), defaults[c.getName()] - 0.5)
    hi = min(c.getRangeMax(), defaults[c.getName()] + 0.5)
    for v in np.linspace(lo, hi, 41):
        for cc in free:
            cc.setValue(s, defaults[cc.getName()], False)
        c.setValue(s, float(v), False)
        model.realizePosition(s)
        if k % 4 == 0:
            rows.append([k * 0.01] + [cc.getValue(s) for cc in free] + [p.getLength(s) for p in springs])
        k += 1
labels = [c.getName() for c in free] + ["/forceset/" + p.getName() + "|length" for p in springs]
out = os.path.join(repo, "crates", "sinew-analyses", "tests", "data", "pathspring_sweep.sto")
with open(out, "w") as f:
    f.write("PathSpring lengths over a coordinate sweep (OpenSim 4.6)\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nendheader\n" % (len(rows), len(labels) + 1))
    f.write("time\t" + "\t".join(labels) + "\n")
    for r in rows:
        f.write("%.4g\t" % r[0] + "\t".join("%.15g" % x for x in r[1:]) + "\n")
print("wrote", out, len(rows), "rows")
