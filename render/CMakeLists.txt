# render: pure compute (volumes, cameras, ray casting, primitives, tiles). No I/O, no devices.
add_library(vista_render
  volume.cpp volume_upsampling.cpp brick_grid.cpp trilinear.cpp normals.cpp shading.cpp camera.cpp head_tracked_view.cpp stereo_layout.cpp transfer_function.cpp
  polygon.cpp render_scene.cpp ray_caster.cpp anatomy_caster.cpp secondary_events.cpp cell_masks.cpp cell_mask_lanes.cpp entry_map.cpp entry_pixel_lanes.cpp iso_skip_lanes.cpp iso_root_lanes.cpp row_ray_lanes.cpp shading_table_lanes.cpp simd_minmax.cpp normal_codes_simd.cpp dvr_step_scan.cpp dvr_sample_lanes.cpp
  sample_lattice.cpp adaptive_sampling.cpp resampling.cpp frame_renderer.cpp progressive_refinement.cpp test_modes.cpp resolve.cpp resolve_lanes.cpp lines.cpp beam_outline.cpp
  bitmap_font.cpp legend.cpp pick.cpp contour_raster.cpp)
find_package(hwy REQUIRED)
target_link_libraries(vista_render PUBLIC vista_core vista_rt PRIVATE hwy::hwy vista_warnings)
target_compile_options(vista_render PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:-O3>)
# The lanes must round as the scalar code they stand for (no fused multiply-adds), so the two
# give the same normal codes, the same DVR step cells, the same DVR samples and the same bytes.
set_source_files_properties(normal_codes_simd.cpp dvr_step_scan.cpp dvr_sample_lanes.cpp shading_table_lanes.cpp resolve_lanes.cpp row_ray_lanes.cpp iso_root_lanes.cpp PROPERTIES COMPILE_OPTIONS
                            -ffp-contract=off)
