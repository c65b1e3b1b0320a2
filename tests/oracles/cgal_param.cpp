// Oracle: CGAL 5.5 Surface_mesh_parameterization, fixed circular border.
//
//   cgal_param MESH.off tutte|mean-value|cotan uniform|chord
//
// cotan is CGAL's Discrete_conformal_map_parameterizer_3 (weights cot α + cot β, fixed
// border): the discrete harmonic map that shapespace's cotangent weights solve for.
//
// The border walk starts at the border half-edge leaving the boundary vertex of smallest
// index (shapespace's convention). Prints "seconds T" (the parameterize() call alone,
// steady clock), then one line per vertex in input order:
//   x y U V
// where (U, V) is CGAL's raw uv (circle of centre (0.5, 0.5), radius 0.5) and
// (x, y) = (2U - 1, 2V - 1) its image on the unit circle. %.17g, so doubles round-trip.
// Exit 2 on bad input, 1 if CGAL reports an error.
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/Barycentric_mapping_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Circular_border_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_conformal_map_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

typedef CGAL::Simple_cartesian<double> K;
typedef K::Point_2 Point_2;
typedef K::Point_3 Point_3;
typedef CGAL::Surface_mesh<Point_3> SM;
typedef boost::graph_traits<SM>::vertex_descriptor vertex_descriptor;
typedef boost::graph_traits<SM>::halfedge_descriptor halfedge_descriptor;
namespace SMP = CGAL::Surface_mesh_parameterization;

template <class Parameterizer>
static int run(SM& sm, halfedge_descriptor bhd) {
  auto uvmap = sm.add_property_map<vertex_descriptor, Point_2>("v:uv").first;
  Parameterizer p;
  auto t0 = std::chrono::steady_clock::now();
  SMP::Error_code err = SMP::parameterize(sm, p, bhd, uvmap);
  auto t1 = std::chrono::steady_clock::now();
  if (err != SMP::OK) {
    std::cerr << "cgal_param: " << SMP::get_error_message(err) << "\n";
    return 1;
  }
  std::printf("seconds %.6f\n", std::chrono::duration<double>(t1 - t0).count());
  for (vertex_descriptor v : sm.vertices()) {
    const Point_2& q = get(uvmap, v);
    std::printf("%.17g %.17g %.17g %.17g\n", 2 * q.x() - 1, 2 * q.y() - 1, q.x(), q.y());
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: cgal_param MESH.off tutte|mean-value|cotan uniform|chord\n";
    return 2;
  }
  SM sm;
  std::ifstream in(argv[1]);
  if (!in || !(in >> sm) || sm.is_empty()) {
    std::cerr << "cgal_param: cannot read " << argv[1] << "\n";
    return 2;
  }
  // The border half-edge leaving the boundary vertex of smallest index.
  halfedge_descriptor bhd;
  bool found = false;
  for (vertex_descriptor v : sm.vertices()) {
    for (halfedge_descriptor h : CGAL::halfedges_around_source(v, sm)) {
      if (CGAL::is_border(h, sm)) {
        bhd = h;
        found = true;
        break;
      }
    }
    if (found) break;
  }
  if (!found) {
    std::cerr << "cgal_param: the mesh has no border\n";
    return 2;
  }
  std::string method = argv[2], spacing = argv[3];
  typedef SMP::Circular_border_uniform_parameterizer_3<SM> UniformBorder;
  typedef SMP::Circular_border_arc_length_parameterizer_3<SM> ChordBorder;
  if (method == "tutte" && spacing == "uniform")
    return run<SMP::Barycentric_mapping_parameterizer_3<SM, UniformBorder> >(sm, bhd);
  if (method == "tutte" && spacing == "chord")
    return run<SMP::Barycentric_mapping_parameterizer_3<SM, ChordBorder> >(sm, bhd);
  if (method == "mean-value" && spacing == "uniform")
    return run<SMP::Mean_value_coordinates_parameterizer_3<SM, UniformBorder> >(sm, bhd);
  if (method == "mean-value" && spacing == "chord")
    return run<SMP::Mean_value_coordinates_parameterizer_3<SM, ChordBorder> >(sm, bhd);
  if (method == "cotan" && spacing == "uniform")
    return run<SMP::Discrete_conformal_map_parameterizer_3<SM, UniformBorder> >(sm, bhd);
  if (method == "cotan" && spacing == "chord")
    return run<SMP::Discrete_conformal_map_parameterizer_3<SM, ChordBorder> >(sm, bhd);
  std::cerr << "cgal_param: unknown method/spacing " << method << " " << spacing << "\n";
  return 2;
}
