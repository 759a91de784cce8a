<?xml version="1.0" encoding="UTF-8" ?>
<!-- MuscleAnalysis of Rajagopal2016 with knee_angle_r locked at 0.5 rad (the model file and the
     motion are staged beside this setup by scripts/make_locked_moment_arm_reference.py and by the
     test conformance_locked_moment_arms): the patella coordinate knee_angle_r_beta is coupled to the
     locked knee, so its coupling vector depends on whether OpenSim's moment-arm solver has already
     removed the knee's lock (it does so the first time it computes about the knee, and keeps it
     removed): in this list order the first frame has no motion (NaN), the later ones do. -->
<OpenSimDocument Version="40000">
	<AnalyzeTool name="raj_kneelocked">
		<model_file>raj_kneelocked.osim</model_file>
		<results_directory>opensim</results_directory>
		<output_precision>10</output_precision>
		<initial_time>0</initial_time>
		<final_time>0.05</final_time>
		<AnalysisSet name="Analyses">
			<objects>
				<MuscleAnalysis name="MuscleAnalysis">
					<on>true</on>
					<muscle_list>vasint_r vaslat_r recfem_r semimem_r bflh_r gasmed_r soleus_r tibant_r</muscle_list>
					<moment_arm_coordinate_list>knee_angle_r_beta knee_angle_r hip_flexion_r ankle_angle_r</moment_arm_coordinate_list>
					<compute_moments>true</compute_moments>
				</MuscleAnalysis>
			</objects>
			<groups />
		</AnalysisSet>
		<coordinates_file>raj_kneelocked_motion.mot</coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
