#include "ballast/shape/scan/scan_html.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>

#include "ballast/shape/io/atomic_file.h"

#ifndef BALLAST_THREE_JS
#define BALLAST_THREE_JS "/usr/share/javascript/three/three.min.js"
#endif

namespace ballast::scan {

TriangleMesh simplify_for_display(const TriangleMesh& mesh, int max_triangles) {
  if (static_cast<int>(mesh.triangles.size()) <= max_triangles || mesh.is_point_cloud()) return mesh;
  const Aabb box = mesh.bounds();
  double area = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) area += 0.5 * mesh.triangle_normal_area2(static_cast<int>(t)).norm();
  // A cell of side h holds about h^2 / (area per triangle) triangles; aim at max_triangles in all.
  const double h = std::sqrt(2.0 * area / max_triangles);
  std::unordered_map<long long, int> cluster;
  std::vector<Vec3> sum;
  std::vector<int> count, remap(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3 q = (mesh.vertices[v] - box.lo) / h;
    const long long key = (static_cast<long long>(q.x()) * 100003LL + static_cast<long long>(q.y())) * 100019LL + static_cast<long long>(q.z());
    auto [it, inserted] = cluster.emplace(key, static_cast<int>(sum.size()));
    if (inserted) {
      sum.push_back(Vec3::Zero());
      count.push_back(0);
    }
    sum[it->second] += mesh.vertices[v];
    ++count[it->second];
    remap[v] = it->second;
  }
  TriangleMesh out;
  for (size_t c = 0; c < sum.size(); ++c) out.vertices.push_back(sum[c] / count[c]);
  for (const Triangle& t : mesh.triangles) {
    const Triangle r{remap[t[0]], remap[t[1]], remap[t[2]]};
    if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) out.triangles.push_back(r);
  }
  return out;
}

namespace {

void put_number(std::string& s, double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g,", x);
  s += buf;
}

std::string html_escape(const std::string& in) {
  std::string out;
  for (char c : in) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

const char* kViewerScript = R"JS(
(function(){
  var renderer = new THREE.WebGLRenderer({antialias:true, preserveDrawingBuffer:true});
  var W = 320, H = 320;
  renderer.setSize(W, H);
  function makeScene(geometry, colours) {
    var scene = new THREE.Scene();
    scene.background = new THREE.Color(0xffffff);
    var material = colours ? new THREE.MeshPhongMaterial({vertexColors: THREE.VertexColors, flatShading:true, side:THREE.DoubleSide})
                           : new THREE.MeshPhongMaterial({color:0x999999, flatShading:true, side:THREE.DoubleSide});
    scene.add(new THREE.Mesh(geometry, material));
    scene.add(new THREE.AmbientLight(0x505050));
    var light = new THREE.DirectionalLight(0xffffff, 0.8); light.position.set(1, 2, 3); scene.add(light);
    return scene;
  }
  function geometryOf(positions, indices, colours) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    if (colours) g.setAttribute('color', new THREE.Float32BufferAttribute(colours, 3));
    if (indices) g.setIndex(indices);
    g.computeVertexNormals();
    return g;
  }
  BALLAST_ROCKS.forEach(function(rock, i) {
    var scan = makeScene(geometryOf(rock.scan_positions, rock.scan_indices, null), false);
    var poly = makeScene(geometryOf(rock.poly_positions, null, rock.poly_colours), true);
    var camera = new THREE.PerspectiveCamera(30, W / H, 0.01 * rock.radius, 100 * rock.radius);
    var yaw = 0.6, pitch = 0.4;
    var canvases = [document.getElementById('scan' + i), document.getElementById('poly' + i)];
    function draw() {
      var d = 4.2 * rock.radius;
      camera.position.set(d * Math.cos(pitch) * Math.sin(yaw), d * Math.sin(pitch), d * Math.cos(pitch) * Math.cos(yaw));
      camera.lookAt(0, 0, 0);
      [scan, poly].forEach(function(scene, k) {
        renderer.render(scene, camera);
        canvases[k].getContext('2d').drawImage(renderer.domElement, 0, 0);
      });
    }
    var dragging = null;
    canvases.forEach(function(c) {
      c.addEventListener('mousedown', function(e) { dragging = [e.clientX, e.clientY]; });
      window.addEventListener('mouseup', function() { dragging = null; });
      c.addEventListener('mousemove', function(e) {
        if (!dragging) return;
        yaw -= (e.clientX - dragging[0]) * 0.01;
        pitch = Math.max(-1.5, Math.min(1.5, pitch + (e.clientY - dragging[1]) * 0.01));
        dragging = [e.clientX, e.clientY];
        draw();
      });
    });
    draw();
  });
})();
)JS";

}  // namespace

