# col_envsim_render: pictures of the environments (Cairo) and their PNG and GIF
# files (giflib). A library of its own so that only the tools that draw link
# Cairo; renderer.h and image_file.h include neither library's headers.
add_library(col_envsim_render STATIC cairo_canvas.cc image_file.cc lunar_lander_renderer.cc
                                     quadrotor_renderer.cc renderer.cc)
target_link_libraries(col_envsim_render PUBLIC col_envsim PRIVATE PkgConfig::CAIRO GIF::GIF)
col_warnings(col_envsim_render)
