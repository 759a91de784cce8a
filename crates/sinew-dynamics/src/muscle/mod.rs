//! Muscle force laws with a rigid tendon, as OpenSim static optimization uses them.
