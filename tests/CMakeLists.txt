find_package(GTest REQUIRED)
include(GoogleTest)

# krhr_add_gtest(NAME <target> SOURCES <files...> LIBS <libs...>)
# One executable per unit; every TEST becomes its own CTest entry.
function(krhr_add_gtest)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main
                                            krhr_build_flags)
  target_compile_definitions(${ARG_NAME} PRIVATE KRHR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${ARG_NAME} DISCOVERY_MODE PRE_TEST
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

add_subdirectory(support)
add_subdirectory(kinematics)
add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(sim)
add_subdirectory(controller)
add_subdirectory(trajectory)
add_subdirectory(rt)
add_subdirectory(station)
add_subdirectory(store)
add_subdirectory(server)
add_subdirectory(app)
add_subdirectory(browser)
add_subdirectory(interop)
