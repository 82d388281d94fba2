# drivers: real hardware and displays.
add_library(vista_display display/window.cpp display/image_window.cpp display/imgui_sdl_renderer.cpp)
target_link_libraries(vista_display PUBLIC vista_render PRIVATE SDL2::SDL2 PkgConfig::IMGUI vista_warnings)

# HID: descriptor parsing and device classes are pure; hidraw devices through hidapi, USB HID
# interfaces through our own libusb transport; kernel uevents for hotplug.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
add_library(vista_hid hid/report_descriptor.cpp hid/axis_device.cpp hid/imu_tracker_packet.cpp
            hid/imu_fusion.cpp hid/pose_tracker_report.cpp hid/hid_devices.cpp hid/known_devices.cpp
            usb/libusb_hid_transport.cpp usb/uevent.cpp usb/hotplug_source.cpp)
target_link_libraries(vista_hid PUBLIC vista_core PRIVATE PkgConfig::LIBUSB PkgConfig::HIDAPI vista_warnings)

# V4L2 capture over a system-call seam; libv4lconvert for formats other than GREY and YUYV.
pkg_check_modules(V4LCONVERT REQUIRED IMPORTED_TARGET libv4lconvert)
add_library(vista_v4l2 v4l2/v4l2_capture.cpp)
target_link_libraries(vista_v4l2 PUBLIC vista_core PRIVATE PkgConfig::V4LCONVERT vista_warnings)
