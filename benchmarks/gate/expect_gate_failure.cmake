# Runs the quality gate with a regression switched on (ARGS, e.g. --set stages.rsp.method=reference_frame)
# and passes only if rsp-bench reports a failed gate: exit 1, summary.json "gate.passed" false with
# at least one failure, and no row that crashed (a regression must be a gate failure, not a crash).
# -DRSP_BENCH= -DRSP_REMESH= -DMANIFEST= -DTHRESHOLDS= -DOUT= -DEXTRA="--set;KEY=VALUE"
execute_process(
  COMMAND ${RSP_BENCH} run --manifest ${MANIFEST} --out ${OUT} --no-peers --no-cache --time-limit 150
          --rsp-remesh ${RSP_REMESH} --gate ${THRESHOLDS} ${EXTRA}
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
message("${err}")
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected rsp-bench to exit 1 (quality gate failed), got '${rc}'")
endif()
file(READ ${OUT}/summary.json summary)
string(JSON passed GET "${summary}" gate passed)
string(JSON nfail LENGTH "${summary}" gate failures)
if(passed OR nfail LESS 1)
  message(FATAL_ERROR "summary.json: gate.passed=${passed}, ${nfail} failure(s); expected a failed gate")
endif()
string(JSON nrows LENGTH "${summary}" rows)
math(EXPR last "${nrows} - 1")
foreach(i RANGE ${last})
  string(JSON status GET "${summary}" rows ${i} status)
  string(JSON model GET "${summary}" rows ${i} model)
  if(status STREQUAL "crashed")
    message(FATAL_ERROR "row ${model}: rsp-remesh crashed under the regression instead of failing cleanly")
  endif()
  message(STATUS "regression row ${model}: ${status}")
endforeach()
message(STATUS "quality gate failed as expected with ${nfail} failure(s)")
