<ProbeSet name="probeset">
			<objects>
				<Umberger2010MuscleMetabolicsProbe name="metabolics">
					<!--Specify whether activation & maintenance heat rate is to be calculated (true/false).-->
					<activation_maintenance_rate_on>true</activation_maintenance_rate_on>
					<!--Specify whether shortening heat rate is to be calculated (true/false).-->
					<shortening_rate_on>true</shortening_rate_on>
					<!--Specify whether basal heat rate is to be calculated (true/false).-->
					<basal_rate_on>true</basal_rate_on>
					<!--Specify whether mechanical work rate is to be calculated (true/false).-->
					<mechanical_work_rate_on>true</mechanical_work_rate_on>
					<!--If set to false, the individual muscle metabolics, basal rate, and total summation will be reported. If set to true, only the total summation will be reported.-->
					<report_total_metabolics_only>false</report_total_metabolics_only>
					<!--A set containing, for each muscle, the parameters required to calculate muscle metabolic power.-->
					<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
						<objects>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="muscle1">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
							<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="muscle2">
								<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1).-->
								<ratio_slow_twitch_fibers>0.59999999999999998</ratio_slow_twitch_fibers>
								<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the <provided_muscle_mass> property must be specified.-->
								<use_provided_muscle_mass>false</use_provided_muscle_mass>
							</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
						</objects>
						<groups />
					</Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
				</Umberger2010MuscleMetabolicsProbe>
			</objects>
			<groups />
		</ProbeSet>
