# tessera-server: the HTTP API v1 over the renderer library (docs/http-api.md).

# Everything but main(), so that tests and the bench run the same server in-process.
add_library(tessera_server STATIC
    access_log.cpp
    api_error.cpp
    connection_probe.cpp
    events.cpp
    examples.cpp
    http_api.cpp
    job_json.cpp
    jobs.cpp
    metrics.cpp
    options.cpp
    render_pool.cpp
    request_checks.cpp
    watchdog.cpp)
add_library(tessera::server ALIAS tessera_server)
target_include_directories(tessera_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tessera_server
    PUBLIC tessera::renderer PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json Boost::headers
           Threads::Threads
    PRIVATE tessera_warnings)
target_compile_definitions(tessera_server PRIVATE
    TESSERA_SOURCE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

add_executable(tessera-server main.cpp)
target_link_libraries(tessera-server PRIVATE tessera_server tessera_warnings)
