#!/usr/bin/env python3
"""Copy the test data sinew's tests read into `testdata/` and write one provenance record per file.

Data only (models, motions, setups, ground reactions, OpenSim outputs) is copied; scripts, READMEs
and prose of the source folders are not. Every copied file gets a row in
`testdata/PROVENANCE.tsv`: the path in `testdata/`, the source repository, the commit, the path in
that repository, how the file was made, and the credits of the model it belongs to.

Usage: python3 scripts/import_testdata.py [--shared ../shared]

The sources are two read-only snapshots:
- `opensim-reference/`: files of opensim-org/opensim-core at the commit named in its manifest, and
  outputs of OpenSim 4.6 (the PyPI wheel `opensim==4.6`, build 4.6-2026-06-22-85aaf64) on them;
- `opensim-models/`: the public opensim-org/opensim-models repository at commit 20a888b9.
Rerunning the script reproduces `testdata/` exactly (the test `testdata_provenance` checks that
every file has a record and every record a file, with matching sizes and SHA-256).
"""
import argparse
import hashlib
import re
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "testdata"

MODELS_REPO = "opensim-org/opensim-models"
MODELS_COMMIT = "20a888b9655e73fb84963d6e03eee3752cf6074b"
CORE_REPO = "opensim-org/opensim-core"
OPENSIM = "OpenSim 4.6 (pip opensim==4.6, 4.6-2026-06-22-85aaf64)"

# opensim-reference: everything but scripts and prose.
REFERENCE_SKIP_DIRS = {"scripts", "out"}
REFERENCE_SKIP_FILES = {".gitignore", "README.md", "summary_tables.md", "MANIFEST.txt", "model_components.md"}
# Run logs and summaries the snapshot's own scripts wrote (documents, not read by any test).
REFERENCE_SKIP_NAMES = ("log.txt", "summary_", "model_inventory.json", "model_components.json")

# opensim-models: every model, plus the inputs of the ID / SO / JR / IK / Scale setups of these folders
# (not their OutputReference results, which older OpenSim versions made).
MODEL_DATA_DIRS = [
    "Pipelines/Gait2354_Simbody",
    "Pipelines/Gait2392_Simbody",
    "Pipelines/Gait10dof18musc",
    "Tutorials/Estimating_Joint_Reaction_Loads",
    "Tutorials/Working_with_Static_Optimization",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/ID",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/IK",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/ExperimentalData",
    # Lab data to a subject (Scale, marker IK, OpenSense IMU IK, EMG).
    "Pipelines/Hamner",
    "Pipelines/Leg39",
    "Pipelines/Rajagopal/ExpData",
    "Pipelines/Rajagopal/IK",
    "Pipelines/Rajagopal/ID",
    "Pipelines/Rajagopal/Scale",
    "Tutorials/Inverese_Kinematics_with_IMUs",
]
# Files inside OutputReference folders that the setups above read as inputs.
MODEL_EXTRA_FILES = [
    "Pipelines/Gait2392_Simbody/OutputReference/subject01_walk1_ik.mot",
    # Scale / IK outputs the gait ID setups read beside them (conformance_gait_id stages them).
    "Pipelines/Gait2392_Simbody/OutputReference/subject01_simbody.osim",
    "Pipelines/Gait10dof18musc/OutputReference/IK/subject01_walk_IK.mot",
    # A running motion of the Hamner model (locked subtalar/mtp/wrist): locked-coordinate moment arms.
    "Pipelines/Hamner/outputReference/ResultsIK/subject02_running_ik.mot",
    # CMC states and controls the metabolics tutorial's probes are evaluated on (OpenSim 4.6 reruns
    # the probes on them; the shipped probe files are not a reference).
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC/walk_subject_states.sto",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC/walk_subject_controls.sto",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC_AnkleSpring/walk_subject_states.sto",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC_AnkleSpring/walk_subject_controls.sto",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC_PathActuator/walk_subject_states.sto",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC_PathActuator/walk_subject_controls.sto",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC_PathSpring/walk_subject_states.sto",
    "Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/ResultsCMC_PathSpring/walk_subject_controls.sto",
    # gait2354's ForwardTool setup reads CMC's initial states and controls.
    "Pipelines/Gait2354_Simbody/OutputReference/ResultsCMC/subject01_walk1_states.sto",
    "Pipelines/Gait2354_Simbody/OutputReference/ResultsCMC/subject01_walk1_controls.xml",
    "Pipelines/Gait2354_Simbody/OutputReference/subject01_simbody_adjusted.osim",
    # The shipped forward setup whose <model_file/> is empty (OpenSim 4.6 refuses it too).
    "Models/BouncingBlock/run_forward_bouncingBlock.xml",
]
DATA_SUFFIXES = {".osim", ".xml", ".mot", ".sto", ".trc", ".anc"}


