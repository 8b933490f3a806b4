// Welding and repair of a scanned triangle soup: weld vertices at identical positions (assimp's STL
// importer keeps three vertices per triangle), drop degenerate and duplicate triangles and unused
// vertices, orient every connected piece consistently and outward, and report the defects that remain
// (holes = boundary loops, non-manifold edges = edges of more than two triangles).
#pragma once
#include <string>
#include <vector>

#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

struct MeshReport {
  int input_triangles = 0;
  int triangles = 0;            // after repair
  int vertices = 0;             // after welding
  int degenerate_removed = 0;   // repeated vertex or zero area
  int duplicates_removed = 0;   // same three vertices as an earlier triangle (either orientation)
  int flipped = 0;              // triangles turned to agree with their neighbours / face outward
  int boundary_edges = 0;
  int holes = 0;                // loops of boundary edges
  int nonmanifold_edges = 0;    // edges shared by three or more triangles
  int components = 0;           // edge-connected pieces
  bool closed = false;          // no boundary and no non-manifold edges
  double signed_volume = 0.0;   // enclosed volume after orientation (file units cubed); meaningful if closed
};

// Merges vertices with bit-identical coordinates; triangles are re-indexed. Returns the number merged.
int weld_by_position(TriangleMesh& mesh);

// Everything above after welding. Throws GeometryError if nothing usable remains.
MeshReport repair_and_orient(TriangleMesh& mesh);

}  // namespace ballast::scan
