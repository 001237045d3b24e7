# Benchmarks: they report, they do not pass or fail (CI only checks that each runs, tiny).
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE tessera::renderer tessera_warnings)

if(TESSERA_BUILD_TESTS)
    # The whole comparison (POV-Ray, Embree, SPD, PNG) at a tiny size, only to prove it runs.
    add_test(NAME bench_compare_runs
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare.py --quick --no-build
                     --build-dir ${CMAKE_BINARY_DIR} --out ${CMAKE_BINARY_DIR}/bench-quick)
    add_test(NAME bench_render_runs
             COMMAND render_bench --size 32x24 --threads 1,2 --repeat 1
                     ${PROJECT_SOURCE_DIR}/scenes/whitted.json ${PROJECT_SOURCE_DIR}/scenes/soft-shadows.json)
endif()

# Reading a scene: parse and build on 1 and 2 threads against nlohmann-json's DOM parse
# (bench/parse_bench.cpp); here a terrain of 2,000 triangles, only to prove it runs.
add_executable(parse_bench parse_bench.cpp)
target_link_libraries(parse_bench PRIVATE tessera::renderer nlohmann_json::nlohmann_json
                      tessera_warnings)
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_parse_runs
             COMMAND bash -c "python3 \"$1\" --triangles 2000 --size 64x36 \"$2\" && \"$3\" --repeat 1 \"$2\""
                     bench_parse ${CMAKE_CURRENT_SOURCE_DIR}/heavy_scene.py
                     ${CMAKE_BINARY_DIR}/bench-parse-heavy.json $<TARGET_FILE:parse_bench>)
endif()

# The torture suite of the textbook methods against Tessera's (docs/charts/stability.*): it
# shares the naive references and the measurements with tests/renderer/trace/stability_test.cpp.
add_executable(stability stability.cpp)
target_include_directories(stability PRIVATE ${PROJECT_SOURCE_DIR}/renderer/src
                           ${PROJECT_SOURCE_DIR}/tests/renderer/naive)
target_link_libraries(stability PRIVATE tessera::renderer tessera_warnings tessera_fp)
target_compile_definitions(stability PRIVATE TESSERA_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
                           TESSERA_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_stability_runs
             COMMAND stability --quick --csv ${CMAKE_BINARY_DIR}/stability-quick.csv)
endif()

# The Embree comparison links Embree; nothing else does (the renderer never depends on it).
find_package(embree 3 QUIET)
if(embree_FOUND)
    add_executable(embree_bench embree_bench.cpp)
    target_include_directories(embree_bench PRIVATE ${PROJECT_SOURCE_DIR}/renderer/src)
    target_link_libraries(embree_bench PRIVATE tessera::renderer embree tessera_warnings tessera_fp)
    if(TESSERA_BUILD_TESTS)
        add_test(NAME bench_embree_runs
                 COMMAND embree_bench --triangles 2000 --size 64x36 --threads 1,2 --repeat 1)
    endif()
else()
    message(STATUS "Embree not found: embree_bench is not built (apt-get install libembree-dev)")
endif()

# What HTTP costs on top of the renderer (tessera-server in-process against the library and
# the CLI).
add_executable(http_bench http_bench.cpp)
target_link_libraries(http_bench PRIVATE tessera::server tessera_warnings)
target_compile_definitions(http_bench PRIVATE TESSERA_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
                           TESSERA_CLI="$<TARGET_FILE:tessera>")
add_dependencies(http_bench tessera)
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_http_runs
             COMMAND http_bench --repeat 3 --load-seconds 0.3 --big 64x36 --big-repeat 1)
endif()

# Scaling over 1 and 2 servers of one render thread each, with the time split
# (bench/scaling.py; docs/distributed.md).
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_scaling_runs
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scaling.py --quick
                     --tessera $<TARGET_FILE:tessera> --server $<TARGET_FILE:tessera-server>)
endif()

# 64 clients of mixed renders and jobs for 60 s, three rounds (bench/load_bench.py;
# docs/reliability.md); here 4 clients for 2 s, only to prove it runs. It fails on an
# answer other than the expected or 503 with Retry-After, and on leaked threads or descriptors.
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_load_runs
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/load_bench.py
                     --server $<TARGET_FILE:tessera-server> --clients 4 --seconds 2 --rounds 1)
endif()

# The threads concurrent heavy renders keep busy, against --threads (bench/threads.py); here a
# small mesh, only to prove it runs (it fails on a busy thread over the bound all the same).
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_threads_runs
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/threads.py
                     --server $<TARGET_FILE:tessera-server> --threads 1 --concurrent 2
                     --triangles 20000 --size 64x48)
endif()

# bench/compare.py writes its tables into docs/performance.md: the writer on made-up results.
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_compare_docs
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_docs_check.py)
endif()

# 100,000 mixed valid and hostile requests, sampling memory, threads and descriptors
# (bench/soak.py; docs/charts/soak.png); here 2,000, only to prove it runs and its checks hold.
if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_soak_runs
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/soak.py $<TARGET_FILE:tessera-server>
                     --requests 2000 --out ${CMAKE_BINARY_DIR}/bench-soak)
    set_tests_properties(bench_soak_runs PROPERTIES LABELS bench TIMEOUT 300)
endif()

# Speed against accuracy: render time and error against a reference (bench/accuracy.py).
add_executable(accuracy_bench accuracy_bench.cpp image_metrics.cpp)
target_include_directories(accuracy_bench PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(accuracy_bench PRIVATE tessera::renderer tessera_warnings)
if(TESSERA_BUILD_TESTS)
    # The whole sweep at a toy size, without the charts (no matplotlib needed): it only proves
    # that the bench runs.
    add_test(NAME bench_accuracy_runs
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/accuracy.py --tiny --no-plot
                     --build-dir ${CMAKE_BINARY_DIR} --out ${CMAKE_BINARY_DIR}/accuracy-tiny)
endif()
