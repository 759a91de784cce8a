//! Passive exotendon: OpenSim's `PathSpring` law along a wrapped path,
//! `T = k max(0, L - L0) (1 + d L-dot)`, tension only.

use super::{add_path_force, update_path, DeviceFrame, FrameContext};
use sinew_kinematics::path::{CompiledPath, PathData};

/// An exotendon with bound parameters.
#[derive(Clone, Debug)]
pub struct Exotendon {
    /// Name.
    pub name: String,
    /// Compiled path.
    pub path: CompiledPath,
    /// Stiffness, N/m.
    pub stiffness_npm: f64,
    /// Rest length, m.
    pub rest_length_m: f64,
    /// Dissipation, s/m.
    pub dissipation_spm: f64,
}

impl Exotendon {
    /// Adds the tension's generalized force.
    pub fn evaluate(&self, ctx: &FrameContext, data: &mut PathData, gen: &mut [f64]) -> DeviceFrame {
        update_path(ctx, &self.path, data);
        let stretch = (data.length_m - self.rest_length_m).max(0.0);
        let tension = (self.stiffness_npm * stretch * (1.0 + self.dissipation_spm * data.lengthening_speed_mps)).max(0.0);
        if tension > 0.0 {
            add_path_force(data, tension, gen);
        }
        DeviceFrame { force: tension, length: data.length_m, speed: data.lengthening_speed_mps, power_w: tension * data.lengthening_speed_mps }
    }
}
