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
