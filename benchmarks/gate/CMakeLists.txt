# CI quality gate (issue 7; benchmarks/gate/README.md, docs/benchmarks.md): label "gate".
#   rsp_quality_gate: spot + bundled MAMBO models must give valid pure quad meshes with the input's
#     Euler characteristic and corner-angle statistics under thresholds.json.
#   rsp_quality_gate_detects_regression: the same set without the RSP solve
#     (stages.rsp.method=reference_frame) must make the gate fail (exit 1), not crash.
if(NOT TARGET rsp-bench OR NOT TARGET rsp-remesh OR NOT RSP_BUILD_TESTS)
  return()
endif()
set(RSP_GATE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME rsp_quality_gate
  COMMAND rsp-bench run --manifest ${RSP_GATE_DIR}/manifest.txt --out ${CMAKE_CURRENT_BINARY_DIR}/gate
          --no-peers --no-cache --time-limit 150 --rsp-remesh $<TARGET_FILE:rsp-remesh>
          --gate ${RSP_GATE_DIR}/thresholds.json)
add_test(NAME rsp_quality_gate_detects_regression
  COMMAND ${CMAKE_COMMAND} -DRSP_BENCH=$<TARGET_FILE:rsp-bench> -DRSP_REMESH=$<TARGET_FILE:rsp-remesh>
          -DMANIFEST=${RSP_GATE_DIR}/manifest.txt -DTHRESHOLDS=${RSP_GATE_DIR}/thresholds.json
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/gate_regression "-DEXTRA=--set;stages.rsp.method=reference_frame"
          -P ${RSP_GATE_DIR}/expect_gate_failure.cmake)
set_tests_properties(rsp_quality_gate rsp_quality_gate_detects_regression PROPERTIES LABELS gate TIMEOUT 400)

# CI census (benchmarks/gate/README.md): the MAMBO models that run end to end with the default config,
# in two parts that ctest -j2 runs side by side. Each part's thresholds come from a measured run
# (make_census_thresholds.py): convergence, Newton iterations, flips after integrate, quad count,
# scaled Jacobian and corner-angle statistics.
foreach(part a b)
  add_test(NAME rsp_mambo_census_${part}
    COMMAND rsp-bench run --manifest ${RSP_GATE_DIR}/census_${part}.txt --out ${CMAKE_CURRENT_BINARY_DIR}/census_${part}
            --no-peers --no-cache --time-limit 300 --rsp-remesh $<TARGET_FILE:rsp-remesh>
            --gate ${RSP_GATE_DIR}/census_${part}.json)
  set_tests_properties(rsp_mambo_census_${part} PROPERTIES LABELS "gate;census" TIMEOUT 1200)
endforeach()
