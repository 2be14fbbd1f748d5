// geomatch make-object: writes the project's generated objects (box, cylinder, sphere, torus).
#include <cmath>
#include <iostream>
#include <map>

#include "app/commands.h"
#include "core/common/error.h"
#include "core/common/sanity.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/primitives.h"

namespace geomatch::app {

void AddMakeObjectCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("make-object", "Write a generated object mesh (metres)");
  static std::string shape;
  static std::vector<double> dims;
  static std::string out;
  cmd->add_option("shape", shape, "box (x y z) | cylinder (radius length) | sphere (radius) | "
                                  "torus (major minor)")
      ->required()
      ->check(CLI::IsMember({"box", "cylinder", "sphere", "torus"}));
  cmd->add_option("--dims", dims, "dimensions in metres")->required();
  cmd->add_option("-o,--out", out, "output mesh (.obj or .stl)")->required();
  cmd->callback([] {
    const std::map<std::string, size_t> arity = {{"box", 3}, {"cylinder", 2}, {"sphere", 1}, {"torus", 2}};
    if (dims.size() != arity.at(shape)) {
      throw Error(shape + " needs " + std::to_string(arity.at(shape)) + " dimensions, got " +
                  std::to_string(dims.size()));
    }
    for (double d : dims) {
      if (!(d > 0) || !SaneCoordinate(d)) {
        throw Error("dimensions must be positive metres, at most " + std::to_string(int(kMaxCoordinate)) + " (got " +
                    std::to_string(d) + ")");
      }
    }
    TriMesh mesh;
    if (shape == "box") mesh = MakeBox({dims[0], dims[1], dims[2]});
    if (shape == "cylinder") mesh = MakeCylinder(dims[0], dims[1], 48);
    if (shape == "sphere") mesh = MakeSphere(dims[0], 24, 48);
    if (shape == "torus") mesh = MakeTorus(dims[0], dims[1], 48, 24);
    const std::filesystem::path path(out);
    if (path.extension() == ".stl") {
      WriteBinaryStl(path, mesh);
    } else if (path.extension() == ".obj") {
      WriteObj(path, mesh);
    } else {
      ThrowFileError(path, "output must end in .obj or .stl");
    }
    std::cout << "wrote " << shape << " (" << mesh.NumFaces() << " triangles) -> " << out << "\n";
  });
}

}  // namespace geomatch::app
