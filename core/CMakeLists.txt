# core: what several layers share: grids, transforms, volumes as loaded, images, beams, errors,
# and the real-time primitives.
add_library(vista_core grid_geometry.cpp scalar_volume.cpp beam_geometry.cpp photon_beam_parameters.cpp)
target_include_directories(vista_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vista_core PUBLIC glm::glm PRIVATE vista_warnings)
# The real-time primitives every threaded layer shares: lock-free rings and buffers, the pose
# history, the worker pool.
add_library(vista_rt rt/pose_history.cpp rt/worker_pool.cpp)
target_link_libraries(vista_rt PUBLIC vista_core Threads::Threads PRIVATE vista_warnings)
