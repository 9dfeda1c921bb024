# col_envsim: environments, scripted experts, demonstration files.
# Sources are globbed so that each environment/expert is one file and adding one
# needs no edit here.
file(GLOB COL_ENVSIM_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(col_envsim STATIC ${COL_ENVSIM_SRCS})
target_link_libraries(col_envsim PUBLIC col_base col_proto col_core PRIVATE col_files box2d::box2d)
col_warnings(col_envsim)

add_subdirectory(render)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
