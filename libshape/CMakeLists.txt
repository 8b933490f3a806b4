# libshape: convex polyhedra, their formats, and shape analysis. Knows nothing of sim/.
file(GLOB_RECURSE LIBSHAPE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shape STATIC ${LIBSHAPE_SOURCES})
add_library(ballast::shape ALIAS shape)
target_include_directories(shape PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(shape PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE CGAL::CGAL assimp::assimp Voro::voro)
target_compile_definitions(shape PUBLIC BALLAST_VERSION="${PROJECT_VERSION}")
ballast_target_defaults(shape)
