# Benchmarks: they report, they do not pass or fail (CI only checks that each runs, tiny).
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE tessera::renderer tessera_warnings)

if(TESSERA_BUILD_TESTS)
    add_test(NAME bench_render_runs
             COMMAND render_bench --size 32x24 --threads 1,2 --repeat 1
                     ${PROJECT_SOURCE_DIR}/scenes/whitted.json ${PROJECT_SOURCE_DIR}/scenes/soft-shadows.json)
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
