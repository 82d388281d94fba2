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
vista_test(render_tests
  unit/render/trilinear_test.cpp unit/render/ray_caster_test.cpp unit/render/cut_plane_test.cpp
  unit/render/lines_test.cpp unit/render/camera_test.cpp unit/render/tile_renderer_test.cpp
  unit/render/geometry_primitives_test.cpp)
