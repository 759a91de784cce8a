//! sinew-kinematics
