# tools: the command line's output layer (tools/output: writers of every scenario's files, reports and
# observers that record runs) and the `ballast` command line itself (parses arguments, calls the
# libraries, prints).
file(GLOB_RECURSE BALLAST_OUTPUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/output/src/*.cpp)
add_library(ballast_output STATIC ${BALLAST_OUTPUT_SOURCES})
add_library(ballast::output ALIAS ballast_output)
target_include_directories(ballast_output PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/output/include)
target_link_libraries(ballast_output PUBLIC ballast::sim ballast::shape)
ballast_target_defaults(ballast_output)

file(GLOB_RECURSE BALLAST_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ballast/*.cpp)
add_executable(ballast ${BALLAST_CLI_SOURCES})
target_link_libraries(ballast PRIVATE ballast::output ballast::sim ballast::shape nlohmann_json::nlohmann_json
                                      tomlplusplus::tomlplusplus)
ballast_target_defaults(ballast)
