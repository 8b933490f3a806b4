// Reading a scan file. Meshes: STL (binary parsed and welded on the fly, ascii through io::parse_ascii_stl),
// OBJ and OFF through the shape readers' mesh functions (io::read_obj_mesh, io::read_off_mesh: the same
// files are refused as by `ballast info`), PLY ascii/binary with extra properties and elements parsed
// here; assimp only for the other formats it knows (.3ds .dae .gltf .glb .fbx). Point clouds: PCD
// by our own reader (read_pcd.h), PLY without faces, XYZ text here. Every count a file
// announces is checked against its bytes before anything is allocated, and coordinates must lie within
// +-io::kMaxCoordinate (docs/formats.md). Known defects are repaired, each with a warning: a binary STL
// whose header lies about its triangle count (the size decides), PLY headers with CR-only or CRLF line
// ends. Triangles with NaN or infinite coordinates are dropped with a warning. Polygons are
// fan-triangulated. Only binary STL comes welded (`welded`); see repair_mesh.h. Every error is an
// io::IoError that names the file and what was expected.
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
