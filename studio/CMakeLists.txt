# The studio: panels over the document model, the window, and the headless runner.
add_library(grasp_studio_ui STATIC
  app/document.cpp
  app/playback_session.cpp
  app/observation_session.cpp
  app/grasp_session.cpp
  app/database_session.cpp
  app/capture_session.cpp
  view/scene_view.cpp
  view/robot_drawing.cpp
  panels/viewport_panel.cpp
  panels/timeline_panel.cpp
  panels/info_panel.cpp
  panels/log_panel.cpp
  panels/generate_panel.cpp
  panels/database_panel.cpp
  panels/observation_panel.cpp
  panels/distance_plot.cpp
  panels/mapping_panel.cpp
  panels/dispatch_panel.cpp
  panels/record_panel.cpp
  studio_ui.cpp
  imgui_setup.cpp
  window_app.cpp
  headless/headless_studio.cpp
  headless/headless_script.cpp
)
add_library(grasp::studio_ui ALIAS grasp_studio_ui)
target_include_directories(grasp_studio_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grasp_studio_ui PUBLIC grasp_engine grasp_render grasp_synth grasp_db grasp_perception grasp_pipeline grasp_seeding grasp_robot grasp_dispatch grasp_capture third_party::imgui OpenGL::OpenGL glfw)
grasp_set_warnings(grasp_studio_ui)

add_executable(grasp-studio
  cli/main.cpp
  cli/progress.cpp
  cli/headless_command.cpp
  cli/recording_commands.cpp
  cli/synth_commands.cpp
  cli/db_commands.cpp
  cli/hlac_command.cpp
  cli/observe_commands.cpp
  cli/grasp_commands.cpp
  cli/dispatch_commands.cpp
  cli/capture_commands.cpp
)
target_include_directories(grasp-studio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grasp-studio PRIVATE grasp_studio_ui grasp_synth grasp_db grasp_perception grasp_pipeline grasp_seeding grasp_dispatch grasp_capture CLI11::CLI11)
grasp_set_warnings(grasp-studio)
# The README's commands and the tests use build/grasp-studio.
set_target_properties(grasp-studio PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
