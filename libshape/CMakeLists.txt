# libshape: convex polyhedra, their formats, and shape analysis. Knows nothing of sim/.
file(GLOB_RECURSE LIBSHAPE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shape STATIC ${LIBSHAPE_SOURCES})
add_library(ballast::shape ALIAS shape)
target_include_directories(shape PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(shape PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE CGAL::CGAL assimp::assimp Voro::voro)
target_compile_definitions(shape PUBLIC BALLAST_VERSION="${PROJECT_VERSION}")
ballast_target_defaults(shape)

# Point clouds (scan conversion): PCL is confined to src/scan/read_point_cloud.cpp.
# Debian's PCL pulls in VTK, whose exported VTK::mpi target names MPI::MPI_C; this C++-only project
# never links it, so an empty stand-in satisfies the generate step (else: "target was not found").
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters features search kdtree segmentation)
target_include_directories(shape SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(shape PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(shape PRIVATE ${PCL_LIBRARIES})
