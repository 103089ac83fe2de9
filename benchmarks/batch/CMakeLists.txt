# rsp-bench (issue 7): batch quality benchmark with peers, quality gate, speed benchmark.
# rsp_bench_lib holds everything but main.cpp so tests/bench can link it.
file(GLOB RSP_BENCH_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM RSP_BENCH_LIB_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(rsp_bench_lib STATIC ${RSP_BENCH_LIB_SOURCES})
target_link_libraries(rsp_bench_lib PUBLIC rsp_pipeline PRIVATE OpenMeshCore OpenMeshTools)
target_include_directories(rsp_bench_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rsp_bench_lib PRIVATE RSP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(rsp-bench main.cpp)
target_link_libraries(rsp-bench PRIVATE rsp_bench_lib)
if(TARGET rsp-remesh)
  add_dependencies(rsp-bench rsp-remesh)  # it runs rsp-remesh as a subprocess
endif()

# tests/bench (rsp_bench_tests) runs both binaries.
if(TARGET rsp_bench_tests)
  add_dependencies(rsp_bench_tests rsp-bench rsp-remesh)
  target_compile_definitions(rsp_bench_tests PRIVATE
    RSP_BENCH_BINARY="$<TARGET_FILE:rsp-bench>" RSP_REMESH_BINARY="$<TARGET_FILE:rsp-remesh>")
endif()
