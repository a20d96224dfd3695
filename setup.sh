#!/usr/bin/env bash
# Installs the Debian packages Grasp Studio needs (only those missing), configures and builds, then
# runs what was asked:
#   ./setup.sh          install and build
#   ./setup.sh demo     ... then the main job on projects/demo (screenshots into out/demo)
#   ./setup.sh test     ... then every test
#   ./setup.sh bench    ... then build/grasp-bench
#   ./setup.sh sanitize install, build with ASan and UBSan in build-sanitize/ and run every test there
# Safe to rerun: with everything installed and built it takes seconds.
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(
  cmake make g++ pkg-config
  libimgui-dev libstb-dev libglfw3-dev
  libegl-dev libegl1-mesa-dev libgl-dev libgl1-mesa-dri
  libopencv-dev libopencv-contrib-dev libeigen3-dev libassimp-dev
  libsqlite3-dev sqlite3
  libgtest-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev
  libpcl-dev libnanoflann-dev
  liburdfdom-dev liborocos-kdl-dev
  ros-core libroscpp-dev libtrajectory-msgs-dev libsensor-msgs-dev librosbag-storage-dev
  libfreenect-dev libopenni2-dev python3
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
if ((${#missing[@]})); then
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [[ "${1:-build}" == sanitize ]]; then
  # AddressSanitizer and UndefinedBehaviorSanitizer over everything, in a build of their own.
  if [[ ! -f build-sanitize/CMakeCache.txt ]]; then
    cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRASP_SANITIZE=ON
  fi
  cmake --build build-sanitize -j"$(nproc)"
  # Leak checking is off: Debian's Qt (through VTK), assimp and Mesa's GL drivers leak at exit.
  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)"
  exit
fi

if [[ ! -f build/CMakeCache.txt ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo
fi
cmake --build build -j"$(nproc)"

case "${1:-build}" in
  build) ;;
  demo)
    build/grasp-studio prepare projects/demo
    build/grasp-studio teach projects/demo --out out/demo/teach --reach
    build/grasp-studio headless --script projects/demo/screenshots.json --out out/demo
    echo "setup: the teach report is out/demo/teach/report.html; the studio's screenshots are in out/demo/"
    ;;
  test)
    ctest --test-dir build --output-on-failure -j"$(nproc)"
    ;;
  bench)
    build/grasp-bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
    ;;
  *)
    echo "usage: ./setup.sh [build|demo|test|bench|sanitize]" >&2
    exit 2
    ;;
esac
