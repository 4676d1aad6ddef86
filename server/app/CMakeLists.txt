# The krhr binary: main() dispatches to the subcommands listed in commands.cpp.
add_executable(krhr
  main.cpp
  commands.cpp
  station_command.cpp
)
target_include_directories(krhr PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(krhr PRIVATE krhr_build_flags)
set_target_properties(krhr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS krhr RUNTIME DESTINATION bin)
