# rsp_core: mesh, geometry, sparse solvers, errors, logging, hashing (no JSON, no cache).
file(GLOB RSP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rsp_core ${RSP_CORE_SOURCES})
target_include_directories(rsp_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rsp_core PUBLIC Eigen3::Eigen PRIVATE OpenMeshCore CGAL::CGAL)
if(RspSuiteSparse_FOUND)
  target_link_libraries(rsp_core PRIVATE RspSuiteSparse::SuiteSparse)
  target_compile_definitions(rsp_core PRIVATE RSP_HAVE_SUITESPARSE=1)
endif()
