// CGAL reference overlay of two triangulations given as OFF files, in the plane or on the
// sphere, for shapespace's differential tests and benchmarks.
//
//   cgal_overlay --domain plane|sphere A.off B.off [--vertices OUT.txt]
//   cgal_overlay --domain plane|sphere --list PAIRS.txt
//
// Each edge of A goes into one arrangement, each edge of B into another (general aggregated
// insertion, so the oracle does not trust its input to be an embedding), and CGAL::overlay
// with the default overlay traits merges them into a third.
//   plane:  Arrangement_2 with Arr_segment_traits_2 over the exact-construction kernel;
//           face count includes the unbounded face.
//   sphere: Arrangement_on_surface_2 with Arr_geodesic_arc_on_sphere_traits_2 over the same
//           exact kernel (with inexact constructions near-degenerate crossings come out
//           wrong). CGAL splits every arc at its identification meridian and at the poles,
//           adding a degree-2 vertex and an edge each; those are dropped from the counts
//           (V - splits, E - splits), so V - E + F = 2 for a true overlay.
// Output: one JSON line per pair with vertices, edges, faces, splits, build_seconds (both
// input arrangements), overlay_seconds, peak_rss_mb (process maximum so far).
// --vertices writes one line "x y z" per overlay vertex (splits excluded) with 17
// significant digits: plane z = 0; sphere the normalised direction.
// In --list mode each line of PAIRS.txt is "A.off B.off [VERTICES_OUT]" and one JSON line
// (with "pair": its 0-based index) is printed per line, flushed as it completes.
#include <CGAL/Arr_geodesic_arc_on_sphere_traits_2.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arr_spherical_topology_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Arrangement_on_surface_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Arr_overlay_2.h>
#include <CGAL/Arr_default_overlay_traits.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

typedef CGAL::Exact_predicates_exact_constructions_kernel Kernel;

typedef CGAL::Arr_segment_traits_2<Kernel> PlaneTraits;
typedef CGAL::Arrangement_2<PlaneTraits> PlaneArr;

typedef CGAL::Arr_geodesic_arc_on_sphere_traits_2<Kernel> SphereTraits;
typedef CGAL::Arr_spherical_topology_traits_2<SphereTraits> SphereTopology;
typedef CGAL::Arrangement_on_surface_2<SphereTraits, SphereTopology> SphereArr;

struct OffMesh {
  std::vector<double> xyz;                 // 3 per vertex
  std::vector<std::pair<int, int>> edges;  // unique, i < j
};

// Reads whitespace tokens, skipping '#' comments to the end of the line.
static bool next_token(std::istream& in, std::string& tok) {
  while (in >> tok) {
    if (tok[0] == '#') {
      std::string rest;
      std::getline(in, rest);
      continue;
    }
    return true;
  }
  return false;
}

static OffMesh read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string tok;
  if (!next_token(in, tok)) throw std::runtime_error(path + ": empty file");
  std::vector<std::string> counts;
  if (tok == "OFF") {
    // counts follow
  } else if (tok.rfind("OFF", 0) == 0) {
    throw std::runtime_error(path + ": unsupported OFF variant " + tok);
  } else {
    counts.push_back(tok);  // header-less OFF: counts come first
  }
  while (counts.size() < 3) {
    if (!next_token(in, tok)) throw std::runtime_error(path + ": truncated header");
    counts.push_back(tok);
  }
  long nv = std::stol(counts[0]), nf = std::stol(counts[1]);
  if (nv < 0 || nf < 0) throw std::runtime_error(path + ": negative counts");
  OffMesh m;
  m.xyz.resize(3 * nv);
  for (long i = 0; i < 3 * nv; ++i) {
    if (!next_token(in, tok)) throw std::runtime_error(path + ": truncated vertices");
    m.xyz[i] = std::stod(tok);  // strtod: correctly rounded, so shortest decimals round-trip
  }
  for (long f = 0; f < nf; ++f) {
    if (!next_token(in, tok)) throw std::runtime_error(path + ": truncated faces");
    long k = std::stol(tok);
    if (k < 3) throw std::runtime_error(path + ": face with fewer than 3 corners");
    std::vector<int> c(k);
    for (long j = 0; j < k; ++j) {
      if (!next_token(in, tok)) throw std::runtime_error(path + ": truncated face");
      long v = std::stol(tok);
      if (v < 0 || v >= nv) throw std::runtime_error(path + ": vertex index out of range");
      c[j] = static_cast<int>(v);
    }
    for (long j = 0; j < k; ++j) {
      int a = c[j], b = c[(j + 1) % k];
      m.edges.emplace_back(std::min(a, b), std::max(a, b));
    }
    // Colour or other trailing values on the face line are not used by our files.
  }
  std::sort(m.edges.begin(), m.edges.end());
  m.edges.erase(std::unique(m.edges.begin(), m.edges.end()), m.edges.end());
  return m;
}

