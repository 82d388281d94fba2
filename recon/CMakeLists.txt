# recon: freehand 3D ultrasound (calibration chain, frame masks, output extent, slice pasting).
add_library(vista_recon calibration_chain.cpp transform_graph.cpp frame_mask.cpp output_extent.cpp slice_paster.cpp hole_filler.cpp voxel_nearest.cpp temporal_calibration.cpp)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(vista_recon PUBLIC vista_core PRIVATE Eigen3::Eigen vista_warnings)
target_compile_options(vista_recon PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:-O3>)
