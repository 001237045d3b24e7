# The fuzz targets, one per file (<name>_fuzzer.cpp, named after what it reads), each built
# one of two ways from the same source:
#  - TESSERA_FUZZ=ON (the `fuzz` preset, clang): a libFuzzer program, which bench/fuzz.sh runs
#    for a set time;
#  - otherwise (any compiler): linked with replay_main.cpp into an ordinary program that
#    replays tests/fuzz/corpus/<name>/ (seeds and the minimized corpus) and
#    tests/fuzz/crashes/<name>/ (every crash found, kept as a regression input): the CTest
#    tests fuzz_replay_<name>, which CI runs with the rest of the suite.
set(tessera_fuzz_targets scene_json nff obj http_request)
if(TESSERA_BUILD_TESTS AND NOT TESSERA_FUZZ)
    add_library(tessera_fuzz_replay OBJECT replay_main.cpp)
    target_link_libraries(tessera_fuzz_replay PRIVATE tessera_warnings)
endif()

foreach(name ${tessera_fuzz_targets})
    set(target ${name}_fuzzer)
    if(TESSERA_FUZZ)
        add_executable(${target} ${target}.cpp)
        target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    elseif(TESSERA_BUILD_TESTS)
        add_executable(${target} ${target}.cpp $<TARGET_OBJECTS:tessera_fuzz_replay>)
    else()
        continue()
    endif()
    target_link_libraries(${target} PRIVATE tessera::renderer tessera_warnings tessera_fp)
    # obj_reader.h is the renderer's own header (the OBJ form is reached only through a mesh).
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/renderer/src)
    if(name STREQUAL "http_request")
        target_link_libraries(${target} PRIVATE tessera::server)
    endif()

    if(TESSERA_BUILD_TESTS AND NOT TESSERA_FUZZ)
        set(inputs ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${name})
        if(EXISTS ${PROJECT_SOURCE_DIR}/tests/fuzz/crashes/${name})
            list(APPEND inputs ${PROJECT_SOURCE_DIR}/tests/fuzz/crashes/${name})
        endif()
        add_test(NAME fuzz_replay_${name} COMMAND ${target} ${inputs})
        set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 300)
    endif()
endforeach()