struct Result {
  long vertices = 0, edges = 0, faces = 0, splits = 0;
  double build_seconds = 0, overlay_seconds = 0;
  std::vector<double> positions;  // 3 per reported vertex
};

static double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Correctly rounded enough (within an ulp) double of an exact number.
template <class FT>
static double dbl(const FT& x) {
  return CGAL::to_double(CGAL::exact(x));
}

static void build_plane(const OffMesh& m, PlaneArr& arr) {
  std::vector<PlaneTraits::Curve_2> segs;
  segs.reserve(m.edges.size());
  for (auto& e : m.edges) {
    Kernel::Point_2 p(m.xyz[3 * e.first], m.xyz[3 * e.first + 1]);
    Kernel::Point_2 q(m.xyz[3 * e.second], m.xyz[3 * e.second + 1]);
    segs.emplace_back(p, q);
  }
  CGAL::insert(arr, segs.begin(), segs.end());
}

static Result run_plane(const OffMesh& a, const OffMesh& b, bool want_positions) {
  Result r;
  auto t0 = std::chrono::steady_clock::now();
  PlaneArr arr_a, arr_b, out;
  build_plane(a, arr_a);
  build_plane(b, arr_b);
  r.build_seconds = since(t0);
  auto t1 = std::chrono::steady_clock::now();
  CGAL::overlay(arr_a, arr_b, out);
  r.overlay_seconds = since(t1);
  r.vertices = static_cast<long>(out.number_of_vertices());
  r.edges = static_cast<long>(out.number_of_edges());
  r.faces = static_cast<long>(out.number_of_faces());
  if (want_positions) {
    for (auto v = out.vertices_begin(); v != out.vertices_end(); ++v) {
      r.positions.push_back(dbl(v->point().x()));
      r.positions.push_back(dbl(v->point().y()));
      r.positions.push_back(0.0);
    }
  }
  return r;
}

static void build_sphere(const OffMesh& m, const SphereTraits& traits, SphereArr& arr) {
  auto point = traits.construct_point_2_object();
  auto curve = traits.construct_curve_2_object();
  auto make_xm = traits.make_x_monotone_2_object();
  std::vector<SphereTraits::Point_2> pts;
  pts.reserve(m.xyz.size() / 3);
  for (size_t i = 0; i + 2 < m.xyz.size(); i += 3) pts.push_back(point(m.xyz[i], m.xyz[i + 1], m.xyz[i + 2]));
  std::vector<SphereTraits::X_monotone_curve_2> xcvs;
  xcvs.reserve(m.edges.size() + m.edges.size() / 8);
  typedef boost::variant<SphereTraits::Point_2, SphereTraits::X_monotone_curve_2> Obj;
  std::vector<Obj> objs;
  for (auto& e : m.edges) {
    objs.clear();
    make_xm(curve(pts[e.first], pts[e.second]), std::back_inserter(objs));
    for (auto& o : objs) {
      if (auto* x = boost::get<SphereTraits::X_monotone_curve_2>(&o)) xcvs.push_back(*x);
    }
  }
  CGAL::insert(arr, xcvs.begin(), xcvs.end());
}

