# io: bytes <-> objects (PNG, raw slice stacks, scene files, DICOM through DCMTK).
add_library(vista_io png_file.cpp y4m_video.cpp raw_slices.cpp scene_file.cpp data_directory.cpp
            dicom/dicom_item.cpp dicom/image_series.cpp dicom/rt_dose.cpp
            dicom/rt_structure_set.cpp dicom/rt_plan.cpp dicom/dicom_study.cpp
            sample_decoding.cpp metaimage.cpp nrrd.cpp volume_file.cpp
            beam_model_file.cpp measured_beam_data.cpp niu/igtl_codec.cpp niu/igtl_messages.cpp niu/igtl_stream.cpp
            niu/dose_slab.cpp niu/igtl_image.cpp niu/igtl_transform.cpp niu/tcp_socket.cpp text_fields.cpp hid_recording.cpp plus_sequence.cpp
            plus_config.cpp)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
target_link_libraries(vista_io PUBLIC vista_render PRIVATE PkgConfig::SPNG PkgConfig::TINYXML2 DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls ZLIB::ZLIB tomlplusplus::tomlplusplus
                      vista_warnings)
