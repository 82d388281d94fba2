# drivers: real hardware and displays.
add_library(vista_display display/window.cpp display/image_window.cpp)
target_link_libraries(vista_display PUBLIC vista_render PRIVATE SDL2::SDL2 vista_warnings)

# HID: descriptor parsing and device classes are pure; hidapi is loaded at run time (dlopen)
# so either backend can be chosen; libusb reads descriptors for the libusb backend.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_path(HIDAPI_INCLUDE_DIR hidapi/hidapi.h REQUIRED)
add_library(vista_hid hid/report_descriptor.cpp hid/axis_device.cpp hid/imu_tracker_packet.cpp
            hid/imu_fusion.cpp hid/pose_tracker_report.cpp hid/hidapi_transport.cpp
            usb/usb_hid_descriptor.cpp)
target_include_directories(vista_hid PRIVATE ${HIDAPI_INCLUDE_DIR})
target_link_libraries(vista_hid PUBLIC vista_core PRIVATE PkgConfig::LIBUSB ${CMAKE_DL_LIBS} vista_warnings)
