add_subdirectory(core)
add_subdirectory(edmd)
add_subdirectory(dem)
add_subdirectory(io)
