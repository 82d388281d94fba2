# drivers: real hardware and displays.
add_library(vista_display display/window.cpp display/image_window.cpp)
target_link_libraries(vista_display PUBLIC vista_render PRIVATE SDL2::SDL2 vista_warnings)
