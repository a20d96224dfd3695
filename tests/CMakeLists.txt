# Tests, labelled by tier: engine (no GL), render and studio (EGL; they skip with the reason only
# where no EGL device exists), lint.
set(GRASP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "the shared real data")

add_library(grasp_test_support STATIC support/golden_image.cpp)
target_include_directories(grasp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grasp_test_support PUBLIC opencv_core opencv_imgproc opencv_imgcodecs GTest::gtest)
target_compile_definitions(grasp_test_support PUBLIC
  GRASP_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  GRASP_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-output"
  GRASP_SHARED_DATA_DIR="${GRASP_SHARED_DATA_DIR}"
  GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRASP_STUDIO_EXE="$<TARGET_FILE:grasp-studio>")

include(GoogleTest)
function(grasp_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE grasp_test_support GTest::gtest_main)
  grasp_set_warnings(${name})
  add_dependencies(${name} grasp-studio)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label}
    ENVIRONMENT_MODIFICATION "DISPLAY=unset:;WAYLAND_DISPLAY=unset:"
    DISCOVERY_TIMEOUT 60)
endfunction()

grasp_test(test_engine engine
  engine/rgbd/test_recording.cpp
  engine/rgbd/test_organized_cloud.cpp
  engine/geometry/test_triangle_mesh.cpp
  engine/project/test_project.cpp
  engine/handpose/test_hlac.cpp
  engine/handpose/test_hand_roi.cpp
  engine/handpose/test_silhouette.cpp)
target_link_libraries(test_engine PRIVATE grasp_engine assimp::assimp)

# The hand-pose database and recogniser (no GL): engine/db, the recogniser, and the db/hlac CLI.
# Some tests fork child processes (SIGKILL, two writers); the stes-gestures ones skip without data.
find_package(SQLite3 REQUIRED)
grasp_test(test_db engine
  engine/handpose/test_nn_index.cpp
  engine/handpose/test_recogniser.cpp
  engine/db/test_database.cpp
  engine/db/test_db_processes.cpp
  engine/db/test_db_eval.cpp
  studio/cli/test_db_cli.cpp)
target_link_libraries(test_db PRIVATE grasp_db SQLite::SQLite3)

# Capture (engine/capture): the importers and the replay source against the recordings they came
# from, and the real PCL grabber sequence (skipped, saying so, without ../shared/data).
grasp_test(test_capture engine
  engine/capture/test_importers.cpp
  engine/capture/test_bag_import.cpp
  engine/capture/test_sensors.cpp
  engine/capture/test_kill.cpp)
target_link_libraries(test_capture PRIVATE grasp_capture grasp_perception grasp_rosbag)
# The real ROS path (a roscore on a loopback port, publish and record); skips without roscore.
grasp_test(test_ros_capture engine
  engine/capture/test_ros_capture.cpp)
target_link_libraries(test_ros_capture PRIVATE grasp_capture grasp_rosgraph)

# Perception (engine/perception): analytic scenes, the skin rule, bad input and the real PCL clouds
# against PCL's own RANSAC (no GL; the real-data tests skip without ../shared/data).
grasp_test(test_perception engine
  engine/perception/test_perception.cpp
  engine/perception/test_pixel_grid.cpp)
