# Test suite: unit tests per layer, integration tests through the CLI, golden images.
include(GoogleTest)

set(VISTA_DATA_DIR_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data")
function(vista_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vista_session GTest::gtest_main vista_warnings)
  target_compile_definitions(${name} PRIVATE
    VISTA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VISTA_DATA_DIR_DEFAULT="${VISTA_DATA_DIR_DEFAULT}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

vista_test(core_tests unit/core/grid_geometry_test.cpp unit/core/beam_geometry_test.cpp)
vista_test(session_unit_tests unit/firmware-host/steering_test.cpp unit/firmware-host/video_background_test.cpp)
vista_test(render_tests
  unit/render/trilinear_test.cpp unit/render/ray_caster_test.cpp unit/render/cut_plane_test.cpp
  unit/render/lines_test.cpp unit/render/camera_test.cpp unit/render/frame_renderer_test.cpp
  unit/render/adaptive_sampling_test.cpp unit/render/resampling_test.cpp
  unit/render/progressive_refinement_test.cpp unit/render/test_modes_test.cpp unit/render/simd_minmax_test.cpp
  unit/render/geometry_primitives_test.cpp unit/render/brick_skipping_test.cpp unit/render/cell_masks_test.cpp
  unit/render/anatomy_caster_test.cpp unit/render/box_walk_test.cpp unit/render/dvr_step_scan_test.cpp unit/render/dvr_sample_lanes_test.cpp
  unit/render/entry_map_test.cpp unit/render/iso_skip_lanes_test.cpp unit/render/iso_root_lanes_test.cpp unit/render/row_ray_lanes_test.cpp
  unit/render/volume_upsampling_test.cpp
  unit/render/legend_pick_test.cpp
  unit/render/ray_caster_structures_test.cpp
  unit/render/contour_raster_test.cpp unit/render/head_tracked_view_test.cpp unit/render/stereo_layout_test.cpp
  unit/render/resolve_lanes_test.cpp unit/core/rt/worker_pool_test.cpp)
vista_test(io_tests unit/io/scene_file_test.cpp unit/io/raw_slices_test.cpp
  unit/io/dicom_rt_plan_test.cpp unit/io/dicom_rt_structure_set_test.cpp
  unit/io/dicom_study_test.cpp unit/io/dicom_image_series_test.cpp unit/io/dicom_rt_dose_test.cpp
  unit/io/metaimage_test.cpp unit/io/igtl_codec_test.cpp unit/io/nrrd_test.cpp
  unit/io/igtl_messages_test.cpp unit/io/hid_recording_test.cpp unit/io/plus_sequence_test.cpp unit/io/y4m_video_test.cpp unit/io/plus_config_test.cpp)
vista_test(recon_tests unit/recon/calibration_chain_test.cpp unit/recon/slice_paster_test.cpp unit/recon/hole_filler_test.cpp unit/recon/temporal_calibration_test.cpp
  integration/sequence_reconstruction_test.cpp integration/live_reconstruction_test.cpp
  integration/plus_server_client_test.cpp)
vista_test(sim_tests unit/sim/analytic_dose_test.cpp unit/sim/photon_beam_model_test.cpp
  unit/sim/dose_engine_test.cpp unit/sim/radiological_path_test.cpp)
vista_test(golden_tests integration/golden_image_test.cpp)
vista_test(driver_tests unit/drivers/report_descriptor_test.cpp unit/drivers/axis_device_test.cpp
  unit/drivers/imu_tracker_test.cpp unit/drivers/pose_tracker_report_test.cpp unit/drivers/uevent_test.cpp
  integration/hid_replay_test.cpp integration/fake_v4l2_test.cpp integration/simulated_devices_test.cpp
  integration/recorder_test.cpp)

foreach(case demo probe pick bad_scene cthead stereo adaptive progressive view bench info dicom volume_file commission dose
             engine_scene dose_link devices run recon plus_replay)
  add_test(NAME cli.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_test.sh $<TARGET_FILE:vista>
                   ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(cli.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()

# The layers' include matrix (docs/architecture.md, Layers): the repository keeps it, and the
# script that checks it fails on a planted back edge.
add_test(NAME scripts.check_layers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_layers_test.sh ${PROJECT_SOURCE_DIR})

# Coverage-guided fuzzing of the parsers of outside bytes (clang with libFuzzer).
if(VISTA_FUZZ)
  foreach(fuzzer scene_file metaimage nrrd igtl hid y4m plus_config)
    add_executable(${fuzzer}_fuzzer fuzz/${fuzzer}_fuzzer.cpp)
    target_compile_options(${fuzzer}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${fuzzer}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${fuzzer}_fuzzer PRIVATE vista_io vista_hid vista_mocks)
  endforeach()
endif()

# Its own binary: it replaces the global operator new.
vista_test(realtime_tests unit/render/no_allocation_test.cpp unit/drivers/device_realtime_test.cpp
  integration/session_realtime_test.cpp integration/ultrasound_session_test.cpp
  support/allocation_trap.cpp)
target_link_libraries(realtime_tests PRIVATE ${CMAKE_DL_LIBS})
# GCC sees the replaced new/delete pair as mismatched; they are malloc/free on both sides.
target_compile_options(realtime_tests PRIVATE -Wno-mismatched-new-delete)

vista_test(link_tests integration/dose_link_test.cpp unit/core/rt/rt_primitives_test.cpp
  unit/core/rt/pose_history_test.cpp unit/firmware-host/keep_connected_test.cpp
  integration/hid_reader_test.cpp integration/video_reader_test.cpp)
target_link_libraries(link_tests PRIVATE vista_link)

# Interoperability with an independent OpenIGTLink implementation (Debian's libopenigtlink-dev).
find_package(OpenIGTLink CONFIG QUIET PATHS /usr/lib/openigtlink)
if(OpenIGTLink_FOUND)
  vista_test(interop_tests interop/openigtlink_interop_test.cpp interop/plus_server_interop_test.cpp)
  target_include_directories(interop_tests SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
  target_link_directories(interop_tests PRIVATE ${OpenIGTLink_LIBRARY_DIRS})
  target_link_libraries(interop_tests PRIVATE vista_link OpenIGTLink)
else()
  add_test(NAME interop.openigtlink COMMAND sh -c "echo 'libopenigtlink-dev is not installed (scripts/setup.sh installs it)'; exit 77")
  set_tests_properties(interop.openigtlink PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The real-kernel tier: kernel_tests runs inside a qemu guest booted by run_kernel_tier.sh,
# against uhid, vivid and dummy_hcd (a skip, with the reason, where qemu or the kernel cannot be
# had). The binary alone skips its tests when the virtual devices are absent.
option(VISTA_KERNEL_TIER "Run the real-kernel tier under qemu" ON)
add_executable(kernel_tests kernel/kernel_hid_test.cpp kernel/uhid_device.cpp kernel/kernel_usb_test.cpp
  kernel/usb_gadget.cpp kernel/vivid_loop.cpp kernel/kernel_record_test.cpp kernel/kernel_session_test.cpp kernel/kernel_v4l2_test.cpp kernel/kernel_ultrasound_test.cpp kernel/pose_tracker_feed.cpp)
target_link_libraries(kernel_tests PRIVATE vista_session vista_mocks vista_hid vista_v4l2 GTest::gtest_main Threads::Threads vista_warnings)
if(VISTA_KERNEL_TIER)
  add_test(NAME kernel.tier COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kernel/run_kernel_tier.sh
                                    $<TARGET_FILE:kernel_tests>)
  set_tests_properties(kernel.tier PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

# The interactive session end to end on mocks (also run under ThreadSanitizer in CI).
vista_test(session_tests integration/interactive_session_test.cpp integration/video_see_through_test.cpp)
# A real SDL window under Xvfb, read back from the X server.
find_package(X11 REQUIRED)
# SDL 2.26 opens D-Bus with its video subsystem and never calls dbus_shutdown(); libdbus's
# process-lifetime allocations (unwound without frames, so no suppression can name them) would
# fail LeakSanitizer, which is off for this binary alone; AddressSanitizer stays on.
add_executable(window_tests integration/window_screenshot_test.cpp support/x11_display.cpp)
target_link_libraries(window_tests PRIVATE vista_session GTest::gtest_main X11::X11 vista_warnings)
gtest_discover_tests(window_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
