# One GoogleTest executable per folder under tests/, registered with CTest.
include(GoogleTest)

set(RSP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data/meshes" CACHE PATH
    "Shared test meshes (read-only; only spot and MAMBO models are bundled in the repo)")

file(GLOB RSP_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(rsp_test_support STATIC ${RSP_TEST_SUPPORT_SOURCES})
target_link_libraries(rsp_test_support PUBLIC rsp_core GTest::gtest)
target_include_directories(rsp_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rsp_test_support PUBLIC
  RSP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RSP_SHARED_DATA_DIR="${RSP_SHARED_DATA_DIR}")

function(rsp_add_test_folder folder libs)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target rsp_${folder}_tests)
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE rsp_test_support ${libs} GTest::gtest_main)
  gtest_discover_tests(${target} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

rsp_add_test_folder(core "rsp_core")
rsp_add_test_folder(stages "rsp_stages")
rsp_add_test_folder(extract "rsp_extract")
rsp_add_test_folder(quantize "rsp_quantize")
rsp_add_test_folder(pipeline "rsp_pipeline")
rsp_add_test_folder(cli "rsp_pipeline")
if(RSP_BUILD_BENCHMARKS)  # tests/bench: rsp-bench (issue 7); its binaries are wired in benchmarks/batch
  rsp_add_test_folder(bench "rsp_bench_lib")
endif()
if(TARGET rsp_cli_tests)
  add_dependencies(rsp_cli_tests rsp-remesh)
  target_compile_definitions(rsp_cli_tests PRIVATE RSP_REMESH_BINARY="$<TARGET_FILE:rsp-remesh>")
endif()
