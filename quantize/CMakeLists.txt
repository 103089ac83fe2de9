# rsp_quantize: integer-grid quantization of a seamless map (design/QUANTIZE_EXTRACT.md 3.5, 6.3).
file(GLOB RSP_QUANTIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rsp_quantize ${RSP_QUANTIZE_SOURCES})
target_link_libraries(rsp_quantize PUBLIC rsp_stages rsp_core PRIVATE CGAL::CGAL)
