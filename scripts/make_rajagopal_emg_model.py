"""Writes examples/rajagopal_emg/rajagopal2016_walk_markers.osim: opensim-models' Rajagopal2016.osim
with the walking pipeline's pre-scale marker set (Pipelines/Rajagopal/Scale/markerset_walk_preScale.xml)
added, so that the walking trial's marker IK can run inside a study (examples/studies/rajagopal_walk_emg.toml).
Run from the repository root with OpenSim 4.6: python3.11 scripts/make_rajagopal_emg_model.py"""
import opensim as osim

root = "testdata/opensim-models"
model = osim.Model(f"{root}/Models/Rajagopal/Rajagopal2016.osim")
markers = osim.MarkerSet(f"{root}/Pipelines/Rajagopal/Scale/markerset_walk_preScale.xml")
model.updateMarkerSet(markers)
model.finalizeConnections()
model.printToXML("examples/rajagopal_emg/rajagopal2016_walk_markers.osim")
