# rsp_pipeline: strict JSON config, artifact serialization, cache, stage registry, runner; rsp-remesh.
file(GLOB RSP_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM RSP_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
if(NOT RSP_PIPELINE_SOURCES)
  return()
endif()
add_library(rsp_pipeline ${RSP_PIPELINE_SOURCES})
target_link_libraries(rsp_pipeline PUBLIC rsp_extract rsp_quantize rsp_stages rsp_core nlohmann_json::nlohmann_json)
target_compile_definitions(rsp_pipeline PRIVATE RSP_VERSION="${PROJECT_VERSION}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(rsp-remesh main.cpp)
  target_link_libraries(rsp-remesh PRIVATE rsp_pipeline)
endif()
