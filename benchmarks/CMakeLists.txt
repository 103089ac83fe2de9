# Google Benchmark micro-benchmarks (one executable per file: bench_<name>.cpp -> rsp_bench_<name>)
# and census programs (plain executables: <name>_census.cpp -> rsp_<name>_census) that run a chain
# of stages over many meshes and print a table.
file(GLOB RSP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${RSP_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(rsp_${name} ${src})
  target_link_libraries(rsp_${name} PRIVATE rsp_pipeline benchmark::benchmark)
  target_compile_definitions(rsp_${name} PRIVATE
    RSP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/meshes")
endforeach()

# param_census: flip census of the full chain (issue 4); rsp_census: convergence census of
# features -> frame_field -> rsp with default options (issues 3 and 8).
file(GLOB RSP_CENSUS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_census.cpp)
foreach(src ${RSP_CENSUS_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(rsp_${name} ${src})
  target_link_libraries(rsp_${name} PRIVATE rsp_pipeline)
  target_compile_definitions(rsp_${name} PRIVATE
    RSP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/meshes")
endforeach()

# rsp-bench: batch runner, peers, metrics tool, speed benchmark (issue 7); the CI quality gate.
add_subdirectory(batch)
add_subdirectory(gate)
