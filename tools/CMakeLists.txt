# tools: the `ballast` command line. Parses arguments, calls the libraries, prints.
file(GLOB_RECURSE BALLAST_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ballast/*.cpp)
add_executable(ballast ${BALLAST_CLI_SOURCES})
target_link_libraries(ballast PRIVATE ballast::shape nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
if(TARGET ballast::sim)
  target_link_libraries(ballast PRIVATE ballast::sim)
endif()
ballast_target_defaults(ballast)
