"""OpenSim 4.6 constrained forward dynamics of the thorax-locked thoracoscapular model under gravity alone
(every muscle's actuation overridden to 0), at every 10th state OpenSim's SO used for the flexion motion
(positions and speeds as stored, AC point constraint and coordinate locks enforced).

Writes crates/sinew-analyses/tests/data/tsm_forward_dynamics.sto: time, then per coordinate
`<name>/value`, `<name>/speed` (the state) and `<name>/accel` (OpenSim's u-dot).
Run with `pip install opensim==4.6`:  python3 scripts/make_forward_dynamics_reference.py
"""
import os
import opensim as osim

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
shared = os.path.join(repo, "testdata")  # the repository's test data (testdata/PROVENANCE.tsv)
d = os.path.join(shared, "opensim-reference", "thoracoscapular")
model = osim.Model(os.path.join(d, "tsm_thoraxlocked.osim"))
s = model.initSystem()
for i in range(model.getMuscles().getSize()):
    m = model.getMuscles().get(i)
    m.overrideActuation(s, True)
    m.setOverrideActuation(s, 0.0)
states = osim.Storage(os.path.join(d, "results", "so_nodevice", "so_nodevice_states_used.sto"))
labels = states.getColumnLabels()
names = [labels.get(j) for j in range(1, labels.getSize())]
cs = model.getCoordinateSet()
coords = [cs.get(i).getName() for i in range(cs.getSize())]
rows = []
for r in range(0, states.getSize(), 10):
    sv = states.getStateVector(r)
    data = sv.getData()
    for j, n in enumerate(names):
        parts = n.split("/")
        if len(parts) == 5 and parts[1] == "jointset" and parts[4] in ("value", "speed"):
            c = cs.get(parts[3])
            if parts[4] == "value":
                c.setValue(s, data.get(j), False)
            else:
                c.setSpeedValue(s, data.get(j))
    s.setTime(sv.getTime())
    model.realizeAcceleration(s)
    row = [sv.getTime()]
    for n in coords:
        c = cs.get(n)
        row += [c.getValue(s), c.getSpeedValue(s), c.getAccelerationValue(s)]
    rows.append(row)
cols = []
for n in coords:
    cols += ["%s/value" % n, "%s/speed" % n, "%s/accel" % n]
out = os.path.join(repo, "crates", "sinew-analyses", "tests", "data", "tsm_forward_dynamics.sto")
with open(out, "w") as f:
    f.write("tsm_forward_dynamics\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nendheader\n" % (len(rows), len(cols) + 1))
    f.write("\t".join(["time"] + cols) + "\n")
    for row in rows:
        f.write("\t".join("%.17g" % v for v in row) + "\n")
print("wrote", out, len(rows), "rows")
