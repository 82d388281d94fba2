# sim: simulations a scene asks for (a synthetic phantom, an analytic beam dose).
add_library(vista_sim phantom/head_phantom.cpp dose/analytic_beam_dose.cpp)
target_link_libraries(vista_sim PUBLIC vista_render PRIVATE vista_warnings)
target_compile_options(vista_sim PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:-O3>)
