# Catch2 v2 tests, one executable per library, discovered into CTest with labels from their tags.
include(Catch)
# Exit code of a test that skipped because a resource is absent (tests/libshape/test_resources.h,
# tests/cli/lib/resources.sh): ctest reports it as skipped, never as passed.
set(BALLAST_TEST_SKIP_CODE 77)
file(GLOB_RECURSE SHAPE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/libshape/*.cpp)
add_executable(test_shape ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${SHAPE_TESTS})
target_link_libraries(test_shape PRIVATE ballast::shape Catch2::Catch2)
# The folders mirror libshape/src/; shared fixtures stay at the top of tests/libshape/.
target_include_directories(test_shape PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/libshape)
target_compile_definitions(test_shape PRIVATE BALLAST_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
                                              BALLAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                              BALLAST_TEST_SKIP_CODE=${BALLAST_TEST_SKIP_CODE})
ballast_target_defaults(test_shape)
# PCL's own PCD reader and writer are the oracle of scan/test_read_pcd.cpp (the library reads PCD itself),
# and its NormalEstimation that of scan/test_read_point_cloud.cpp (the library searches FLANN itself).
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features)
target_include_directories(test_shape SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_shape PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(test_shape PRIVATE ${PCL_LIBRARIES})
# A test whose name ctest cannot pass back to Catch (a ';' splits it into a CMake list, wherever in
# the name it is) would run no test case and pass: that output fails it instead.
catch_discover_tests(test_shape PROPERTIES LABELS unit SKIP_RETURN_CODE ${BALLAST_TEST_SKIP_CODE}
                                           FAIL_REGULAR_EXPRESSION "No test cases matched")

# End-to-end tests of the command line (shell scripts driving build/bin/ballast).
file(GLOB CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:ballast> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS e2e SKIP_RETURN_CODE ${BALLAST_TEST_SKIP_CODE}
                                             ENVIRONMENT "BALLAST_TEST_SKIP_CODE=${BALLAST_TEST_SKIP_CODE}")
endforeach()

# The DEM engine's tests (tests/sim/), one executable.
file(GLOB_RECURSE SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
if(SIM_TESTS AND TARGET ballast::sim)
  add_executable(test_sim ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${SIM_TESTS})
  target_link_libraries(test_sim PRIVATE ballast::sim Catch2::Catch2)
  # The folders mirror sim/src/; shared fixtures stay at the top of tests/sim/ and tests/libshape/.
  target_include_directories(test_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sim ${CMAKE_CURRENT_SOURCE_DIR}/libshape)
  target_compile_definitions(test_sim PRIVATE BALLAST_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
                                              BALLAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                              BALLAST_CLI="$<TARGET_FILE:ballast>"
                                              BALLAST_TEST_SKIP_CODE=${BALLAST_TEST_SKIP_CODE})
  add_dependencies(test_sim ballast)  # the in-memory path is compared with the command line's files
  ballast_target_defaults(test_sim)
  # Passive OpenMP waiting: with two tests sharing the cores, spinning threads slow each other tenfold.
  catch_discover_tests(test_sim PROPERTIES LABELS unit ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE"
                                           SKIP_RETURN_CODE ${BALLAST_TEST_SKIP_CODE}
                                           FAIL_REGULAR_EXPRESSION "No test cases matched")
endif()

# libFuzzer targets, one per reader (scripts/fuzz.sh configures a clang build with BALLAST_FUZZ=ON).
if(BALLAST_FUZZ)
  add_subdirectory(fuzz)
endif()
