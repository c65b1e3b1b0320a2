// om_stats MESH: topology statistics of a mesh as read and traversed by OpenMesh.
//
// Prints one JSON line with the same keys as `shapespace info --json`:
//   vertices, edges, faces, boundary_loops, components, genus, closed, manifold
// Every number comes from OpenMesh's own reader and half-edge traversal (boundary loops
// by next-half-edge walks, components by vertex-vertex circulation), so it is an
// independent check of shapespace's reader and topology queries.
//
// Pitfalls handled (see ../shared/ORACLE-NOTES.md):
// - OpenMesh's OFF reader silently loads an empty mesh when `#` comment lines follow
//   the header. OFF input is therefore copied to a temporary file with comments and
//   blank lines removed, and the loaded counts are checked against the header.
// - OpenMesh repairs non-manifold input by duplicating vertices instead of rejecting
//   it. The number of vertices the file declares is counted here independently; if
//   OpenMesh ends up with more, the input was not manifold and "manifold" is false.
// - Default traits store float points; double-precision traits (Vec3d) are used so
//   coordinates are read as the file states them.
//
// Exit codes: 0 on success, 2 when the file cannot be read.

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

struct DoubleTraits : public OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
typedef OpenMesh::TriMesh_ArrayKernelT<DoubleTraits> Mesh;

static std::string lower_extension(const std::string& path) {
    std::string::size_type dot = path.find_last_of('.');
    if (dot == std::string::npos) return "";
    std::string ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

static bool read_text(const std::string& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return true;
}

// OFF text without comments, blank lines or carriage returns.
static std::string strip_off_comments(const std::string& text) {
    std::string out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        std::string::size_type hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        line.erase(std::remove(line.begin(), line.end(), '\r'), line.end());
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        out += line;
        out += '\n';
    }
    return out;
}

// Vertex and face counts from an OFF header (comments already stripped); -1 if absent.
static void off_header_counts(const std::string& stripped, long& nv, long& nf) {
    nv = nf = -1;
    std::istringstream in(stripped);
    std::string magic;
    if (!(in >> magic)) return;
    if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0) {
        // Counts directly after a magic glued to them are not used by our files.
        return;
    }
    in >> nv >> nf;
    if (!in) nv = nf = -1;
}

// Number of `v` lines of an OBJ file.
static long obj_vertex_count(const std::string& text) {
    long n = 0;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        std::string::size_type i = line.find_first_not_of(" \t");
        if (i == std::string::npos) continue;
        if (line[i] == 'v' && i + 1 < line.size() && (line[i + 1] == ' ' || line[i + 1] == '\t')) ++n;
    }
    return n;
}

// `element vertex N` of a PLY header (ascii or binary body).
static long ply_vertex_count(const std::string& text) {
    std::string::size_type end = text.find("end_header");
    std::istringstream in(text.substr(0, end));
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string a, b;
        long n;
        if ((ls >> a >> b >> n) && a == "element" && b == "vertex") return n;
    }
    return -1;
}