static Result run_sphere(const OffMesh& a, const OffMesh& b, bool want_positions) {
  Result r;
  SphereTraits traits;
  auto t0 = std::chrono::steady_clock::now();
  SphereArr arr_a(&traits), arr_b(&traits), out(&traits);
  build_sphere(a, traits, arr_a);
  build_sphere(b, traits, arr_b);
  r.build_seconds = since(t0);
  auto t1 = std::chrono::steady_clock::now();
  CGAL::overlay(arr_a, arr_b, out);
  r.overlay_seconds = since(t1);
  for (auto v = out.vertices_begin(); v != out.vertices_end(); ++v) {
    // Every true overlay vertex of two closed triangulations has degree >= 3; CGAL's
    // meridian/pole split points are the degree-2 ones.
    if (v->degree() == 2) {
      ++r.splits;
      continue;
    }
    if (want_positions) {
      const auto& p = v->point();
      double x = dbl(p.dx()), y = dbl(p.dy()), z = dbl(p.dz());
      double n = std::sqrt(x * x + y * y + z * z);
      r.positions.push_back(x / n);
      r.positions.push_back(y / n);
      r.positions.push_back(z / n);
    }
  }
  r.vertices = static_cast<long>(out.number_of_vertices()) - r.splits;
  r.edges = static_cast<long>(out.number_of_edges()) - r.splits;
  r.faces = static_cast<long>(out.number_of_faces());
  return r;
}

static double peak_rss_mb() {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

static std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      o += ' ';
      continue;
    }
    o += c;
  }
  return o;
}

// Runs one pair; returns the JSON line (without newline). Throws on unreadable input.
static std::string run_pair(bool sphere, const std::string& fa, const std::string& fb, const std::string& verts,
                            long index) {
  OffMesh a = read_off(fa), b = read_off(fb);
  Result r = sphere ? run_sphere(a, b, !verts.empty()) : run_plane(a, b, !verts.empty());
  if (!verts.empty()) {
    FILE* f = std::fopen(verts.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + verts);
    for (size_t i = 0; i + 2 < r.positions.size(); i += 3)
      std::fprintf(f, "%.17g %.17g %.17g\n", r.positions[i], r.positions[i + 1], r.positions[i + 2]);
    std::fclose(f);
  }
  std::ostringstream o;
  o.precision(6);
  o << "{";
  if (index >= 0) o << "\"pair\":" << index << ",";
  o << "\"vertices\":" << r.vertices << ",\"edges\":" << r.edges << ",\"faces\":" << r.faces
    << ",\"splits\":" << r.splits << ",\"build_seconds\":" << r.build_seconds
    << ",\"overlay_seconds\":" << r.overlay_seconds << ",\"peak_rss_mb\":" << peak_rss_mb() << "}";
  return o.str();
}

static int usage() {
  std::cerr << "usage: cgal_overlay --domain plane|sphere A.off B.off [--vertices OUT]\n"
               "       cgal_overlay --domain plane|sphere --list PAIRS.txt\n";
  return 2;
}

int main(int argc, char** argv) {
  std::string domain, list, verts;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "--domain" && i + 1 < argc) {
      domain = argv[++i];
    } else if (s == "--list" && i + 1 < argc) {
      list = argv[++i];
    } else if (s == "--vertices" && i + 1 < argc) {
      verts = argv[++i];
    } else if (!s.empty() && s[0] == '-') {
      return usage();
    } else {
      files.push_back(s);
    }
  }
  if (domain != "plane" && domain != "sphere") return usage();
  bool sphere = domain == "sphere";
  if (list.empty()) {
    if (files.size() != 2) return usage();
    try {
      std::cout << run_pair(sphere, files[0], files[1], verts, -1) << std::endl;
    } catch (const std::exception& e) {
      std::cerr << "cgal_overlay: " << e.what() << "\n";
      return 2;
    }
    return 0;
  }
  std::ifstream in(list);
  if (!in) {
    std::cerr << "cgal_overlay: cannot open " << list << "\n";
    return 2;
  }
  std::string line;
  long index = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string fa, fb, fv;
    if (!(ls >> fa >> fb)) continue;
    ls >> fv;
    try {
      std::cout << run_pair(sphere, fa, fb, fv, index) << std::endl;
    } catch (const std::exception& e) {
      std::cout << "{\"pair\":" << index << ",\"error\":\"" << json_escape(e.what()) << "\"}" << std::endl;
    }
    ++index;
  }
  return 0;
}
