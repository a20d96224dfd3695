cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's VTK (pulled in by PCL in later modules) references MPI::MPI_C.
project(GraspStudio VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/GraspWarnings.cmake)

# --- Debian packages (installed by setup.sh) ---
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
# PCL (perception's PCD files, its tests' reference fits, the bench's lab pipeline). Debian's VTK,
# pulled in by PCL's config, needs MPI's C target first.
find_package(MPI COMPONENTS C)
find_package(PCL 1.12 REQUIRED COMPONENTS common io sample_consensus segmentation octree kdtree filters)
# HIRO's model (engine/robot): the URDF through urdfdom, kinematic chains in KDL.
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)

# Fuzzing (tools/fuzz.sh): every library built for libFuzzer with AddressSanitizer and
# UndefinedBehaviorSanitizer; clang only.
option(GRASP_FUZZ "build the libFuzzer harnesses in fuzz/ (clang)" OFF)
# Sanitizers for the whole build and its tests (./setup.sh sanitize).
option(GRASP_SANITIZE "build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(GRASP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRASP_FUZZ needs clang (libFuzzer): configure with CMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(GRASP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(third_party)
add_subdirectory(engine)
add_subdirectory(studio)
add_subdirectory(bench)

if(GRASP_FUZZ)
  add_subdirectory(fuzz)
endif()

enable_testing()
add_subdirectory(tests)
