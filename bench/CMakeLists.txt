# build/grasp-bench: speed and memory figures (Google Benchmark), never timed tests.
add_executable(grasp-bench grasp_bench.cpp bench_hlac.cpp)
target_link_libraries(grasp-bench PRIVATE grasp_studio_ui grasp_synth benchmark::benchmark)
grasp_set_warnings(grasp-bench)
set_target_properties(grasp-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
