# Browser tests: one CTest entry per scenario in scenarios/. Each starts its own
# `krhr --sim --port 0 --db <fresh file> --duration 400` and drives Debian's chromium
# (/usr/bin/chromium) with playwright-core from the root node_modules/ (npm ci, .ci/setup).
# Screenshots go to <build>/tests/browser/artifacts/. Exit code 77 = skipped: chromium or
# node_modules missing outside CI (under CI=... that is a failure), or a server feature the
# scenario needs is not there yet (the test prints which).
find_program(KRHR_NODE node)
set(KRHR_BROWSER_SCENARIOS load tune teach review viewer reconnect pages stop params tls
                            rehearse)
foreach(scenario IN LISTS KRHR_BROWSER_SCENARIOS)
  if(KRHR_NODE)
    add_test(NAME browser_${scenario}
             COMMAND ${KRHR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/run.mjs ${scenario}
                     --krhr $<TARGET_FILE:krhr> --web ${PROJECT_SOURCE_DIR}/web
                     --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  else()
    add_test(NAME browser_${scenario}
             COMMAND sh -c "echo 'browser test: node not found (run .ci/setup)'; [ -z \"$CI\" ] && exit 77; exit 1")
  endif()
  # Serial: each test runs the 1 kHz simulation and a software-rendering browser on 2 cores.
  set_tests_properties(browser_${scenario} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE
                                                      LABELS browser)
endforeach()