void write_scan_html(const std::vector<HtmlRock>& rocks, const std::string& path) {
  std::string three;
  try {
    three = io::read_file(BALLAST_THREE_JS);
  } catch (const io::IoError&) {
    three.clear();
  }
  std::string data = "var BALLAST_ROCKS = [";
  std::string body;
  for (size_t i = 0; i < rocks.size(); ++i) {
    const HtmlRock& r = rocks[i];
    const Vec3 c = r.polyhedron.centroid();
    double radius = 0;
    for (const Vec3& v : r.polyhedron.vertices()) radius = std::max(radius, (v - c).norm());
    // Millimetres about the polyhedron's centroid, four digits: small and precise enough for a picture.
    const TriangleMesh shown = simplify_for_display(r.scan, 20000);
    data += "{radius:" + std::to_string(radius * 1e3) + ",scan_positions:[";
    for (const Vec3& v : shown.vertices)
      for (int k = 0; k < 3; ++k) put_number(data, (v(k) - c(k)) * 1e3);
    data += "],scan_indices:";
    if (shown.is_point_cloud()) {
      data += "null";
    } else {
      data += "[";
      for (const Triangle& t : shown.triangles)
        for (int k : t) data += std::to_string(k) + ",";
      data += "]";
    }
    data += ",poly_positions:[";
    std::string colours = ",poly_colours:[";
    for (int f = 0; f < r.polyhedron.num_faces(); ++f) {
      const auto face = r.polyhedron.face(f);
      // A distinct, reproducible colour per face (golden-angle hues).
      const double hue = std::fmod(f * 0.618033988749895, 1.0);
      const double rgb[3] = {0.55 + 0.4 * std::cos(2 * M_PI * hue), 0.55 + 0.4 * std::cos(2 * M_PI * (hue - 1.0 / 3)),
                             0.55 + 0.4 * std::cos(2 * M_PI * (hue - 2.0 / 3))};
      for (size_t k = 1; k + 1 < face.size(); ++k)
        for (int corner : {face[0], face[k], face[k + 1]}) {
          for (int a = 0; a < 3; ++a) put_number(data, (r.polyhedron.vertices()[corner](a) - c(a)) * 1e3);
          for (double x : rgb) put_number(colours, x);
        }
    }
    data += "]" + colours + "]},\n";
    body += "<section><h2>" + html_escape(r.name) + "</h2><div class=row><figure><canvas id=scan" + std::to_string(i) +
            " width=320 height=320></canvas><figcaption>scan (" +
            std::to_string(r.scan.is_point_cloud() ? r.scan.vertices.size() : r.scan.triangles.size()) +
            (r.scan.is_point_cloud() ? " points" : " triangles") + ")</figcaption></figure><figure><canvas id=poly" +
            std::to_string(i) + " width=320 height=320></canvas><figcaption>polyhedron (" +
            std::to_string(r.polyhedron.num_faces()) + " faces)</figcaption></figure><table>";
    for (const char* key : {"input", "units", "faces", "volume_scan_m3", "volume_poly_m3", "r_eq_m", "rms_rel", "hull_rms_rel", "hausdorff_rel",
                            "convexity", "holes", "nonmanifold_edges", "seconds"}) {
      if (!r.record.contains(key)) continue;
      const auto& v = r.record[key];
      std::string text = v.is_string() ? v.get<std::string>() : v.dump();
      if (v.is_number_float()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
        text = buf;
      }
      body += "<tr><th>" + std::string(key) + "</th><td>" + html_escape(text) + "</td></tr>";
    }
    if (r.record.contains("warnings"))
      for (const auto& w : r.record["warnings"]) body += "<tr><th>warning</th><td>" + html_escape(w.get<std::string>()) + "</td></tr>";
    body += "</table></div></section>\n";
  }
  data += "];\n";
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "<!DOCTYPE html>\n<html><head><meta charset=utf-8><title>ballast convert</title><style>"
           "body{font-family:sans-serif;margin:1em}.row{display:flex;gap:1em;align-items:flex-start}"
           "canvas{border:1px solid #ccc;cursor:grab}table{border-collapse:collapse;font-size:90%}"
           "th{text-align:left;padding-right:1em;font-weight:normal;color:#555}figure{margin:0}</style></head><body>\n"
           "<h1>ballast convert: scans and fitted polyhedra</h1><p>Drag a view to turn the rock. Lengths in the views are "
           "millimetres about the polyhedron's centroid; distances are relative to r_eq.</p>\n";
    if (three.empty())
      out << "<p><b>3D views unavailable:</b> three.js was not found at " << BALLAST_THREE_JS
          << " when this page was written (Debian package libjs-three).</p>\n";
    out << body;
    if (!three.empty()) {
      out << "<script>\n" << three << "\n</script>\n<script>\n" << data << kViewerScript << "</script>\n";
    }
    out << "</body></html>\n";
  });
}

}  // namespace ballast::scan
