find_package(GTest REQUIRED)
include(GoogleTest)

# How much longer the waits of tests that wait on renders are (never what they check): the
# sanitizer builds trace several times slower than Release.
set(TESSERA_TEST_SLOWDOWN 1)
if(TESSERA_SANITIZER)
    set(TESSERA_TEST_SLOWDOWN 5)
endif()

# One test binary per component; each test is its own ctest entry (gtest_discover_tests).
add_executable(renderer_tests
    renderer/cluttered_scene.cpp
    renderer/core/portable_math_test.cpp
    renderer/scene/assimp_obj_test.cpp
    renderer/scene/long_strings_test.cpp
    renderer/scene/mesh_file_test.cpp
    renderer/scene/nff_test.cpp
    renderer/scene/obj_reader_parallel_test.cpp
    renderer/scene/obj_reader_test.cpp
    renderer/scene/ply_reader_test.cpp
    renderer/scene/scene_json_test.cpp
    renderer/scene/valid_scene_test.cpp
    renderer/scene/validate_test.cpp
    renderer/world/bundle_cull_test.cpp
    renderer/world/bvh_identity_test.cpp
    renderer/world/bvh_test.cpp
    renderer/world/camera_test.cpp
    renderer/world/large_allocator_test.cpp
    renderer/world/light_buffer_test.cpp
    renderer/world/world_test.cpp
    renderer/world/world_threads_test.cpp
    renderer/trace/adaptive_light_test.cpp
    renderer/trace/adaptive_sampling_test.cpp
    renderer/trace/cancel_test.cpp
    renderer/trace/determinism_test.cpp
    renderer/trace/glass_sphere_refraction_test.cpp
    renderer/trace/intersection_test.cpp
    renderer/trace/point_light_falloff_test.cpp
    renderer/trace/rect_light_convergence_test.cpp
    renderer/trace/sampler_test.cpp
    renderer/trace/scenes_test.cpp
    renderer/trace/shading_test.cpp
    renderer/trace/silhouette_coverage_test.cpp
    renderer/trace/spd_test.cpp
    renderer/trace/stability_test.cpp
    renderer/trace/terminator_test.cpp
    renderer/trace/tiles_test.cpp
    renderer/trace/work_estimate_test.cpp
    renderer/image/image_io_test.cpp
    renderer/image/image_test.cpp
    renderer/image/png_encoder_test.cpp
)
# The tests sit in the renderer's stage folders (renderer/<stage>/); their shared scenes and
# helpers at renderer/, included by name.
target_include_directories(renderer_tests PRIVATE ${PROJECT_SOURCE_DIR}/renderer/src
                           ${CMAKE_CURRENT_SOURCE_DIR}/renderer)
