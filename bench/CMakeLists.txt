# build/grasp-bench: speed and memory figures (Google Benchmark), never timed tests.
add_executable(grasp-bench grasp_bench.cpp bench_hlac.cpp bench_db.cpp)
target_link_libraries(grasp-bench PRIVATE grasp_studio_ui grasp_synth grasp_db benchmark::benchmark)
# bench_perception.cpp: per-frame observation against a naive PCL pipeline on the demo's mug_4 frames,
# and whole demo recordings observed.
target_sources(grasp-bench PRIVATE bench_perception.cpp)
target_link_libraries(grasp-bench PRIVATE grasp_perception pcl_common pcl_filters pcl_segmentation pcl_sample_consensus
                                          pcl_octree pcl_kdtree pcl_search)
target_include_directories(grasp-bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
set_source_files_properties(bench_perception.cpp PROPERTIES COMPILE_DEFINITIONS GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_object_pose.cpp: one frame's marker detection and object pose on the demo's mug_moved.
target_sources(grasp-bench PRIVATE bench_object_pose.cpp)
set_source_files_properties(bench_object_pose.cpp PROPERTIES COMPILE_DEFINITIONS GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_hand_model.cpp: the recognised type's hand model fitted to the demo's box_9.
target_sources(grasp-bench PRIVATE bench_hand_model.cpp)
target_link_libraries(grasp-bench PRIVATE grasp_pipeline grasp_seeding)
set_source_files_properties(bench_hand_model.cpp PROPERTIES COMPILE_DEFINITIONS GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# bench_record.cpp: record --source ros for 60 s against a real roscore and `grasp-studio publish`.
target_sources(grasp-bench PRIVATE bench_record.cpp)
target_link_libraries(grasp-bench PRIVATE grasp_capture grasp_rosgraph)
target_include_directories(grasp-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/roscore.h
add_dependencies(grasp-bench grasp-studio)
set_source_files_properties(bench_record.cpp PROPERTIES COMPILE_DEFINITIONS
  "GRASP_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";GRASP_STUDIO_EXE=\"$<TARGET_FILE:grasp-studio>\"")
# bench_db.cpp draws its vectors from the real silhouettes when they are there.
set_source_files_properties(bench_db.cpp PROPERTIES COMPILE_DEFINITIONS
  GRASP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
grasp_set_warnings(grasp-bench)
set_target_properties(grasp-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
