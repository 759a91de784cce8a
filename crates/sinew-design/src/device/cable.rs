//! Cable (OpenSim `PathActuator`): tension along a path, either an SO actuator with an
//! optimal force (tension = control x optimal force, control >= 0: cables only pull) or a
//! prescribed tension profile over time.

use super::{add_path_force, interpolate, update_path, DeviceFrame, FrameContext};
use sinew_kinematics::path::{CompiledPath, PathData};

/// A cable with bound parameters.
#[derive(Clone, Debug)]
pub struct Cable {
    /// Name.
    pub name: String,
    /// Compiled path.
    pub path: CompiledPath,
    /// Optimal force, N (tension per unit control).
    pub optimal_force_n: f64,
    /// Prescribed tension `[[t, N], ...]` instead of SO control.
    pub tension_profile: Option<Vec<[f64; 2]>>,
}

impl Cable {
    /// Prescribed: adds the tension's generalized force. Controlled: fills `column`.
    pub fn evaluate(&self, ctx: &FrameContext, data: &mut PathData, gen: &mut [f64], column: &mut [f64]) -> DeviceFrame {
        update_path(ctx, &self.path, data);
        match &self.tension_profile {
            Some(t) => {
                let tension = interpolate(t, ctx.time).max(0.0);
                add_path_force(data, tension, gen);
                DeviceFrame { force: tension, length: data.length_m, speed: data.lengthening_speed_mps, power_w: tension * data.lengthening_speed_mps }
            }
            None => {
                for (c, u) in column.iter_mut().zip(&data.unit_generalized_force) {
                    *c = self.optimal_force_n * u;
                }
                DeviceFrame { force: self.optimal_force_n, length: data.length_m, speed: data.lengthening_speed_mps, power_w: 0.0 }
            }
        }
    }
}
