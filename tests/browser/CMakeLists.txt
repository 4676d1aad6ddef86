# Browser tests: one CTest entry per scenario in scenarios/. Each starts its own
# `krhr --sim --port 0 --db <fresh file> --duration 400` and drives Debian's chromium
# (/usr/bin/chromium) with playwright-core from the root node_modules/ (npm ci, .ci/setup).
# Screenshots go to <build>/tests/browser/artifacts/. Exit code 77 = skipped: chromium or
# node_modules missing outside CI (under CI=... that is a failure), or a server feature the
# scenario needs is not there yet (the test prints which).
set(KRHR_BROWSER_SCENARIOS load tune teach review viewer reconnect pages stop params tls
                            rehearse)
# Serial (krhr_add_node_scenarios): each runs the 1 kHz simulation and a software-rendering
# browser on 2 cores.
krhr_add_node_scenarios(PREFIX browser RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run.mjs TIMEOUT 400
                        SCENARIOS ${KRHR_BROWSER_SCENARIOS}
                        ARGS --web ${PROJECT_SOURCE_DIR}/web --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
