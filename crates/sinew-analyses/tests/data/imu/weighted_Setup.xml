<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<IMUInverseKinematicsTool>
		<!--The tutorial's IMU IK setup with orientation weights (the feet IMUs off, as in opensim-core's testOpenSense, and the torso IMU weighted 3), over 10.5-12 s. Read from the tutorial folder by scripts/make_imu_reference.py and conformance_imu.rs.-->
		<results_directory>weighted</results_directory>
		<time_range>10.5 12</time_range>
		<output_motion_file>weighted_motion.mot</output_motion_file>
		<report_errors>true</report_errors>
		<sensor_to_opensim_rotations>-1.5707963267948966 0 0</sensor_to_opensim_rotations>
		<orientations_file>walking_orientations.sto</orientations_file>
		<OrientationWeightSet name="orientation_weights">
			<objects>
				<OrientationWeight name="calcn_r_imu">
					<weight>0</weight>
				</OrientationWeight>
				<OrientationWeight name="calcn_l_imu">
					<weight>0</weight>
				</OrientationWeight>
				<OrientationWeight name="torso_imu">
					<weight>3</weight>
				</OrientationWeight>
			</objects>
		</OrientationWeightSet>
	</IMUInverseKinematicsTool>
</OpenSimDocument>