target_link_libraries(renderer_tests PRIVATE tessera::renderer GTest::gtest_main ZLIB::ZLIB tessera_warnings tessera_fp)
target_compile_definitions(renderer_tests PRIVATE
    TESSERA_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    TESSERA_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    TESSERA_RENDERER_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/renderer/data")
# Under ThreadSanitizer (the tsan preset) only what runs threads is registered: of the
# renderer, the tiles, determinism and cancellation tests (thread pools, cancel flags), the
# threaded BVH builds (the same World on 1 and 2 threads), the OBJ reader's chunks on threads,
# the renders on two threads that count rays (SPD, the work estimate) and
# the PNG encoder's (bands on threads); the server's and the
# client's tests; the server as a process; the cluster test. The rest is single-threaded and
# runs under ASan and UBSan (the asan preset) with everything else.
set(tsan_only_threads "")
if(TESSERA_SANITIZER STREQUAL "thread")
    set(tsan_only_threads TEST_FILTER
        "Tiles.*:Determinism.*:*/Determinism.*:Cancel.*:Bvh.ThreadsBuildTheSameTree:BvhIdentity.*:WorldThreads.*:ObjReaderParallel.*:Spd.*RayCounts*:WorkEstimate.Bounds*:PngEncoder.*")
endif()
gtest_discover_tests(renderer_tests DISCOVERY_TIMEOUT 60 ${tsan_only_threads})

if(NOT TESSERA_SANITIZER STREQUAL "thread")
    # Each public header compiles on its own: one translation unit per header.
    file(GLOB tessera_public_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/renderer/include/tessera/*.h)
    set(header_tus)
    foreach(header ${tessera_public_headers})
        get_filename_component(name ${header} NAME_WE)
        set(tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${name}_alone.cpp)
        file(WRITE ${tu} "#include \"tessera/${name}.h\"\n#include \"tessera/${name}.h\"\n")
        list(APPEND header_tus ${tu})
    endforeach()
    add_library(tessera_headers_alone OBJECT ${header_tus})
    target_link_libraries(tessera_headers_alone PRIVATE tessera::renderer tessera_warnings)

    # The command line, driven as a user drives it.
    add_test(NAME cli COMMAND ${CMAKE_COMMAND} -E env TESSERA=$<TARGET_FILE:tessera>
             TESSERA_SERVER=$<TARGET_FILE:tessera-server> SCENES=${PROJECT_SOURCE_DIR}/scenes
             bash ${CMAKE_CURRENT_SOURCE_DIR}/client/cli_test.sh)
endif()

if(NOT TESSERA_SANITIZER)
    # Checks of the sources themselves, once (in Release): the renderer's includes run only to
    # its own or earlier stages, in no circle (scripts/check-layering.py), and every C++ file
    # the project owns is clang-format clean.
    add_test(NAME layering COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-layering.py
                                   ${PROJECT_SOURCE_DIR}/renderer)
    add_test(NAME format_check
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${PROJECT_SOURCE_DIR})
endif()

# The server's tests (tests/server/CMakeLists.txt).
add_subdirectory(server)

if(NOT TESSERA_SANITIZER)
    # The web page in a real browser (Debian's chromium driven by playwright-core from npm):
    # tests/e2e/run.sh starts the server built here on a free port; screenshots of each state go
    # to e2e-screenshots/ in the build folder. Release only: the browser is not instrumented,
    # and the server's paths it drives are the hostile and server tests' under the sanitizers
    # (it took 3 minutes of CI under them).
    add_test(NAME e2e_browser
             COMMAND ${CMAKE_COMMAND} -E env TESSERA_SERVER=$<TARGET_FILE:tessera-server>
                     TESSERA_E2E_OUT=${CMAKE_BINARY_DIR}/e2e-screenshots
                     TESSERA_E2E_SLOWDOWN=${TESSERA_TEST_SLOWDOWN}
                     bash ${PROJECT_SOURCE_DIR}/tests/e2e/run.sh)
    math(EXPR e2e_timeout "300 * ${TESSERA_TEST_SLOWDOWN}")
    set_tests_properties(e2e_browser PROPERTIES TIMEOUT ${e2e_timeout})
endif()

# The client library: distributed renders against in-process servers, batch tiles, stitch.
add_executable(client_tests
    client/distributed_test.cpp
    client/fake_scene_server.cpp
    client/hostile_server_test.cpp
    client/scene_files_test.cpp
    client/scene_id_test.cpp
    client/scene_upload_test.cpp
    client/server_warnings_test.cpp
    client/stitch_test.cpp
    client/terminal_text_test.cpp
    client/tile_answer_test.cpp
    client/tiling_test.cpp)
target_link_libraries(client_tests PRIVATE tessera::client tessera::server GTest::gtest_main
                      ZLIB::ZLIB nlohmann_json::nlohmann_json tessera_warnings)
gtest_discover_tests(client_tests DISCOVERY_TIMEOUT 60)

# Three servers behind a real nginx (config generated from docker/nginx.conf) on loopback:
# through nginx, with a server killed mid-render, the client's own retries, batch tiles.
# In Release and under ThreadSanitizer (its failover is threads and sockets); under ASan the
# client's failover is client_tests' against in-process servers.
if(NOT TESSERA_SANITIZER STREQUAL "address")
    add_test(NAME distributed_nginx
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/distributed/nginx_e2e.py
                     $<TARGET_FILE:tessera> $<TARGET_FILE:tessera-server> ${PROJECT_SOURCE_DIR})
    set_tests_properties(distributed_nginx PROPERTIES TIMEOUT 600
                         ENVIRONMENT TESSERA_TEST_SLOWDOWN=${TESSERA_TEST_SLOWDOWN})
endif()

if(NOT TESSERA_SANITIZER STREQUAL "thread")
    # The container and cluster files parse, and agree with each other and with the server.
    add_test(NAME docker_files
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/distributed/docker_files_test.py
                     ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tessera-server>)

    # docker/slurm/render.sh against a stand-in for sbatch.
    add_test(NAME slurm_array
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/distributed/slurm_test.sh
                     $<TARGET_FILE:tessera> ${PROJECT_SOURCE_DIR})
endif()

if(NOT TESSERA_SANITIZER STREQUAL "thread")
    # The bench's error metrics (what the speed-against-accuracy chart measures with).
    add_executable(bench_tests bench/image_metrics_test.cpp
                   ${PROJECT_SOURCE_DIR}/bench/image_metrics.cpp)
    target_include_directories(bench_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench)
    target_link_libraries(bench_tests PRIVATE tessera::renderer GTest::gtest_main
                          tessera_warnings)
    gtest_discover_tests(bench_tests DISCOVERY_TIMEOUT 60)
endif()

# The golden images (tests/golden/): every example scene and both SPD scenes, rendered by the
# CLI, against the stored references with zero tolerance, in every build (the determinism
# promise covers Release, PGO and the sanitizer builds; under TSan a subset, below).
# scripts/update-golden.sh regenerates them; the last run's renders are kept in
# golden-actual/ in the build folder.
# Under ThreadSanitizer, whose arithmetic is the ASan build's (-O1), only the scenes also
# rendered on other thread counts and tile sizes: the races are what it is there for.
set(golden_only)
if(TESSERA_SANITIZER STREQUAL "thread")
    set(golden_only --only whitted spd-balls)
endif()
add_test(NAME golden_images
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.py check
                 --tessera $<TARGET_FILE:tessera> --source ${PROJECT_SOURCE_DIR}
                 --out ${CMAKE_BINARY_DIR}/golden-actual ${golden_only})
math(EXPR golden_timeout "120 * ${TESSERA_TEST_SLOWDOWN}")
set_tests_properties(golden_images PROPERTIES TIMEOUT ${golden_timeout})
# ...and that check fails on references one pixel or one float hash off.
add_test(NAME golden_selftest
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_selftest.py $<TARGET_FILE:tessera>)
