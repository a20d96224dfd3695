# Every fuzz harness, once: NAME SOURCE READER FILE (the source's reader, picked by
# GRASP_FUZZ_READER, and the file the fuzzer's bytes are written to). fuzz/CMakeLists.txt builds
# them for libFuzzer; tests/CMakeLists.txt builds them into fuzz_replay for the regression inputs.
set(GRASP_FUZZ_HARNESSES
  observation_json fuzz_json_readers.cpp 1 observation.json
  grasp_json       fuzz_json_readers.cpp 2 grasp.json
  plan_json        fuzz_json_readers.cpp 3 plan.json
  recording_json   fuzz_files.cpp        1 rec/recording.json
  project_json     fuzz_files.cpp        2 project/project.json
  pcd              fuzz_files.cpp        3 cloud.pcd
  csv              fuzz_files.cpp        4 import.csv
  png              fuzz_files.cpp        5 frame.png
  board_json       fuzz_files.cpp        6 board.json
  tum              fuzz_importers.cpp    1 tum
  pcd_sequence     fuzz_importers.cpp    2 pcd
  rosbag           fuzz_importers.cpp    3 input.bag)
set(GRASP_FUZZ_DIR ${CMAKE_CURRENT_LIST_DIR})  # a macro's CMAKE_CURRENT_LIST_DIR is its caller's
set(GRASP_FUZZ_LIBRARIES grasp_capture grasp_robot grasp_db grasp_perception grasp_engine)

# Calls grasp_fuzz_harness(NAME SOURCE READER FILE) for each; the caller defines it.
macro(grasp_for_each_fuzz_harness)
  set(_rest ${GRASP_FUZZ_HARNESSES})
  while(_rest)
    list(POP_FRONT _rest _name _source _reader _file)
    grasp_fuzz_harness(${_name} ${GRASP_FUZZ_DIR}/${_source} ${_reader} ${_file})
  endwhile()
endmacro()
