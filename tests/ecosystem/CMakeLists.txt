# Interop tests with the robotics ecosystem's own client libraries (test-only npm packages in
# the root package.json): @mcap/core + fzstd read the MCAP exports, @foxglove/ws-protocol's
# FoxgloveClient (over `ws`) reads the live /foxglove stream. One CTest entry per scenario, each
# with its own `krhr --sim --port 0 --db <fresh file>`. Exit code 77 = skipped: node_modules
# missing outside CI (under CI=... that is a failure).
find_program(KRHR_NODE node)
set(KRHR_ECOSYSTEM_SCENARIOS mcap foxglove)
foreach(scenario IN LISTS KRHR_ECOSYSTEM_SCENARIOS)
  if(KRHR_NODE)
    add_test(NAME ecosystem_${scenario}
             COMMAND ${KRHR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/run.mjs ${scenario}
                     --krhr $<TARGET_FILE:krhr>)
  else()
    add_test(NAME ecosystem_${scenario}
             COMMAND sh -c "echo 'ecosystem test: node not found (run .ci/setup)'; [ -z \"$CI\" ] && exit 77; exit 1")
  endif()
  # Serial: each runs the 1 kHz simulation and streams or exports on 2 cores.
  set_tests_properties(ecosystem_${scenario} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                                                        RUN_SERIAL TRUE LABELS ecosystem)
endforeach()
