#!/usr/bin/env bash
# Writes one of every file docs/formats.md describes, with the real grasp-studio on small synthetic
# demonstrations, and checks each against the doc's tables (tools/check_formats.py): a field the
# tables do not list, or one they list that a file lacks, fails the test.
#   write_every_format.sh GRASP_STUDIO SOURCE_DIR SHARED_DATA_DIR WORK_DIR
set -euo pipefail
GS=$1 SRC=$2 SHARED=$3 W=$4
rm -rf "$W"
mkdir -p "$W"
run() { echo "+ grasp-studio $*"; "$GS" "$@" > "$W/last.log" 2>&1 || { cat "$W/last.log"; echo "failed: grasp-studio $*"; exit 1; }; }

# A tiny project: a box demonstration and the box moved, with a small seeded database; teach writes
# observation.json, grasp.json, plan.json, sim.json and report.json.
P=$W/project
mkdir -p "$P"
cat > "$P/project.json" <<'JSON'
{"format": "grasp-studio-project", "version": 1, "name": "formats", "description": "every format, once",
 "recordings": [
  {"name": "box_7", "path": "recordings/box_7",
   "generator": {"kind": "virtual-kinect", "object": "box", "grasp": 7, "seed": 100, "object_pose": [0.52, 0.0, 0.0], "frames": 40}},
  {"name": "box_moved", "path": "recordings/box_moved",
   "generator": {"kind": "virtual-kinect", "object": "box", "with_hand": false, "seed": 200, "object_pose": [0.4, 0.12, 30.0], "frames": 10}}],
 "database": "hand_poses.sqlite",
 "settings": {"work_area_W": {"min": [0.15, -0.4, -0.13], "max": [0.7, 0.4, 0.35]}}}
JSON
run db init "$P/hand_poses.sqlite"
run db seed "$P/hand_poses.sqlite" --per-type 2
run prepare "$P"
run teach "$P" --out "$P/teach"
T=$P/teach/box_7
for f in observation.json grasp.json plan.json sim.json; do
  [[ -f $T/$f ]] || { echo "teach wrote no $f for box_7 (see $P/teach/report.json)"; exit 1; }
done

# The single commands' files.
REC=$P/recordings/box_7
run observe "$REC" --out "$W/observation_without_db.json"
run map "$REC/truth.json" --out "$W/grasp_from_truth.json"
run dispatch "$T/plan.json" --to "file:$W/dispatch"
run object-pose "$REC" --out "$W/object-pose.json"
run assets --out "$W/assets"
run db export "$P/hand_poses.sqlite" "$W/export"
run reach "$T/grasp.json" --x 0.30 0.40 --y 0 0 --step 0.10 --yaw 0 --out "$W/reach"
run synth --object box --no-hand --frames 3 --board "$SRC/assets/boards/hiro_table.json" --out "$W/boarded"
run calibrate "$W/boarded" --board "$SRC/assets/boards/hiro_table.json"
files=(
  recording.json="$REC/recording.json" recording.json="$P/recordings/box_moved/recording.json"
  truth.json="$REC/truth.json" truth.json="$P/recordings/box_moved/truth.json"
  observation.json="$T/observation.json" observation.json="$W/observation_without_db.json"
  grasp.json="$T/grasp.json" grasp.json="$W/grasp_from_truth.json"
  plan.json="$T/plan.json" sim.json="$T/sim.json" trajectory.json="$W/dispatch/trajectory.json"
  report.json="$P/teach/report.json" project.json="$P/project.json" project.json="$SRC/projects/demo/project.json"
  screenshots.json="$SRC/projects/demo/screenshots.json" OBJECT.json="$W/assets/box.json"
  object-pose.json="$W/object-pose.json" samples.csv="$W/export/samples.csv" reach.json="$W/reach/reach.json"
  BOARD.json="$SRC/assets/boards/hiro_table.json" calibration.json="$W/boarded/calibration.json"
  recording.json="$W/boarded/recording.json"
)
# segment needs a real cloud: the shared data's, where it is there.
CLOUD=$SHARED/pcl/table_scene_mug_stereo_textured.pcd
if [[ -f $CLOUD ]]; then
  run segment "$CLOUD" --out "$W/segment"
  files+=(segmentation.json="$W/segment/table_scene_mug_stereo_textured.segmentation.json")
else
  echo "note: $CLOUD is absent (../shared/data): segmentation.json is not checked"
fi
python3 "$SRC/tools/check_formats.py" "$SRC/docs/formats.md" "${files[@]}"
