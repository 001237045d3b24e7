# Benchmarks: they report, they do not pass or fail (CI only checks that each runs, tiny).
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE tessera::renderer tessera_warnings)

if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_render_runs
             COMMAND render_bench --size 32x24 --threads 1,2 --repeat 1
                     ${PROJECT_SOURCE_DIR}/scenes/whitted.json ${PROJECT_SOURCE_DIR}/scenes/soft-shadows.json)
endif()
