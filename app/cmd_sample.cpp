// geomatch sample: area-weighted surface points with normals from any mesh or named object.
#include <iostream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/geometry/surface_sampler.h"

namespace geomatch::app {

void AddSampleCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sample", "Sample a point cloud with normals on a mesh surface");
  static std::string mesh;
  static std::string out;
  static int count = 2048;
  static uint64_t seed = 0;
  cmd->add_option("mesh", mesh, "mesh file (STL, OBJ, DAE, PLY) or object name")->required();
  cmd->add_option("-n,--count", count, "number of points (paper: 2048 object, 1000 hand)")
      ->check(CLI::Range(1, 10'000'000));
  cmd->add_option("-o,--out", out, "output cloud (.ply or .xyz)")->required();
  cmd->add_option("--seed", seed, "random seed (same seed, same points)");
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] {
    const std::filesystem::path file = ResolveObject(mesh, ResolveDataRoot(*data));
    const TriMesh tri = LoadMesh(file);
    const SurfaceSample sample = SampleSurface(tri, count, seed);
    WritePointCloud(out, sample.cloud);
    std::cout << "sampled " << count << " points on " << file.string() << " (" << tri.NumFaces()
              << " triangles, area " << SurfaceArea(tri) << " m^2) -> " << out << "\n";
  });
}

}  // namespace geomatch::app
