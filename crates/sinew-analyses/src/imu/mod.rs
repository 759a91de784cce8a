//! OpenSense as OpenSim 4.6 does it: the IMU Placer (calibration of `<name>_imu` frames on the
//! model's bodies from one orientation sample at the model's default pose) and IMU inverse
//! kinematics (orientation tracking of those frames).
//!
//! - [`setup`]: the `<IMUPlacer>` and `<IMUInverseKinematicsTool>` setup files.
//! - [`placer`]: `IMUPlacer::run` (sensor-to-OpenSim rotation, heading correction from a base
//!   IMU, the frames' offsets) and the calibrated model written as a text insertion into the
//!   source document.
//! - [`ik`]: `IMUInverseKinematicsTool` (weights, time range, 4.6's fixed accuracy and locked
//!   translations) and its output files ([`output`]).
//!
//! Orientation data are read by [`sinew_model::io::orientations`].

pub mod ik;
pub mod output;
pub mod placer;
pub mod setup;

use sinew_model::io::orientations::{quat_to_rotation, rotation_to_quat, Orientations, OrientationsError, Quat};
use sinew_model::math::spatial::{rot_x, rot_y, rot_z, Mat3, Vec3};
use std::path::PathBuf;

/// A problem running the IMU Placer or IMU IK; every message names the file and the line, row
/// or element at fault.
#[derive(Debug, thiserror::Error)]
pub enum ImuError {
    /// The model or a setup file.
    #[error(transparent)]
    Model(#[from] sinew_model::Error),
    /// The orientation file cannot be read.
    #[error(transparent)]
    Orientations(#[from] OrientationsError),
    /// The orientation data do not fit the task (a line of the file at fault).
    #[error("{path}:{line}: {message}")]
    Data {
        /// The orientation file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The inputs do not fit together (e.g. no IMU column matches a model frame).
    #[error("{path}: {message}")]
    Invalid {
        /// The file at fault (orientation file, model or setup).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An output file cannot be written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The output file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
}

/// SimTK `Rotation(SpaceRotationSequence, a0, X, a1, Y, a2, Z)`: space-fixed X, then Y, then Z
/// (`R_z(a2) R_y(a1) R_x(a0)`), as OpenSense's `sensor_to_opensim_rotations` (rad).
pub fn space_fixed_xyz(angles_rad: &Vec3) -> Mat3 {
    rot_z(angles_rad.z) * rot_y(angles_rad.y) * rot_x(angles_rad.x)
}

/// OpenSense's `rotateOrientationTable`: every sample `q` becomes the quaternion of `R * R(q)`
/// (missing samples stay missing).
pub fn rotate_orientations(o: &mut Orientations, r: &Mat3) {
    for row in &mut o.quaternions {
        for q in row.iter_mut().flatten() {
            *q = rotate_quat(r, q);
        }
    }
}

fn rotate_quat(r: &Mat3, q: &Quat) -> Quat {
    rotation_to_quat(&(r * quat_to_rotation(q)))
}
