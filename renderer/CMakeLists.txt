# The tracer core: a library with no HTTP, no Asio and no JSON types in its public headers.
add_library(tessera_renderer STATIC
    src/bundle_cull.cpp
    src/bvh.cpp
    src/bvh4.cpp
    src/camera.cpp
    src/error.cpp
    src/image.cpp
    src/image_io.cpp
    src/intersect.cpp
    src/json_reader.cpp
    src/light_buffer.cpp
    src/mesh_transform.cpp
    src/nff_reader.cpp
    src/obj_reader.cpp
    src/pixel_block.cpp
    src/png_encoder.cpp
    src/polygon_shape.cpp
    src/region.cpp
    src/render.cpp
    src/sampler.cpp
    src/scene.cpp
    src/scene_json.cpp
    src/shading.cpp
    src/tiles.cpp
    src/validate.cpp
    src/work_estimate.cpp
    src/world.cpp
)
add_library(tessera::renderer ALIAS tessera_renderer)
target_include_directories(tessera_renderer
    PUBLIC include
    PRIVATE src ${STB_INCLUDE_DIR})
target_link_libraries(tessera_renderer
    PUBLIC Threads::Threads
    PRIVATE nlohmann_json::nlohmann_json Boost::headers ZLIB::ZLIB
            tessera_warnings tessera_fp)
# Determinism holds for consumers too: inline code from the public headers is compiled by them.
target_compile_options(tessera_renderer INTERFACE -ffp-contract=off)

# Profile-guided optimisation (TESSERA_PGO, scripts/build-release.sh). The profile's files are
# named after the objects' paths below the build directory, so that one build (pgo-train)
# writes them and another (release) reads them. The profile changes where the compiler puts
# branches and what it inlines, never what the arithmetic is (-ffp-contract=off and no
# fast-math hold either way); the script checks that both builds draw the same bytes.
if(TESSERA_PGO STREQUAL "generate")
    target_compile_options(tessera_renderer PRIVATE
        -fprofile-generate=${TESSERA_PGO_DIR} -fprofile-prefix-path=${CMAKE_BINARY_DIR}
        -fprofile-update=atomic)  # the BVH build runs on several threads, even in training
    target_link_options(tessera_renderer INTERFACE -fprofile-generate=${TESSERA_PGO_DIR})
elseif(TESSERA_PGO STREQUAL "use")
    set(stamp ${TESSERA_PGO_DIR}/trained.stamp)
    if(NOT EXISTS ${stamp})
        message(FATAL_ERROR "TESSERA_PGO=use: no profile in ${TESSERA_PGO_DIR} (scripts/build-release.sh makes it)")
    endif()
    # Code the training never ran keeps its ordinary optimisation (partial training), and a
    # source edited since the profile was made is compiled without the profile of what changed
    # (no coverage-mismatch error); a new profile (its stamp) recompiles the library.
    target_compile_options(tessera_renderer PRIVATE
        -fprofile-use=${TESSERA_PGO_DIR} -fprofile-prefix-path=${CMAKE_BINARY_DIR}
        -fprofile-partial-training -Wno-missing-profile -Wno-coverage-mismatch)
    get_target_property(renderer_sources tessera_renderer SOURCES)
    set_source_files_properties(${renderer_sources} TARGET_DIRECTORY tessera_renderer
                                PROPERTIES OBJECT_DEPENDS ${stamp})
elseif(NOT TESSERA_PGO STREQUAL "")
    message(FATAL_ERROR "TESSERA_PGO: ${TESSERA_PGO} is not generate, use or empty")
endif()
