# sim: simulations a scene asks for (a synthetic phantom, an analytic beam dose).
add_library(vista_sim phantom/head_phantom.cpp dose/analytic_beam_dose.cpp
            dose/photon_beam_model.cpp dose/commissioning.cpp dose/electron_density.cpp
            dose/dose_engine.cpp dose/radiological_path.cpp dose/dose_voxels.cpp)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(hwy REQUIRED)
target_link_libraries(vista_sim PUBLIC vista_rt vista_render PRIVATE Eigen3::Eigen hwy::hwy vista_warnings)
target_compile_options(vista_sim PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:-O3>)
