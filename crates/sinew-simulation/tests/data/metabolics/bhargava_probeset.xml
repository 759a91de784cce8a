<ProbeSet name="probeset">
			<objects>
				<Umberger2010MuscleMetabolicsProbe name="metabolics">
					<!--Flag indicating whether the Probe is Enabled.-->
					<enabled>true</enabled>
					<!--The operation to perform on the probe input value: 'value'(no operation, just return the probe value), 'integrate', 'differentiate', 'minimum', 'minabs', 'maximum', 'maxabs'.-->
					<probe_operation>value</probe_operation>
					<!--Array of initial conditions to be specified if the 'integrate' operation is selected. Note that the size of initial conditions must be the same size as the data being integrated, otherwise an exception will be thrown.-->
					<initial_conditions_for_integration>0</initial_conditions_for_integration>
					<!--Specify whether activation & maintenance heat rate is to be calculated (true/false).-->
					<activation_maintenance_rate_on>true</activation_maintenance_rate_on>
					<!--Specify whether shortening heat rate is to be calculated (true/false).-->
					<shortening_rate_on>true</shortening_rate_on>
					<!--Specify whether basal heat rate is to be calculated (true/false).-->
					<basal_rate_on>false</basal_rate_on>
					<!--Specify whether mechanical work rate is to be calculated (true/false).-->
					<mechanical_work_rate_on>true</mechanical_work_rate_on>
					<!--Aerobic scale factor (S=1.0 for primarily anaerobic conditions and S=1.5 for primarily aerobic conditions. See Umberger et al., (2003).-->
					<aerobic_factor>1.5</aerobic_factor>
					<!--If set to false, the individual muscle metabolics, basal rate, and total summation will be reported. If set to true, only the total summation will be reported.-->
					<report_total_metabolics_only>false</report_total_metabolics_only>
					<!--A set containing, for each muscle, the parameters required to calculate muscle metabolic power.-->
					<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
						<objects>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="hamstrings_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="bifemsh_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="glut_max_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="iliopsoas_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="rect_fem_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="vasti_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="gastroc_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="soleus_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="tib_ant_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="hamstrings_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="bifemsh_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="glut_max_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="iliopsoas_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="rect_fem_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="vasti_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="gastroc_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="soleus_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="tib_ant_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
						</objects>
						<groups />
					</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
				</Umberger2010MuscleMetabolicsProbe>
				<Bhargava2004MuscleMetabolicsProbe name="bhargava">
					<!--Specify whether activation heat rate is to be calculated (true/false).-->
					<activation_rate_on>true</activation_rate_on>
					<!--Specify whether maintenance heat rate is to be calculated (true/false).-->
					<maintenance_rate_on>true</maintenance_rate_on>
					<!--Specify whether shortening heat rate is to be calculated (true/false).-->
					<shortening_rate_on>true</shortening_rate_on>
					<!--Specify whether basal heat rate is to be calculated (true/false).-->
					<basal_rate_on>true</basal_rate_on>
					<!--Specify whether mechanical work rate is to be calculated (true/false).-->
					<mechanical_work_rate_on>true</mechanical_work_rate_on>
					<!--If set to false, the individual muscle metabolics, basal rate, and total summation will be reported. If set to true, only the total summation will be reported.-->
					<report_total_metabolics_only>false</report_total_metabolics_only>
					<!--A set containing, for each muscle, the parameters required to calculate muscle metabolic power.-->
					<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
						<objects>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="hamstrings_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="bifemsh_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="glut_max_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="iliopsoas_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="rect_fem_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="vasti_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="gastroc_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="soleus_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="tib_ant_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="hamstrings_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="bifemsh_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="glut_max_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="iliopsoas_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="rect_fem_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="vasti_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="gastroc_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="soleus_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="tib_ant_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>40</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>133</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>74</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>111</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
						</objects>
						<groups />
					</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
				</Bhargava2004MuscleMetabolicsProbe>
				<Bhargava2004MuscleMetabolicsProbe name="bhargava_force">
					<!--Specify whether activation heat rate is to be calculated (true/false).-->
					<activation_rate_on>true</activation_rate_on>
					<!--Specify whether maintenance heat rate is to be calculated (true/false).-->
					<maintenance_rate_on>true</maintenance_rate_on>
					<!--Specify whether shortening heat rate is to be calculated (true/false).-->
					<shortening_rate_on>true</shortening_rate_on>
					<!--Specify whether basal heat rate is to be calculated (true/false).-->
					<basal_rate_on>false</basal_rate_on>
					<!--Specify whether mechanical work rate is to be calculated (true/false).-->
					<mechanical_work_rate_on>true</mechanical_work_rate_on>
					<!--Specify whether to use a force dependent shortening proportionality constant (true/false).-->
					<use_force_dependent_shortening_prop_constant>true</use_force_dependent_shortening_prop_constant>
					<!--Specify whether negative mechanical work will be included in Wdot (true/false).-->
					<include_negative_mechanical_work>false</include_negative_mechanical_work>
					<!--If set to false, the individual muscle metabolics, basal rate, and total summation will be reported. If set to true, only the total summation will be reported.-->
					<report_total_metabolics_only>true</report_total_metabolics_only>
					<!--A set containing, for each muscle, the parameters required to calculate muscle metabolic power.-->
					<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
						<objects>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="hamstrings_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="bifemsh_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="glut_max_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="iliopsoas_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="rect_fem_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="vasti_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="gastroc_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="soleus_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="tib_ant_r">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="hamstrings_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="bifemsh_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="glut_max_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="iliopsoas_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="rect_fem_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="vasti_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="gastroc_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="soleus_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter name="tib_ant_l">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
								<!--Activation constant for slow twitch fibers (W/kg).-->
								<activation_constant_slow_twitch>45</activation_constant_slow_twitch>
								<!--Activation constant for fast twitch fibers (W/kg).-->
								<activation_constant_fast_twitch>130</activation_constant_fast_twitch>
								<!--Maintenance constant for slow twitch fibers (W/kg).-->
								<maintenance_constant_slow_twitch>70</maintenance_constant_slow_twitch>
								<!--Maintenance constant for fast twitch fibers (W/kg).-->
								<maintenance_constant_fast_twitch>115</maintenance_constant_fast_twitch>
							</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameter>
						</objects>
						<groups />
					</Bhargava2004MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
				</Bhargava2004MuscleMetabolicsProbe>
			</objects>
		</ProbeSet>
