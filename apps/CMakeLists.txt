add_subdirectory(orrery)
