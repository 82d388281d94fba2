# io: bytes <-> objects (PNG, raw slice stacks, scene files).
add_library(vista_io png_file.cpp raw_slices.cpp scene_file.cpp data_directory.cpp)
target_link_libraries(vista_io PUBLIC vista_render PRIVATE PkgConfig::SPNG tomlplusplus::tomlplusplus
                      vista_warnings)
