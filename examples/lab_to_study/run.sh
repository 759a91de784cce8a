#!/bin/sh
# The lab-to-study example: scale gait2354 to subject01 from its static trial, then the hip
# exotendon study on the walking trial (IK inside the study). Outputs in out/ next to this file.
# SINEW names the binary (default: `sinew` on the PATH).
set -e
cd "$(dirname "$0")"
SINEW=${SINEW:-sinew}
P=../../testdata/opensim-models
# The setup's model_file (gait2354_simbody.osim next to it) is not shipped in the pipeline
# folder; the same model from Models/ is used.
"$SINEW" scale "$P/Pipelines/Gait2354_Simbody/subject01_Setup_Scale.xml" --model "$P/Models/Gait2354_Simbody/gait2354_simbody.osim" --out out/scale
"$SINEW" study lab_to_study.toml --out out/study
