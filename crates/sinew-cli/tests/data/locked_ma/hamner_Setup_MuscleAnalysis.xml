<?xml version="1.0" encoding="UTF-8" ?>
<!-- MuscleAnalysis of the Hamner full-body model over 7 frames of its running IK motion, with
     moment arms about its locked coordinates (subtalar, mtp, wrist) and three unlocked ones.
     Run by OpenSim 4.6 in scripts/make_locked_moment_arm_reference.py and by sinew in the test
     conformance_locked_moment_arms. -->
<OpenSimDocument Version="40000">
	<AnalyzeTool name="hamner_running">
		<model_file>../../../../../testdata/opensim-models/Models/Hamner/FullBodyModel_Hamner2010_v2_0.osim</model_file>
		<replace_force_set>false</replace_force_set>
		<force_set_files />
		<results_directory>opensim</results_directory>
		<output_precision>10</output_precision>
		<initial_time>1</initial_time>
		<final_time>1.1</final_time>
		<solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
		<AnalysisSet name="Analyses">
			<objects>
				<MuscleAnalysis name="MuscleAnalysis">
					<on>true</on>
					<start_time>1</start_time>
					<end_time>1.1</end_time>
					<step_interval>1</step_interval>
					<in_degrees>true</in_degrees>
					<muscle_list>all</muscle_list>
					<moment_arm_coordinate_list>subtalar_angle_r mtp_angle_r subtalar_angle_l mtp_angle_l wrist_flex_r wrist_dev_r wrist_flex_l wrist_dev_l hip_flexion_r knee_angle_r ankle_angle_r</moment_arm_coordinate_list>
					<compute_moments>true</compute_moments>
				</MuscleAnalysis>
			</objects>
			<groups />
		</AnalysisSet>
		<ControllerSet name="Controllers">
			<objects />
			<groups />
		</ControllerSet>
		<external_loads_file />
		<states_file />
		<coordinates_file>../../../../../testdata/opensim-models/Pipelines/Hamner/outputReference/ResultsIK/subject02_running_ik.mot</coordinates_file>
		<speeds_file />
		<lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
