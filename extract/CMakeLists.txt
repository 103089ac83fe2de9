# rsp_extract: QEx-style extraction of a pure quad mesh from an integer-grid map, post-checks and
# quad-mesh metrics (design/QUANTIZE_EXTRACT.md sections 2, 6.5-6.7, 8).
file(GLOB RSP_EXTRACT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rsp_extract ${RSP_EXTRACT_SOURCES})
target_link_libraries(rsp_extract PUBLIC rsp_core PRIVATE CGAL::CGAL)
