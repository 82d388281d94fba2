# mocks: fakes behind the drivers' seams (HID replay, reference descriptors, simulated devices).
add_library(vista_mocks hid_replay_transport.cpp reference_descriptors.cpp fake_v4l2_device.cpp
            sequence_tracker.cpp simulated_devices.cpp)
target_link_libraries(vista_mocks PUBLIC vista_hid vista_v4l2 vista_io PRIVATE vista_recon vista_warnings)
