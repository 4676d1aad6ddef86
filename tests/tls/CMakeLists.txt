# The encrypted station with real TLS clients (node's tls/https, the `ws` package): HTTPS, WSS,
# the plain-HTTP redirect, the token's transport, wrong tokens as events, no token in the output
# or the database. Exit code 77 = skipped (node or node_modules missing outside CI).
find_program(KRHR_NODE node)
if(KRHR_NODE)
  add_test(NAME net_tls COMMAND ${KRHR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/tls_test.mjs
                                --krhr $<TARGET_FILE:krhr>)
else()
  add_test(NAME net_tls
           COMMAND sh -c "echo 'tls test: node not found (run .ci/setup)'; [ -z \"$CI\" ] && exit 77; exit 1")
endif()
set_tests_properties(net_tls PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240)
