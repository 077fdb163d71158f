gei_add_subdirectories()
