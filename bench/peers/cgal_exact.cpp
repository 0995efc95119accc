// CGAL's exact geodesics (Surface_mesh_shortest_path, the MMP algorithm in CGAL 5.5),
// timed for bench_exact: the same meshes and sources as geobound's window
// propagation, one thread. Not part of geobound; built only where CMake finds CGAL.
//
//   cgal_exact MESH.ply SOURCE DIST.bin
//
// Reads the mesh as a polygon soup, orients it (vertices of non-manifold fans are
// duplicated after the others, so ids below the mesh's vertex count stay the same),
// computes every vertex's distance from SOURCE and writes them to DIST.bin as doubles
// (the mesh's vertex count of them; unreached vertices INFINITY). Prints the seconds
// of the computation (the tree's build and the distance queries) and the peak
// resident megabytes of the process.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sys/resource.h>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel Kernel;
typedef CGAL::Surface_mesh<Kernel::Point_3> Mesh;
typedef CGAL::Surface_mesh_shortest_path_traits<Kernel, Mesh> Traits;
typedef CGAL::Surface_mesh_shortest_path<Traits> Shortest_paths;

int main(int argc, char **argv)
{
    if (argc != 4) {
        std::fprintf(stderr, "usage: cgal_exact MESH.ply SOURCE DIST.bin\n");
        return 2;
    }
    std::vector<Kernel::Point_3> points;
    std::vector<std::vector<std::size_t>> faces;
    if (!CGAL::IO::read_polygon_soup(argv[1], points, faces)) {
        std::fprintf(stderr, "cgal_exact: %s: cannot read it\n", argv[1]);
        return 1;
    }
    const std::size_t n = points.size();
    const std::size_t source = std::strtoul(argv[2], nullptr, 10);
    namespace PMP = CGAL::Polygon_mesh_processing;
    PMP::orient_polygon_soup(points, faces);
    Mesh mesh;
    PMP::polygon_soup_to_polygon_mesh(points, faces, mesh);
    if (source >= n || mesh.number_of_vertices() < n) {
        std::fprintf(stderr, "cgal_exact: %s: source %zu of %zu vertices, %zu in the mesh\n",
                     argv[1], source, n, (std::size_t)mesh.number_of_vertices());
        return 1;
    }
    auto t0 = std::chrono::steady_clock::now();
    Shortest_paths paths(mesh);
    paths.add_source_point(Mesh::Vertex_index((Mesh::size_type)source));
    paths.build_sequence_tree();
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    for (std::size_t v = 0; v < n; v++) {
        Mesh::Vertex_index vi((Mesh::size_type)v);
        if (mesh.is_isolated(vi))
            continue;
        double d = paths.shortest_distance_to_source_points(vi).first;
        if (d >= 0)
            dist[v] = d;
    }
    double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::FILE *out = std::fopen(argv[3], "wb");
    if (!out || std::fwrite(dist.data(), sizeof(double), n, out) != n || std::fclose(out)) {
        std::fprintf(stderr, "cgal_exact: %s: cannot write it\n", argv[3]);
        return 1;
    }
    struct rusage usage;
    getrusage(RUSAGE_SELF, &usage);
    std::printf("%.6f %.1f\n", seconds, (double)usage.ru_maxrss / 1024.0);
    return 0;
}
