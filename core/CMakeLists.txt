# core: shared vocabulary (grids, transforms, beams, errors).
add_library(vista_core grid_geometry.cpp scalar_volume.cpp beam_geometry.cpp photon_beam_parameters.cpp)
target_include_directories(vista_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vista_core PUBLIC glm::glm PRIVATE vista_warnings)
