"""Shared pieces of the OpenSim 4.6 forward-run reference scripts (imported, not run): OpenSim's
Manager with Runge-Kutta-Merson, the model's state variable names, and a states table writer.
"""
import opensim as osim


def state_names(model):
    """The model's state variable paths, in OpenSim's order."""
    return list(model.getStateVariableNames().getitem(i) for i in range(model.getNumStateVariables()))


def rkm_manager(model, state, accuracy):
    """A Manager with Runge-Kutta-Merson at `accuracy`, initialized at `state` (time 0; Simbody
    projects the state onto the constraints)."""
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    state.setTime(0.0)
    manager.initialize(state)
    return manager


def write_states(path, name, cols, rows, header_lines=()):
    """A Storage-style table (`version=1`, `inDegrees=no`, extra `key=value` header lines),
    values at 17 significant digits."""
    with open(path, "w") as f:
        f.write("%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\n" % (name, len(rows), len(cols)))
        for line in header_lines:
            f.write(line + "\n")
        f.write("endheader\n" + "\t".join(cols) + "\n")
        for row in rows:
            f.write("\t".join("%.17g" % v for v in row) + "\n")
