# libFuzzer harnesses, one per parser (docs/reliability.md). Built only with -DGRASP_FUZZ=ON and
# clang (tools/fuzz.sh sets both up in build-fuzz); never part of the default build or CI, which
# replays their seeds and findings instead (tests/CMakeLists.txt, fuzz_replay).
include(harnesses.cmake)
function(grasp_fuzz_harness name source reader file)
  add_executable(fuzz_${name} ${source})
  target_compile_definitions(fuzz_${name} PRIVATE GRASP_FUZZ_READER=${reader} GRASP_FUZZ_FILE="${file}")
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE ${GRASP_FUZZ_LIBRARIES})
  grasp_set_warnings(fuzz_${name})
endfunction()
grasp_for_each_fuzz_harness()
