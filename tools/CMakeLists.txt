add_subdirectory(reflo)
