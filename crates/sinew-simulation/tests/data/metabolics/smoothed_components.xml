<Bhargava2004SmoothedMuscleMetabolics name="smoothed_tanh">
				<!--Metabolic parameters for each muscle.-->
				<muscle_parameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="hamstrings_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/hamstrings_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="bifemsh_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/bifemsh_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="glut_max_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/glut_max_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="iliopsoas_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/iliopsoas_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="rect_fem_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/rect_fem_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="vasti_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/vasti_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="gastroc_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/gastroc_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="soleus_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/soleus_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="tib_ant_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/tib_ant_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="hamstrings_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/hamstrings_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="bifemsh_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/bifemsh_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="glut_max_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/glut_max_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="iliopsoas_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/iliopsoas_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="rect_fem_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/rect_fem_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="vasti_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/vasti_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="gastroc_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/gastroc_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="soleus_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/soleus_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="tib_ant_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/tib_ant_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
				</muscle_parameters>
				<!--Specify whether to use a force dependent shortening proportionality constant (default is false).-->
				<use_force_dependent_shortening_prop_constant>false</use_force_dependent_shortening_prop_constant>
				<!--Specify whether negative mechanical work will be included in mechanicalWorkRate (default is true).-->
				<include_negative_mechanical_work>true</include_negative_mechanical_work>
				<!--An optional flag that allows the user to explicitly specify whether a smooth approximation of the metabolic energy model should be used (default is false).-->
				<use_smoothing>true</use_smoothing>
				<!--An optional flag that allows the user to explicitly specify what type of smoothing to use ('tanh' or 'huber'; default is 'tanh').-->
				<smoothing_type>tanh</smoothing_type>
			</Bhargava2004SmoothedMuscleMetabolics>
<Bhargava2004SmoothedMuscleMetabolics name="smoothed_huber">
				<!--Metabolic parameters for each muscle.-->
				<muscle_parameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="hamstrings_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/hamstrings_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="bifemsh_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/bifemsh_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="glut_max_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/glut_max_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="iliopsoas_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/iliopsoas_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="rect_fem_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/rect_fem_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="vasti_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/vasti_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="gastroc_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/gastroc_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="soleus_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/soleus_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="tib_ant_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/tib_ant_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="hamstrings_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/hamstrings_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="bifemsh_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/bifemsh_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="glut_max_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/glut_max_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="iliopsoas_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/iliopsoas_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="rect_fem_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/rect_fem_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="vasti_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/vasti_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="gastroc_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/gastroc_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="soleus_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/soleus_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="tib_ant_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/tib_ant_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
				</muscle_parameters>
				<!--Specify whether to use a force dependent shortening proportionality constant (default is false).-->
				<use_force_dependent_shortening_prop_constant>true</use_force_dependent_shortening_prop_constant>
				<!--Specify whether negative mechanical work will be included in mechanicalWorkRate (default is true).-->
				<include_negative_mechanical_work>false</include_negative_mechanical_work>
				<!--An optional flag that allows the user to explicitly specify whether a smooth approximation of the metabolic energy model should be used (default is false).-->
				<use_smoothing>true</use_smoothing>
				<!--An optional flag that allows the user to explicitly specify what type of smoothing to use ('tanh' or 'huber'; default is 'tanh').-->
				<smoothing_type>huber</smoothing_type>
			</Bhargava2004SmoothedMuscleMetabolics>
<Bhargava2004SmoothedMuscleMetabolics name="sharp">
				<!--Metabolic parameters for each muscle.-->
				<muscle_parameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="hamstrings_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/hamstrings_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="bifemsh_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/bifemsh_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="glut_max_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/glut_max_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="iliopsoas_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/iliopsoas_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="rect_fem_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/rect_fem_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="vasti_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/vasti_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="gastroc_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/gastroc_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="soleus_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/soleus_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="tib_ant_r">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/tib_ant_r</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="hamstrings_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/hamstrings_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.48999999999999999</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="bifemsh_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/bifemsh_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.53000000000000003</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="glut_max_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/glut_max_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.55000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="iliopsoas_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/iliopsoas_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="rect_fem_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/rect_fem_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.39000000000000001</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="vasti_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/vasti_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.5</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="gastroc_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/gastroc_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.54000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="soleus_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/soleus_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.80000000000000004</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
					<Bhargava2004SmoothedMuscleMetabolics_MuscleParameters name="tib_ant_l">
						<!--Path to a Component that satisfies the Socket 'muscle' of type Muscle (description: The muscle to which the Bhargava2004SmoothedMuscleMetabolics is connected.).-->
						<socket_muscle>/forceset/tib_ant_l</socket_muscle>
						<!--The specific tension of the muscle (Pascals (N/m^2), default is 0.25e6).-->
						<specific_tension>250000</specific_tension>
						<!--Ratio of slow twitch fibers in the muscle (must be between 0 and 1, default is 0.5).-->
						<ratio_slow_twitch_fibers>0.69999999999999996</ratio_slow_twitch_fibers>
						<!--An optional flag that allows the user to explicitly specify a muscle mass. If set to true, the 'provided_muscle_mass' property must be specified (default is false).-->
						<use_provided_muscle_mass>false</use_provided_muscle_mass>
					</Bhargava2004SmoothedMuscleMetabolics_MuscleParameters>
				</muscle_parameters>
				<!--Specify whether to use a force dependent shortening proportionality constant (default is false).-->
				<use_force_dependent_shortening_prop_constant>false</use_force_dependent_shortening_prop_constant>
				<!--Specify whether negative mechanical work will be included in mechanicalWorkRate (default is true).-->
				<include_negative_mechanical_work>true</include_negative_mechanical_work>
				<!--An optional flag that allows the user to explicitly specify whether a smooth approximation of the metabolic energy model should be used (default is false).-->
				<use_smoothing>false</use_smoothing>
				<!--An optional flag that allows the user to explicitly specify what type of smoothing to use ('tanh' or 'huber'; default is 'tanh').-->
				<smoothing_type>tanh</smoothing_type>
			</Bhargava2004SmoothedMuscleMetabolics>
