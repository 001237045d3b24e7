# The server's tests: a real server on port 0 in the test process with a real client
# (server_tests), and the real program driven as a process (flags, exit codes, SIGTERM drain).
add_executable(server_tests
    access_log_test.cpp
    connection_probe_test.cpp
    data_dir_test.cpp
    http_api_test.cpp
    jobs_test.cpp
    metrics_test.cpp
    multipart_body_test.cpp
    options_test.cpp
    parse_budget_test.cpp
    render_pool_test.cpp
    request_checks_test.cpp
    scene_cache_test.cpp
    scene_defaults_test.cpp
    scene_warnings_test.cpp
    test_server.cpp)
target_link_libraries(server_tests PRIVATE tessera::server GTest::gtest_main tessera_warnings)
target_compile_definitions(server_tests PRIVATE TESSERA_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
                           TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN})
target_compile_definitions(server_tests PRIVATE
    TESSERA_CHARTS_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/e2e/fixtures")
math(EXPR server_test_timeout "120 * ${TESSERA_TEST_SLOWDOWN}")
gtest_discover_tests(server_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${server_test_timeout})

add_test(NAME server_process
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/server_process_test.py
                 $<TARGET_FILE:tessera-server> ${PROJECT_SOURCE_DIR})
math(EXPR server_process_timeout "180 * ${TESSERA_TEST_SLOWDOWN}")
set_tests_properties(server_process PROPERTIES TIMEOUT ${server_process_timeout}
                     ENVIRONMENT TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN})

# A corpus of thousands of hostile requests over real HTTP against the real program: every
# answer a 4xx with the error body (or a 2xx where the request is valid), no 5xx, no crash,
# each within a bound, peak memory within a bound; summary by category on stdout.
add_test(NAME hostile_http
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/hostile_http_test.py
                 $<TARGET_FILE:tessera-server> ${PROJECT_SOURCE_DIR})
# Under the sanitizers memory is larger (shadow memory, quarantine) and answers slower.
set(hostile_rss_mb 1536)
if(TESSERA_SANITIZER)
    set(hostile_rss_mb 6144)
endif()
math(EXPR hostile_timeout "300 * ${TESSERA_TEST_SLOWDOWN}")
set_tests_properties(hostile_http PROPERTIES TIMEOUT ${hostile_timeout}
                     ENVIRONMENT "TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN};TESSERA_HOSTILE_RSS_LIMIT_MB=${hostile_rss_mb};TESSERA_SANITIZER=${TESSERA_SANITIZER}")

# Faults against the real program: a client gone mid-render (cancelled, slot freed), a job
# cancelled at every state, SIGTERM with renders and jobs in flight.
add_test(NAME server_faults
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/faults_test.py $<TARGET_FILE:tessera-server>)
set_tests_properties(server_faults PROPERTIES TIMEOUT ${server_process_timeout}
                     ENVIRONMENT "TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN};TESSERA_SANITIZER=${TESSERA_SANITIZER}")

# Security properties of the real program: loopback by default, no file read from a scene,
# the headers of every answer, the page's Content-Security-Policy.
add_test(NAME server_security
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/security_test.py $<TARGET_FILE:tessera-server>)
set_tests_properties(server_security PROPERTIES TIMEOUT ${server_process_timeout}
                     ENVIRONMENT TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN})

# The gate before any handler, against the real program: multi-range requests refused small
# and without memory, cross-site changes and rebound Host names refused, no server path in a
# 404.
add_test(NAME server_gate
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/gate_test.py $<TARGET_FILE:tessera-server>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(server_gate PROPERTIES TIMEOUT ${server_process_timeout}
                     ENVIRONMENT "TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN};TESSERA_SANITIZER=${TESSERA_SANITIZER}")

# Bearer tokens against the real program: none, wrong, right, another token's job, a SIGHUP
# reload with a render in flight, and no token in the logs.
add_test(NAME server_tokens
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tokens_test.py $<TARGET_FILE:tessera-server>)
set_tests_properties(server_tokens PROPERTIES TIMEOUT ${server_process_timeout}
                     ENVIRONMENT TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN})

# Kept scenes against the real program: the hash checked, upload/HEAD/GET/DELETE, an invalid
# scene refused at upload, renders by id byte-identical to renders with the scene, eviction
# under a small --scene-cache-mb, one build for concurrent uploads, the version headers, and
# scenes per token.
add_test(NAME server_scenes
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scenes_test.py $<TARGET_FILE:tessera-server>)
set_tests_properties(server_scenes PROPERTIES TIMEOUT ${server_process_timeout}
                     ENVIRONMENT TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN})