def sha256(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def credits_of(osim: Path) -> str:
    """The model's `<credits>` text (one line), or '-'."""
    try:
        text = osim.read_text(errors="replace")
    except OSError:
        return "-"
    m = re.search(r"<credits>(.*?)</credits>", text, re.S)
    if not m or not m.group(1).strip():
        return "-"
    return " ".join(m.group(1).split()).replace("\t", " ")


def folder_credits(src_dir: Path) -> str:
    """Credits of the first model in a folder or its parents (for data files beside a model)."""
    d = src_dir
    for _ in range(3):
        for m in sorted(d.glob("*.osim")):
            c = credits_of(m)
            if c != "-":
                return f"{m.name}: {c}"
        d = d.parent
    return "-"


def reference_manifest(ref: Path):
    """package path -> (repository, commit, repository path) for files copied from opensim-core,
    and folder prefix -> generating note for OpenSim 4.6 outputs."""
    copied, generated = {}, []
    for line in (ref / "MANIFEST.txt").read_text().splitlines():
        if line.startswith("#"):
            m = re.match(r"#\s+(\S+)\s+scripts/(\S+)", line)
            if m and "/" in m.group(1):
                generated.append((m.group(1).rstrip("*"), m.group(2)))
            continue
        cols = line.split("\t")
        if len(cols) >= 4:
            copied[cols[0]] = (cols[1], cols[2], cols[3])
    return copied, generated


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shared", default=str(ROOT.parent / "shared"))
    args = ap.parse_args()
    shared = Path(args.shared)
    ref = shared / "opensim-reference"
    models = shared / "opensim-models"
    if OUT.exists():
        shutil.rmtree(OUT)
    rows = []

    copied, generated = reference_manifest(ref)
    for src in sorted(ref.rglob("*")):
        rel = src.relative_to(ref)
        if not src.is_file() or rel.parts[0] in REFERENCE_SKIP_DIRS or src.name in REFERENCE_SKIP_FILES or src.name.startswith(REFERENCE_SKIP_NAMES):
            continue
        dst = OUT / "opensim-reference" / rel
        key = rel.as_posix()
        if key in copied:
            repo, commit, rpath = copied[key]
            how = "copied unchanged"
        else:
            repo, commit, rpath = "-", "-", "-"
            how = f"output of {OPENSIM} on the files beside it (opensim-reference snapshot, {key})"
            for prefix, script in generated:
                if key.startswith(prefix.replace("**", "")):
                    how = f"output of {OPENSIM}, made by the opensim-reference snapshot's {script}"
                    break
        rows.append((dst, src, repo, commit, rpath, how, credits_of(src) if src.suffix == ".osim" else folder_credits(src.parent)))

    picked = [p for p in models.rglob("*.osim")]
    for d in MODEL_DATA_DIRS:
        for p in (models / d).rglob("*"):
            if p.is_file() and p.suffix in DATA_SUFFIXES and "OutputReference" not in p.parts and "outputReference" not in p.parts:
                picked.append(p)
    picked += [models / f for f in MODEL_EXTRA_FILES]
    for src in sorted(set(picked)):
        rel = src.relative_to(models)
        dst = OUT / "opensim-models" / rel
        credits = credits_of(src) if src.suffix == ".osim" else folder_credits(src.parent)
        rows.append((dst, src, MODELS_REPO, MODELS_COMMIT, rel.as_posix(), "copied unchanged", credits))

    with_header = ["path\tbytes\tsha256\trepository\tcommit\trepository_path\thow\tcredits"]
    for dst, src, repo, commit, rpath, how, credits in rows:
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dst)
        rel = dst.relative_to(OUT).as_posix()
        with_header.append("\t".join([rel, str(dst.stat().st_size), sha256(dst), repo, commit, rpath, how, credits]))
    (OUT / "PROVENANCE.tsv").write_text("\n".join(with_header) + "\n")
    total = sum(int(r.split("\t")[1]) for r in with_header[1:])
    print(f"{len(rows)} files, {total / 1e6:.1f} MB in {OUT}")


if __name__ == "__main__":
    main()
