<?xml version="1.0" encoding="UTF-8" ?>
<!-- A 2 kg box held in the hand (scripts/make_shoulder_lift_motion.py). -->
<OpenSimDocument Version="40000">
	<ExternalLoads name="box">
		<objects>
			<ExternalForce name="box"><applied_to_body>hand</applied_to_body><force_expressed_in_body>ground</force_expressed_in_body><point_expressed_in_body>hand</point_expressed_in_body><force_identifier>box_force_v</force_identifier><point_identifier>box_force_p</point_identifier><torque_identifier>box_torque_</torque_identifier><data_source_name>Unassigned</data_source_name></ExternalForce>
		</objects>
		<groups />
		<datafile>box.mot</datafile>
	</ExternalLoads>
</OpenSimDocument>
