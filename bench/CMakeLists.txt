# build/grasp-bench: speed and memory figures (Google Benchmark), never timed tests.
add_executable(grasp-bench grasp_bench.cpp bench_hlac.cpp bench_db.cpp)
target_link_libraries(grasp-bench PRIVATE grasp_studio_ui grasp_synth grasp_db benchmark::benchmark)
# bench_db.cpp draws its vectors from the real silhouettes when they are there.
set_source_files_properties(bench_db.cpp PROPERTIES COMPILE_DEFINITIONS
  GRASP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
grasp_set_warnings(grasp-bench)
set_target_properties(grasp-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
