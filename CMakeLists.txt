cmake_minimum_required(VERSION 3.20)
project(rsp_remesh VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(RSP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RSP_BUILD_BENCHMARKS "Build Google Benchmark micro-benchmarks" ON)

# All dependencies come from Debian packages (scripts/install_deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(RspSuiteSparse)          # cmake/FindRspSuiteSparse.cmake: CHOLMOD + UMFPACK (optional)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(core)
add_subdirectory(stages)
# quantize and extract are built once their sources exist (they are added issue by issue).
foreach(dir quantize extract)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(pipeline)

if(RSP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RSP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
