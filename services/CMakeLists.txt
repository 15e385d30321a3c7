# services/common first: it defines tonus_service and tonus_service_executable().
tonus_add_subdirectories(FIRST common)
