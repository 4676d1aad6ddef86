# CANopen interop tests: one CTest entry per scenario in scenarios/. The peers are node-canopen
# (root node_modules/, npm ci, .ci/setup) on cannelloni UDP tunnels, or a second krhr
# (sim-drives). Exit code 77 = skipped: node-canopen missing outside CI (under CI=... a failure).
set(KRHR_INTEROP_SCENARIOS
  epos4_cyclic      # 3a: bring-up, > 10 s of exchange, SIGTERM, a second start
  epos4_emcy        # 3a: EMCY -> fault 30 naming it
  epos4_silent      # 3a: silent drive -> fault 31
  epos4_sdo_abort   # 3a: SDO abort during bring-up -> refused, naming node, object, abort
  master_vs_sim     # 3b: node-canopen master against krhr sim-drives
  krhr_vs_sim       # 3c: krhr against krhr sim-drives, 1 kHz, > 10 s
  scan_check        # 5: krhr drives scan and check
)
# Serial: wall-clock 1 kHz processes on 2 cores; their windows tolerate stalls, not a crowd.
krhr_add_node_scenarios(PREFIX interop RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run.mjs TIMEOUT 240
                        SCENARIOS ${KRHR_INTEROP_SCENARIOS})
