# rsp_stages: one sub-folder per stage, each a set of free functions with an options struct.
file(GLOB_RECURSE RSP_STAGES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT RSP_STAGES_SOURCES)
  return()
endif()
add_library(rsp_stages ${RSP_STAGES_SOURCES})
target_link_libraries(rsp_stages PUBLIC rsp_core)
# CGAL: features' isotropic remeshing (PMP, GPL; the product is GPL-3.0-or-later).
target_link_libraries(rsp_stages PRIVATE CGAL::CGAL)
