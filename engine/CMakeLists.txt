# The engine: everything the studio does, with no window code. Layered so that only grasp_render
# (and what builds on it) touches OpenGL; tests/check_engine_includes.cmake guards that.

# Core engine: recordings, geometry, projects, hand-pose features and the hand model. No GL, no GUI.
add_library(grasp_engine STATIC
  core/assets.cpp
  core/atomic_file.cpp
  core/staged_folder.cpp
  core/image_file.cpp
  core/json_fields.cpp
  rgbd/recording.cpp
  rgbd/organized_cloud.cpp
  geometry/triangle_mesh.cpp
  geometry/primitives.cpp
  project/project.cpp
  handpose/hlac.cpp
  grasp/grasp_types.cpp
  grasp/table_one.cpp
  grasp/mapping.cpp
  handpose/feature_set.cpp
  handpose/silhouette.cpp
  handpose/nn_index.cpp
  handpose/recogniser.cpp
  handpose/hand_roi.cpp
  handpose/hand_model.cpp
  handpose/pre_grasp_pose.cpp
)
add_library(grasp::engine ALIAS grasp_engine)
target_include_directories(grasp_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(ZLIB REQUIRED)  # CRC-32 of PNG chunks (core/image_file.cpp)
target_link_libraries(grasp_engine PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs
                                          nlohmann_json::nlohmann_json
                                   PRIVATE assimp::assimp ZLIB::ZLIB)
target_compile_definitions(grasp_engine PRIVATE GRASP_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
grasp_set_warnings(grasp_engine)

# Renderer: OpenGL 3.3 core into framebuffers it owns; EGL and GLFW contexts.
add_library(grasp_render STATIC
  render/gl_context.cpp
  render/camera.cpp
  render/framebuffer.cpp
  render/renderer.cpp
  render/texture.cpp
)
add_library(grasp::render ALIAS grasp_render)
target_link_libraries(grasp_render PUBLIC grasp_engine PRIVATE OpenGL::OpenGL OpenGL::EGL glfw)
grasp_set_warnings(grasp_render)

# Synthetic scenes rendered with grasp_render.
add_library(grasp_synth STATIC
  synth/tabletop_demo.cpp
  synth/objects.cpp
  synth/kinect_model.cpp
  synth/noise_rng.cpp
  synth/demonstration.cpp
  synth/contact_sheet.cpp
)
add_library(grasp::synth ALIAS grasp_synth)
target_link_libraries(grasp_synth PUBLIC grasp_engine grasp_render opencv_aruco)
grasp_set_warnings(grasp_synth)

# The hand-pose database (SQLite): samples, features, label history, import/export, evaluation.
find_package(SQLite3 REQUIRED)
add_library(grasp_db STATIC
  db/sqlite.cpp
  db/database.cpp
  db/csv.cpp
  db/import_export.cpp
  db/evaluation.cpp
)
add_library(grasp::db ALIAS grasp_db)
target_link_libraries(grasp_db PUBLIC grasp_engine PRIVATE SQLite::SQLite3)
grasp_set_warnings(grasp_db)

# Perception (paper III.B, III.D): table and object from the reference frame, the hand per frame,
# stages and contact candidates. PCL only for reading and writing PCD files, inside pcd_io.cpp.
add_library(grasp_perception STATIC
  perception/plane.cpp
  perception/skin.cpp
  perception/segmentation.cpp
  perception/scene_model.cpp
  perception/observer.cpp
  perception/pixel_grid.cpp
  perception/near_range_depth.cpp
  perception/pcd_io.cpp
  perception/object_pose.cpp
  perception/camera_calibration.cpp
  perception/hand_model_approach.cpp
)
add_library(grasp::perception ALIAS grasp_perception)
target_link_libraries(grasp_perception PUBLIC grasp_engine PRIVATE pcl_io pcl_common)
target_include_directories(grasp_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# object_pose.cpp: the ArUco marker of each object (assets/objects) in the colour image.
target_link_libraries(grasp_perception PRIVATE opencv_aruco opencv_calib3d)
grasp_set_warnings(grasp_perception)

# ROS1 bags through Debian's librosbag-storage-dev. Its pkg-config file requires a pluginlib.pc that
# Debian does not ship, and bag.h includes pluginlib, which Debian ships in ROS 2's layout: the
# library and the include folders are named here instead.
find_library(GRASP_ROSBAG_STORAGE rosbag_storage REQUIRED)
find_library(GRASP_ROSLZ4 roslz4 REQUIRED)
find_library(GRASP_CONSOLE_BRIDGE console_bridge REQUIRED)
find_package(Boost REQUIRED COMPONENTS filesystem)
add_library(grasp_rosbag INTERFACE)
target_link_libraries(grasp_rosbag INTERFACE ${GRASP_ROSBAG_STORAGE} ${GRASP_ROSLZ4} ${GRASP_CONSOLE_BRIDGE}
                                             Boost::filesystem PkgConfig::ROSCPP)
target_include_directories(grasp_rosbag SYSTEM INTERFACE /usr/include/pluginlib /usr/include/class_loader
                                                         /usr/include/rcpputils /usr/include/rcutils
                                                         /usr/include/ament_index_cpp)

# The Kinect through libfreenect (libfreenect-dev) and OpenNI2 devices and .oni files (libopenni2-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SENSOR_DRIVERS REQUIRED IMPORTED_TARGET libfreenect libopenni2)

# Capture (engine/capture): frames from sensors and from other formats, written as our recordings.
add_library(grasp_capture STATIC
  capture/frame_source.cpp
  capture/replay_source.cpp
  capture/tum_source.cpp
  capture/pcd_sequence_source.cpp
  capture/record.cpp
  capture/ros_images.cpp
  capture/ros_source.cpp
  capture/ros_publish.cpp
  capture/bag_source.cpp
  capture/bag_structure.cpp
  capture/kinect_depth.cpp
  capture/freenect_source.cpp
  capture/openni2_source.cpp
)
add_library(grasp::capture ALIAS grasp_capture)
target_link_libraries(grasp_capture PUBLIC grasp_engine grasp_robot
                                    PRIVATE grasp_perception grasp_rosgraph PkgConfig::ROSCPP grasp_rosbag
                                            PkgConfig::SENSOR_DRIVERS ${CMAKE_DL_LIBS})
grasp_set_warnings(grasp_capture)

# The product's compositions of the modules above: a demonstration observed end to end, planning in
# a scene, teach. No renderer and no virtual Kinect (tests/check_engine_layers.cmake guards that).
add_library(grasp_pipeline STATIC
  pipeline/recognise_pre_grasp.cpp
  pipeline/observe_demonstration.cpp
  pipeline/plan_in_scene.cpp
  pipeline/reachability.cpp
  pipeline/teach.cpp
  pipeline/teach_pictures.cpp
  pipeline/teach_report.cpp
)
add_library(grasp::pipeline ALIAS grasp_pipeline)
target_link_libraries(grasp_pipeline PUBLIC grasp_engine grasp_perception grasp_db grasp_robot grasp_dispatch)
grasp_set_warnings(grasp_pipeline)

# Seeding the hand-pose database with hand ROIs rendered by the virtual Kinect (prepare, db seed).
add_library(grasp_seeding STATIC pipeline/seed_database.cpp)
add_library(grasp::seeding ALIAS grasp_seeding)
target_link_libraries(grasp_seeding PUBLIC grasp_engine grasp_db grasp_perception PRIVATE grasp_synth)
grasp_set_warnings(grasp_seeding)

# HIRO (engine/robot): our URDF through urdfdom into KDL chains, FK, IK with reasons, the gripper.
add_library(grasp_robot STATIC
  robot/hiro_model.cpp
  robot/gripper.cpp
  robot/ik.cpp
  robot/plan.cpp
  robot/head_camera.cpp
)
add_library(grasp::robot ALIAS grasp_robot)
target_link_libraries(grasp_robot PUBLIC grasp_engine PRIVATE urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES})
target_include_directories(grasp_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
grasp_set_warnings(grasp_robot)

# Dispatch (engine/dispatch): a checked plan to HIRO as files (trajectory.json and a hironx_client
# script) or as a trajectory_msgs/JointTrajectory on hironx_ros_bridge's controller. roscpp (Debian's
# libroscpp-dev has pkg-config files, no CMake config) only inside ros_dispatch.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROSCPP REQUIRED IMPORTED_TARGET GLOBAL roscpp trajectory_msgs sensor_msgs)
# The ROS graph (engine/rosgraph): the master's health and this process's one roscpp node, shared by
# dispatch and capture.
add_library(grasp_rosgraph STATIC rosgraph/ros_master.cpp)
target_link_libraries(grasp_rosgraph PUBLIC grasp_engine PRIVATE PkgConfig::ROSCPP)
grasp_set_warnings(grasp_rosgraph)
add_library(grasp_dispatch STATIC
  dispatch/dispatch.cpp
  dispatch/file_dispatch.cpp
  dispatch/ros_dispatch.cpp
  dispatch/sim.cpp
  dispatch/send.cpp
)
add_library(grasp::dispatch ALIAS grasp_dispatch)
target_link_libraries(grasp_dispatch PUBLIC grasp_robot PRIVATE grasp_rosgraph PkgConfig::ROSCPP)
grasp_set_warnings(grasp_dispatch)

# The per-frame distance passes are written to vectorise, which GCC does at -O3 (at -O2 only where
# no remainder loop is needed).
set_source_files_properties(perception/pixel_grid.cpp PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
