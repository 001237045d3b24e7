# tessera-server: the HTTP API v1 over the renderer library (docs/http-api.md).
# The web page (server/web/), embedded in the binary: web_embed.cmake turns these files into
# byte arrays at build time, so that GET / needs no file beside the server. index.html first
# (it is "/"); a file not listed here is not served. The page needs no npm to build.
set(TESSERA_WEB_FILES index.html style.css favicon.svg app.js editor.js json-text.js chart.js
    api.js auth.js event-stream.js model-files.js)
list(TRANSFORM TESSERA_WEB_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/ OUTPUT_VARIABLE web_paths)
string(JOIN "," web_list ${TESSERA_WEB_FILES})
add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
    COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web -DWEB_FILES=${web_list}
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/web_embed.cmake
    DEPENDS ${web_paths} ${CMAKE_CURRENT_SOURCE_DIR}/web_embed.cmake
    COMMENT "Embedding the web page (server/web/)"
    VERBATIM)

# Everything but main(), so that tests and the bench run the same server in-process.
add_library(tessera_server STATIC
    ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
    access_log.cpp
    api_error.cpp
    bounded_server.cpp
    charts.cpp
    connection_probe.cpp
    data_dir.cpp
    events.cpp
    examples.cpp
    http_api.cpp
    job_json.cpp
    jobs.cpp
    malloc_policy.cpp
    metrics.cpp
    multipart_body.cpp
    options.cpp
    origin_check.cpp
    render_pool.cpp
    request_checks.cpp
    scene_cache.cpp
    stack_trim.cpp
    tokens.cpp
    warnings_answer.cpp
    watchdog.cpp)
add_library(tessera::server ALIAS tessera_server)
target_include_directories(tessera_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# OpenSSL's libcrypto (SHA-256 and a constant-time compare for the tokens) is there already:
# Debian's cpp-httplib is built with OpenSSL support and links it.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(tessera_server
    PUBLIC tessera::renderer tessera_scene_id PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json
           Boost::headers Threads::Threads
    PRIVATE OpenSSL::Crypto tessera_warnings)
target_compile_definitions(tessera_server PRIVATE
    TESSERA_SOURCE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    TESSERA_SOURCE_CHARTS_DIR="${PROJECT_SOURCE_DIR}/docs/charts")

add_executable(tessera-server main.cpp)
target_link_libraries(tessera-server PRIVATE tessera_server tessera_warnings)
