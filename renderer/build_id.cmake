# Writes OUTPUT, a header defining TESSERA_SOURCE_ID: a hash of every file of the renderer's
# sources and its CMakeLists.txt (SOURCE_DIR), so that two builds of the same renderer have the same id, whatever was
# committed, and a checkout without git (a container's build) has one too. Run on every build;
# the header changes only when the sources do.
file(GLOB_RECURSE sources RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/src/* ${SOURCE_DIR}/include/*
     ${SOURCE_DIR}/CMakeLists.txt)
list(SORT sources)
set(listing "")
foreach(source IN LISTS sources)
    file(SHA256 ${SOURCE_DIR}/${source} digest)
    string(APPEND listing "${source} ${digest}\n")
endforeach()
string(SHA256 id "${listing}")
string(SUBSTRING ${id} 0 12 id)
file(WRITE ${OUTPUT}.new "#define TESSERA_SOURCE_ID \"${id}\"\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUTPUT}.new ${OUTPUT})
file(REMOVE ${OUTPUT}.new)
