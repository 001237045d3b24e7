# A scene's id (tessera/client/scene_id.h): one definition, linked by the client and the
# server, so that both hash a scene and its files the same way. SHA-256 from OpenSSL's
# libcrypto, which cpp-httplib links already.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(tessera_scene_id STATIC src/scene_id.cpp)
target_include_directories(tessera_scene_id PUBLIC include)
target_link_libraries(tessera_scene_id PRIVATE OpenSSL::Crypto tessera_warnings)

# The client library: distributed tile renders over servers, batch tiles and their stitching.
# Other C++ programs can use it; the `tessera` program is a thin layer over it.
add_library(tessera_client STATIC
    src/batch_tile.cpp
    src/build_check.cpp
    src/disk_files.cpp
    src/distributed.cpp
    src/multipart_request.cpp
    src/quick_look.cpp
    src/scene_info.cpp
    src/stitch.cpp
    src/terminal_text.cpp
    src/tile_answer.cpp
    src/tiling.cpp)
add_library(tessera::client ALIAS tessera_client)
target_include_directories(tessera_client PUBLIC include)
target_link_libraries(tessera_client
    PUBLIC tessera::renderer tessera_scene_id
    PRIVATE PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads
            tessera_warnings)

# `tessera`: the command-line client.
add_executable(tessera
    main.cpp
    cli_options.cpp
    interrupt.cpp
    output_file.cpp
    progress_bar.cpp
    scene_input.cpp)
target_link_libraries(tessera PRIVATE tessera::client tessera::renderer tessera_warnings)
