# firmware-host: session assembly and the `vista` program.
file(READ ${PROJECT_SOURCE_DIR}/scenes/demo.toml DEMO_SCENE)
file(READ ${PROJECT_SOURCE_DIR}/scenes/session.toml SESSION_SCENE)
configure_file(session/builtin_scenes.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenes.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/demo.toml
             ${PROJECT_SOURCE_DIR}/scenes/session.toml)

add_library(vista_devices devices/hid_reader.cpp devices/hid_sinks.cpp devices/video_reader.cpp)
target_link_libraries(vista_devices PUBLIC vista_hid vista_v4l2 vista_rt Threads::Threads PRIVATE vista_warnings)

add_library(vista_link dose_link/dose_server.cpp dose_link/dose_link_client.cpp dose_link/keep_connected.cpp)
target_link_libraries(vista_link PUBLIC vista_io vista_sim vista_render Threads::Threads PRIVATE vista_warnings)

add_library(vista_session recon/sequence_reconstruction.cpp recon/ultrasound_setup.cpp recon/live_reconstruction.cpp recon/ultrasound_frames.cpp recon/plus_server_client.cpp recon/plus_replay_server.cpp session/scene_loader.cpp session/dicom_scene.cpp session/dose_inputs.cpp session/streamed_dose.cpp session/recorder.cpp session/steering.cpp session/interactive_session.cpp session/frame_sinks.cpp session/sink_queue.cpp session/session_devices.cpp session/window_controls.cpp session/video_background.cpp session/control_panel.cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenes.cpp)
target_compile_definitions(vista_session PRIVATE VISTA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vista_session PRIVATE PkgConfig::IMGUI)
target_link_libraries(vista_session PUBLIC vista_recon vista_display vista_link vista_rt vista_devices vista_mocks vista_io vista_sim vista_render PRIVATE vista_warnings)

add_executable(vista vista_main.cpp bench_command.cpp progressive_command.cpp
  interactive_viewer.cpp run_command.cpp info_command.cpp commission_command.cpp dose_command.cpp devices_command.cpp recon_command.cpp plus_replay_command.cpp)
target_compile_definitions(vista PRIVATE VISTA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vista PRIVATE vista_session vista_display SDL2::SDL2 CLI11::CLI11 vista_warnings)

add_executable(vista-dosed dosed_main.cpp)
target_link_libraries(vista-dosed PRIVATE vista_link vista_session CLI11::CLI11 vista_warnings)