target_link_libraries(test_perception PRIVATE grasp_perception pcl_segmentation pcl_sample_consensus pcl_common pcl_io)
target_include_directories(test_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# Observation on synthetic demonstrations rendered with EGL, against their truth.json.
grasp_test(test_observe render
  engine/perception/test_observe_synth.cpp
  engine/perception/test_table_segmentation.cpp)
target_link_libraries(test_observe PRIVATE grasp_perception grasp_synth)

# The object pose from the ArUco marker: object-only scenes rendered with EGL and the demo
# recordings (skipped, saying so, when absent) against their truth.json X_WO; bad catalogues.
grasp_test(test_object_pose render
  engine/perception/test_object_pose.cpp
  engine/perception/test_camera_calibration.cpp)
target_link_libraries(test_object_pose PRIVATE grasp_perception grasp_synth)

# HIRO's model, IK and the gripper (engine/robot), and mapping (engine/grasp) against the fact sheet
# and analytic cases (no GL).
grasp_test(test_robot engine
  engine/robot/test_hiro_model.cpp
  engine/robot/test_head_camera.cpp
  engine/grasp/test_mapping.cpp
  engine/robot/test_reach_demo.cpp)
target_link_libraries(test_robot PRIVATE grasp_robot grasp_synth grasp_engine)

# The planner (analytic cases, the CLI's refusals) and the reproduction pipeline on rendered
# demonstrations carried to another object pose (EGL).
grasp_test(test_plan render
  engine/robot/test_plan.cpp)
target_link_libraries(test_plan PRIVATE grasp_robot grasp_dispatch grasp_pipeline grasp_synth grasp_perception)

# Mapping on the paper's eleven cases against their synthetic truth (the demo recordings, or a few
# rendered with EGL when they are absent).
grasp_test(test_mapping_demo render
  engine/grasp/test_mapping_demo.cpp)
target_link_libraries(test_mapping_demo PRIVATE grasp_engine grasp_synth)

grasp_test(test_render render
  engine/render/test_renderer.cpp
  engine/render/test_gl_context.cpp)
target_link_libraries(test_render PRIVATE grasp_render)

grasp_test(test_synth render
  engine/synth/test_virtual_kinect.cpp
  engine/pipeline/test_seed_database.cpp
  engine/pipeline/test_recognise_pre_grasp.cpp
  engine/perception/test_hand_model_approach.cpp
  engine/pipeline/test_observe_demonstration.cpp)
target_link_libraries(test_synth PRIVATE grasp_synth grasp_pipeline grasp_seeding grasp_perception opencv_aruco opencv_calib3d)

# Dispatch (engine/dispatch and `grasp-studio dispatch`): a real roscore on a free loopback port and a
# roscpp subscriber here (skipped with the reason where roscore is not installed), the file target's
# script run with python3 --dry-run (no GL).
grasp_test(test_dispatch engine
  engine/dispatch/test_dispatch.cpp)
target_link_libraries(test_dispatch PRIVATE grasp_dispatch grasp_rosgraph grasp_robot grasp_engine PkgConfig::ROSCPP)

grasp_test(test_studio studio
  studio/headless/test_headless_studio.cpp
  studio/cli/test_cli.cpp
  studio/cli/test_bad_inputs.cpp
  studio/cli/test_kill_writers.cpp
  studio/cli/test_concurrency.cpp)
target_link_libraries(test_studio PRIVATE grasp_studio_ui grasp_synth grasp_pipeline grasp_seeding)

# The engine include guard runs at build time (the build fails on a violation) and as tests,
# one of which proves the check catches a violation.
add_custom_target(check_engine_includes ALL
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${PROJECT_SOURCE_DIR}/engine -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_includes.cmake
  COMMENT "Checking engine/ for GUI and GL includes")
add_test(NAME lint.engine_has_no_gui_includes
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${PROJECT_SOURCE_DIR}/engine -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_includes.cmake)
add_test(NAME lint.check_catches_an_imgui_include
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/engine -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_includes.cmake)
set_tests_properties(lint.check_catches_an_imgui_include PROPERTIES WILL_FAIL TRUE)
set_tests_properties(lint.engine_has_no_gui_includes lint.check_catches_an_imgui_include PROPERTIES LABELS lint)

# No function in engine/ is longer than 120 lines (tools/check_function_length.py, which lists the ones that
# are). The fixture proves the check catches a 121-line function and names it alone: its 120-line one, a
# class with inline methods, lambdas and brace-initialised tables longer than 120 lines all pass.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(function_length_check ${PROJECT_SOURCE_DIR}/tools/check_function_length.py)
set(function_length_fixture ${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/long_function)
add_test(NAME lint.engine_functions_at_most_120_lines
  COMMAND ${Python3_EXECUTABLE} ${function_length_check} --max-lines 120 ${PROJECT_SOURCE_DIR}/engine)
add_test(NAME lint.function_length_check_catches_a_long_function
  COMMAND ${Python3_EXECUTABLE} ${function_length_check} --max-lines 120 ${function_length_fixture})
set_tests_properties(lint.function_length_check_catches_a_long_function PROPERTIES WILL_FAIL TRUE)
add_test(NAME lint.function_length_check_names_only_the_long_function
  COMMAND ${Python3_EXECUTABLE} ${function_length_check} --max-lines 120 ${function_length_fixture})
set_tests_properties(lint.function_length_check_names_only_the_long_function PROPERTIES
  PASS_REGULAR_EXPRESSION "/too_long\\.cpp:432: function tooLong is 121 lines \\(max 120\\)"
  FAIL_REGULAR_EXPRESSION "justRight|Traceback|unbalanced|\\(max 120\\).*\\(max 120\\)")
set_tests_properties(lint.engine_functions_at_most_120_lines lint.function_length_check_catches_a_long_function
  lint.function_length_check_names_only_the_long_function PROPERTIES LABELS lint)

# The GL-free engine (perception, handpose, grasp, robot, db and the compositions in grasp_pipeline)
# includes no render/ or synth/ header and links neither library, directly or transitively. The link
# closure is written here, at configure time, and checked at build time and as a test; fixtures prove
# the check catches an include and a link.
function(grasp_link_closure target out_var)
  set(seen "")
  set(queue "${target}")
  while(queue)
    list(POP_FRONT queue current)
    if(NOT TARGET "${current}")
      continue()
    endif()
    get_target_property(aliased "${current}" ALIASED_TARGET)
    if(aliased)
      set(current "${aliased}")
    endif()
    get_target_property(links "${current}" LINK_LIBRARIES)
    if(NOT links)
      continue()
    endif()
    foreach(dep IN LISTS links)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${dep}")
      if(TARGET "${dep}")
        get_target_property(dep_aliased "${dep}" ALIASED_TARGET)
        if(dep_aliased)
          set(dep "${dep_aliased}")
        endif()
        if(NOT dep IN_LIST seen)
          list(APPEND seen "${dep}")
          list(APPEND queue "${dep}")
        endif()
      endif()
    endforeach()
  endwhile()
  set(${out_var} "${seen}" PARENT_SCOPE)
endfunction()
set(GRASP_LAYER_LINKS_FILE "${CMAKE_BINARY_DIR}/engine_layer_links.txt")
set(layer_links "")
foreach(guarded grasp_engine grasp_capture grasp_perception grasp_db grasp_robot grasp_dispatch grasp_pipeline)
  grasp_link_closure(${guarded} closure)
  list(JOIN closure " " closure_text)
  string(APPEND layer_links "${guarded}: ${closure_text}\n")
endforeach()
file(WRITE "${GRASP_LAYER_LINKS_FILE}" "${layer_links}")
add_custom_target(check_engine_layers ALL
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${PROJECT_SOURCE_DIR}/engine -DLINKS_FILE=${GRASP_LAYER_LINKS_FILE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_layers.cmake
  COMMENT "Checking that the GL-free engine neither includes nor links the renderer or the virtual Kinect")
add_test(NAME lint.gl_free_engine_reaches_no_renderer
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${PROJECT_SOURCE_DIR}/engine -DLINKS_FILE=${GRASP_LAYER_LINKS_FILE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_layers.cmake)
add_test(NAME lint.layer_check_catches_a_synth_include
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/layers/engine
          -DLINKS_FILE=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/layers/links_ok.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_layers.cmake)
add_test(NAME lint.layer_check_catches_a_renderer_link
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/layers/clean/engine
          -DLINKS_FILE=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/layers/links_bad.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_layers.cmake)
add_test(NAME lint.layer_check_passes_a_clean_tree
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/layers/clean/engine
          -DLINKS_FILE=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/layers/links_ok.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_layers.cmake)
set_tests_properties(lint.layer_check_catches_a_synth_include lint.layer_check_catches_a_renderer_link
                     PROPERTIES WILL_FAIL TRUE)
set_tests_properties(lint.gl_free_engine_reaches_no_renderer lint.layer_check_catches_a_synth_include
                     lint.layer_check_catches_a_renderer_link lint.layer_check_passes_a_clean_tree PROPERTIES LABELS lint)

# Every file docs/formats.md describes, written by the real commands and checked against its tables.
add_test(NAME formats.every_file_matches_docs_formats
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/formats/write_every_format.sh $<TARGET_FILE:grasp-studio> ${PROJECT_SOURCE_DIR}
          ${GRASP_SHARED_DATA_DIR} ${CMAKE_BINARY_DIR}/test-output/formats)
set_tests_properties(formats.every_file_matches_docs_formats PROPERTIES LABELS render
  ENVIRONMENT_MODIFICATION "DISPLAY=unset:;WAYLAND_DISPLAY=unset:")
# ... and the check fails on a file with a field the tables do not list.
add_test(NAME formats.check_catches_an_unlisted_field
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_formats.py ${PROJECT_SOURCE_DIR}/docs/formats.md
          sim.json=${CMAKE_CURRENT_SOURCE_DIR}/lint_fixtures/formats/sim_with_an_unlisted_field.json)
set_tests_properties(formats.check_catches_an_unlisted_field PROPERTIES LABELS lint
  PASS_REGULAR_EXPRESSION "field 'held_by_magic' is in the file but not in the doc's sim.json table")

# The fuzz harnesses (fuzz/) without libFuzzer: their seeds and every finding kept in
# tests/data/fuzz/NAME replayed, each input answered cleanly (an InputError at most).
include(${PROJECT_SOURCE_DIR}/fuzz/harnesses.cmake)
function(grasp_fuzz_harness name source reader file)
  add_library(fuzz_replay_${name} OBJECT ${source})
  target_compile_definitions(fuzz_replay_${name} PRIVATE GRASP_FUZZ_READER=${reader} GRASP_FUZZ_FILE="${file}"
                                                         LLVMFuzzerTestOneInput=fuzz_entry_${name})
  target_include_directories(fuzz_replay_${name} PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${GRASP_FUZZ_LIBRARIES})
  grasp_set_warnings(fuzz_replay_${name})
  set_property(GLOBAL APPEND PROPERTY GRASP_FUZZ_REPLAY_OBJECTS $<TARGET_OBJECTS:fuzz_replay_${name}>)
  set_property(GLOBAL APPEND_STRING PROPERTY GRASP_FUZZ_REPLAY_ENTRIES "GRASP_HARNESS(${name})\n")
  add_test(NAME fuzz_replay_${name}
           COMMAND fuzz_replay ${name} ${PROJECT_SOURCE_DIR}/fuzz/seeds/${name} ${CMAKE_CURRENT_SOURCE_DIR}/data/fuzz/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS engine
                       ENVIRONMENT "GRASP_FUZZ_TMP=${CMAKE_BINARY_DIR}/test-output/fuzz")
endfunction()
grasp_for_each_fuzz_harness()
get_property(_fuzz_objects GLOBAL PROPERTY GRASP_FUZZ_REPLAY_OBJECTS)
get_property(_fuzz_entries GLOBAL PROPERTY GRASP_FUZZ_REPLAY_ENTRIES)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_replay_include/fuzz_harnesses.inc "${_fuzz_entries}")
add_executable(fuzz_replay ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp ${_fuzz_objects})
target_include_directories(fuzz_replay PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_replay_include)
target_link_libraries(fuzz_replay PRIVATE ${GRASP_FUZZ_LIBRARIES})
grasp_set_warnings(fuzz_replay)
