# The tracer core: a library with no HTTP, no Asio and no JSON types in its public headers.
# Its sources sit in one folder per stage of the data flow, core -> scene -> world -> trace ->
# image, each including only its own or earlier stages (docs/architecture.md, "The
# renderer's stages"; scripts/check-layering.py checks it).
add_library(tessera_renderer STATIC
    src/core/huge_pages.cpp
    src/core/polygon.cpp
    src/core/rgb8_decoder.cpp
    src/core/version.cpp
    src/scene/error.cpp
    src/scene/json_reader.cpp
    src/scene/long_strings.cpp
    src/scene/mesh_file.cpp
    src/scene/mesh_transform.cpp
    src/scene/mtl_reader.cpp
    src/scene/nff.cpp
    src/scene/face_triangulation.cpp
    src/scene/obj_reader.cpp
    src/scene/ply_reader.cpp
    src/scene/relative_path.cpp
    src/scene/scene.cpp
    src/scene/scene_defaults.cpp
    src/scene/scene_json.cpp
    src/scene/texture_reader.cpp
    src/scene/validate.cpp
    src/world/bundle_cull.cpp
    src/world/bvh.cpp
    src/world/bvh4.cpp
    src/world/camera.cpp
    src/world/light_buffer.cpp
    src/world/world.cpp
    src/trace/intersect.cpp
    src/trace/pixel_block.cpp
    src/trace/region.cpp
    src/trace/render.cpp
    src/trace/render_stats.cpp
    src/trace/sampler.cpp
    src/trace/shading.cpp
    src/trace/tile_pool.cpp
    src/trace/tiles.cpp
    src/trace/work_estimate.cpp
    src/image/image.cpp
    src/image/image_io.cpp
    src/image/png_deflate.cpp
    src/image/png_encoder.cpp
)
add_library(tessera::renderer ALIAS tessera_renderer)
# tessera/version.h's build(): a hash of the renderer's sources, made anew on every build.
add_custom_target(tessera_build_id
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/build_id.h
            -P ${CMAKE_CURRENT_SOURCE_DIR}/build_id.cmake
    BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/build_id.h
    COMMENT "Hashing the renderer's sources (tessera::build())"
    VERBATIM)
add_dependencies(tessera_renderer tessera_build_id)
target_compile_definitions(tessera_renderer PRIVATE TESSERA_VERSION="${PROJECT_VERSION}")
target_include_directories(tessera_renderer
    PUBLIC include
    PRIVATE src ${STB_INCLUDE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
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