static int fail(const std::string& path, const std::string& why) {
    std::cerr << "om_stats: " << path << ": " << why << std::endl;
    return 2;
}

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: om_stats MESH" << std::endl;
        return 2;
    }
    const std::string path = argv[1];
    const std::string ext = lower_extension(path);
    std::string text;
    if (!read_text(path, text)) return fail(path, "cannot open");

    long declared_vertices = -1;
    long declared_faces = -1;
    std::string read_path = path;
    std::string temp_path;
    if (ext == "off") {
        std::string stripped = strip_off_comments(text);
        off_header_counts(stripped, declared_vertices, declared_faces);
        char templ[] = "/tmp/om_stats_XXXXXX.off";
        int fd = mkstemps(templ, 4);
        if (fd < 0) return fail(path, "cannot create a temporary file");
        FILE* f = fdopen(fd, "wb");
        if (!f || std::fwrite(stripped.data(), 1, stripped.size(), f) != stripped.size()) {
            return fail(path, "cannot write a temporary file");
        }
        std::fclose(f);
        temp_path = templ;
        read_path = temp_path;
    } else if (ext == "obj") {
        declared_vertices = obj_vertex_count(text);
    } else if (ext == "ply") {
        declared_vertices = ply_vertex_count(text);
    } else {
        return fail(path, "unknown extension");
    }

    Mesh mesh;
    OpenMesh::IO::Options opt;
    bool ok = OpenMesh::IO::read_mesh(mesh, read_path, opt);
    if (!temp_path.empty()) std::remove(temp_path.c_str());
    if (!ok) return fail(path, "OpenMesh could not read it");

    const long nv = static_cast<long>(mesh.n_vertices());
    const long ne = static_cast<long>(mesh.n_edges());
    const long nf = static_cast<long>(mesh.n_faces());
    if (declared_vertices >= 0 && nv < declared_vertices) {
        return fail(path, "OpenMesh loaded " + std::to_string(nv) + " vertices, the file declares " +
                              std::to_string(declared_vertices));
    }
    if (declared_faces > 0 && nf == 0) return fail(path, "OpenMesh loaded no faces");

    // Boundary loops: walk next() from every unvisited boundary half-edge.
    std::vector<char> seen_h(mesh.n_halfedges(), 0);
    long boundary_loops = 0;
    for (auto h : mesh.halfedges()) {
        if (!mesh.is_boundary(h) || seen_h[h.idx()]) continue;
        ++boundary_loops;
        auto g = h;
        do {
            seen_h[g.idx()] = 1;
            g = mesh.next_halfedge_handle(g);
        } while (g != h && !seen_h[g.idx()]);
    }

    // Components over vertices (vertex-vertex circulation); per component V, E, F and
    // boundary loops give its Euler characteristic and genus.
    std::vector<int> comp(mesh.n_vertices(), -1);
    int components = 0;
    for (auto v : mesh.vertices()) {
        if (comp[v.idx()] >= 0) continue;
        std::vector<Mesh::VertexHandle> stack{v};
        comp[v.idx()] = components;
        while (!stack.empty()) {
            auto u = stack.back();
            stack.pop_back();
            for (auto w : mesh.vv_range(u)) {
                if (comp[w.idx()] < 0) {
                    comp[w.idx()] = components;
                    stack.push_back(w);
                }
            }
        }
        ++components;
    }
    std::vector<long> cv(components, 0), ce(components, 0), cf(components, 0), cb(components, 0);
    for (auto v : mesh.vertices()) ++cv[comp[v.idx()]];
    for (auto e : mesh.edges()) ++ce[comp[mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx()]];
    for (auto f : mesh.faces()) ++cf[comp[mesh.from_vertex_handle(mesh.halfedge_handle(f)).idx()]];
    std::fill(seen_h.begin(), seen_h.end(), 0);
    for (auto h : mesh.halfedges()) {
        if (!mesh.is_boundary(h) || seen_h[h.idx()]) continue;
        ++cb[comp[mesh.from_vertex_handle(h).idx()]];
        auto g = h;
        do {
            seen_h[g.idx()] = 1;
            g = mesh.next_halfedge_handle(g);
        } while (g != h && !seen_h[g.idx()]);
    }
    long genus = 0;
    for (int c = 0; c < components; ++c) {
        const long chi = cv[c] - ce[c] + cf[c];
        genus += (2 - cb[c] - chi) / 2;
    }

    bool manifold = declared_vertices < 0 || nv == declared_vertices;
    for (auto v : mesh.vertices()) manifold = manifold && mesh.is_manifold(v);
    const bool closed = boundary_loops == 0;  // vacuously true without faces, as shapespace

    std::cout << "{\"vertices\":" << nv << ",\"edges\":" << ne << ",\"faces\":" << nf
              << ",\"boundary_loops\":" << boundary_loops << ",\"components\":" << components
              << ",\"genus\":" << genus << ",\"closed\":" << (closed ? "true" : "false")
              << ",\"manifold\":" << (manifold ? "true" : "false") << "}" << std::endl;
    return 0;
}
