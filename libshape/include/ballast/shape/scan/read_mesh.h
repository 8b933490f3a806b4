// Reading a scan file: meshes through assimp (STL ascii, OBJ, PLY ascii/binary with extra
// properties and elements, OFF, and whatever else assimp knows), point clouds through PCL (PCD, PLY
// without faces; see read_point_cloud.h) and XYZ text here. Known defects are repaired before assimp
// sees the bytes, each with a warning: a binary STL whose header lies about its triangle count (the
// size decides), PLY headers with CR-only or CRLF line ends. Triangles with NaN or infinite
// coordinates are dropped with a warning. Polygons are fan-triangulated. Binary STL is parsed here
// directly and welded on the fly (assimp needs over a second per million triangles for it; `welded`
// says so); other formats are not welded yet (see repair_mesh.h). Every error is an io::IoError that names the file and what was expected.
#pragma once
#include <string>
#include <vector>

#include "ballast/shape/io/io_error.h"
#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

struct ReadResult {
  TriangleMesh mesh;               // file units; no triangles for a point cloud
  std::string format;              // "stl", "ply", "obj", "off", "pcd", "xyz", ...
  std::vector<std::string> warnings;
  bool welded = false;             // vertices already merged by position (binary STL, read directly)
};

ReadResult read_scan_file(const std::string& path);

// Whether `path` names a point-cloud format by extension (.pcd, .xyz, .pts, .txt, .asc).
bool is_point_cloud_extension(const std::string& path);

}  // namespace ballast::scan
