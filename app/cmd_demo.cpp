// geomatch demo: the main job. For now it loads the built-in hand and object, builds their
// point clouds and graphs, and reports what it loaded; later stages (synthesis, training,
// prediction, IK, shake test) extend it.
#include <iostream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/geometry/knn_graph.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {

void AddDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Main job on the built-in hand and object (headless)");
  static std::string hand_name = "gripper2";
  static std::string object_name = "box";
  cmd->add_option("--hand", hand_name, "hand name or URDF")->capture_default_str();
  cmd->add_option("--object", object_name, "object name or mesh")->capture_default_str();
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] {
    const DataRoot root = ResolveDataRoot(*data);
    const HandModel hand = LoadHand(hand_name, root);
    std::cout << "[1/3] hand   " << hand.name() << ": " << hand.links().size() << " links, "
              << hand.NumDof() << " DOF  (" << hand.urdf_path().string() << ")\n";
    const std::filesystem::path object_file = ResolveObject(object_name, root);
    const TriMesh object = LoadMesh(object_file);
    const Eigen::AlignedBox3d box = Bounds(object);
    std::cout << "[2/3] object " << object_name << ": " << object.NumFaces() << " triangles, "
              << "size " << box.sizes().transpose() << " m, volume " << SignedVolume(object)
              << " m^3  (" << object_file.string() << ")\n";
    const SurfaceSample object_cloud = SampleSurface(object, 2048, 0);
    const SparseGraph object_graph = BuildKnnGraph(object_cloud.cloud.points);
    const HandCloud hand_cloud = SampleHandCloud(hand, RestPose(hand), kHandCloudSize, 0);
    const SparseGraph hand_graph =
        BuildKnnGraph(HandCloudInWorld(hand_cloud, LinkTransforms(hand, RestPose(hand))).points);
    std::cout << "[3/3] graphs object " << object_cloud.cloud.Size() << " vertices / "
              << object_graph.nonZeros() << " edges, hand " << hand_cloud.Size() << " vertices / "
              << hand_graph.nonZeros() << " edges\n"
              << "demo: loaded and prepared " << hand.name() << " and " << object_name << "\n";
  });
}

}  // namespace geomatch::app
