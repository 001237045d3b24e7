# `tessera`: the command-line client (local render, validate).
add_executable(tessera
    main.cpp
    cli_options.cpp
    interrupt.cpp
    output_file.cpp
    scene_input.cpp)
target_link_libraries(tessera PRIVATE tessera::renderer tessera_warnings)
