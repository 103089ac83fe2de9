# Google Benchmark micro-benchmarks (one executable per file: bench_<name>.cpp -> rsp_bench_<name>).
file(GLOB RSP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${RSP_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(rsp_${name} ${src})
  target_link_libraries(rsp_${name} PRIVATE rsp_pipeline benchmark::benchmark)
  target_compile_definitions(rsp_${name} PRIVATE
    RSP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/meshes")
endforeach()
