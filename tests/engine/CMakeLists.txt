add_subdirectory(core)
add_subdirectory(session)
add_subdirectory(sim)
add_subdirectory(pipeline)
