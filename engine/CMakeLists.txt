# The engine: algorithm libraries with no Qt anywhere (design.md). One target per folder.
configure_file(core/version.h.in "${PROJECT_BINARY_DIR}/generated/engine/core/version.h" @ONLY)
add_subdirectory(core)
add_subdirectory(session)
add_subdirectory(sim)
add_subdirectory(stereo)
add_subdirectory(landing)
add_subdirectory(field)
add_subdirectory(pipeline)
