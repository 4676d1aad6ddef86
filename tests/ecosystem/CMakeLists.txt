# Interop tests with the robotics ecosystem's own client libraries (test-only npm packages in
# the root package.json): @mcap/core + fzstd read the MCAP exports, @foxglove/ws-protocol's
# FoxgloveClient (over `ws`) reads the live /foxglove stream. One CTest entry per scenario, each
# with its own `krhr --sim --port 0 --db <fresh file>`. Exit code 77 = skipped: node_modules
# missing outside CI (under CI=... that is a failure).
set(KRHR_ECOSYSTEM_SCENARIOS mcap foxglove)
# Serial: each runs the 1 kHz simulation and streams or exports on 2 cores.
krhr_add_node_scenarios(PREFIX ecosystem RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run.mjs TIMEOUT 300
                        SCENARIOS ${KRHR_ECOSYSTEM_SCENARIOS})
