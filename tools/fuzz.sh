#!/usr/bin/env bash
# Runs one libFuzzer harness (fuzz/) for a number of minutes:
#   tools/fuzz.sh NAME MINUTES      e.g. tools/fuzz.sh pcd 30
#   tools/fuzz.sh --list            the harnesses
# Builds the harness with clang, AddressSanitizer and UndefinedBehaviorSanitizer in build-fuzz/
# (its own build, outside the default one and CI), starts from the seeds in fuzz/seeds/NAME plus the
# regression inputs in tests/data/fuzz/NAME, keeps the corpus it grows in build-fuzz/corpus/NAME,
# and writes any crash, hang or leak to build-fuzz/findings/NAME/. A finding becomes a regression
# input: copy it to tests/data/fuzz/NAME/ once fixed (the test fuzz_regressions replays them).
set -euo pipefail
cd "$(dirname "$0")/.."

HARNESSES=(observation_json grasp_json plan_json recording_json project_json pcd csv png board_json tum pcd_sequence rosbag)
if [[ "${1:-}" == "--list" ]]; then printf '%s\n' "${HARNESSES[@]}"; exit 0; fi
if [[ $# -ne 2 ]] || ! [[ "$2" =~ ^[0-9]+$ ]]; then
  echo "usage: tools/fuzz.sh NAME MINUTES   (tools/fuzz.sh --list names the harnesses)" >&2
  exit 2
fi
name=$1 minutes=$2
if ! printf '%s\n' "${HARNESSES[@]}" | grep -qx "$name"; then
  echo "tools/fuzz.sh: no harness '$name'; there are: ${HARNESSES[*]}" >&2
  exit 2
fi
command -v clang++ >/dev/null || { echo "tools/fuzz.sh: needs clang (apt-get install clang)" >&2; exit 1; }

if [[ ! -f build-fuzz/CMakeCache.txt ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRASP_FUZZ=ON
fi
cmake --build build-fuzz -j"$(nproc)" --target "fuzz_$name"

corpus=build-fuzz/corpus/$name findings=build-fuzz/findings/$name scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$corpus" "$findings"
seeds=()
for dir in "fuzz/seeds/$name" "tests/data/fuzz/$name"; do [[ -d $dir ]] && seeds+=("$dir"); done
echo "fuzz: $name for $minutes min; corpus $corpus, findings in $findings"
GRASP_FUZZ_TMP=$scratch "build-fuzz/fuzz/fuzz_$name" "$corpus" "${seeds[@]}" \
  -max_total_time=$((minutes * 60)) -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -artifact_prefix="$findings/" -print_final_stats=1 2>&1 | tee "build-fuzz/$name.log" | grep -E "^#|Done|ERROR|SUMMARY|stat::" | tail -n 30
echo "fuzz: findings: $(find "$findings" -type f | wc -l) (in $findings)"
