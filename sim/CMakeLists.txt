# sim: the DEM engine and its scenarios (Hummel, crush test). Built on libshape's ConvexPolyhedron.
file(GLOB_RECURSE SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(SIM_SOURCES)
  add_library(sim STATIC ${SIM_SOURCES})
  add_library(ballast::sim ALIAS sim)
  target_include_directories(sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(sim PUBLIC ballast::shape OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
  ballast_target_defaults(sim)
endif()
