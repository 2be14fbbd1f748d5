// What very finely tessellated links cost (issue 47): an authored hand's meshes subdivided
// (every triangle into four, `levels` times) and written with a copy of its URDF to a temporary
// folder, then each stage timed on the original and on the dense copy: loading the hand, its
// surface samples (the 1000-point cloud and the shake test's spheres), the self-collision matrix,
// hand-info's checks, preparing synthesis, synthesis attempts (the shake test included) and the
// shake test alone on both engines. Run:
//   build/bench/bench_dense_hand [hand=quadhand] [levels=6] [attempts=6]
// Prints one line per stage: CPU seconds on the original, on the dense copy, and their ratio (for
// a synthesis attempt and a shake test, the median over the attempts).
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/hand_checks.h"
#include "core/hand/kinematics.h"
#include "core/synth/grasp_synth.h"

namespace geomatch {
namespace {

namespace fs = std::filesystem;

// Each triangle into four at its edge midpoints, a midpoint shared by the two triangles of its
// edge (as a mesh exported from a CAD tool shares its vertices).
TriMesh Subdivide(const TriMesh& mesh) {
  std::vector<Eigen::RowVector3d> vertices;
  for (int v = 0; v < mesh.NumVertices(); ++v) vertices.push_back(mesh.vertices.row(v));
  std::map<std::pair<int, int>, int> midpoint;
  auto mid = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    const auto it = midpoint.find(key);
    if (it != midpoint.end()) return it->second;
    vertices.push_back(0.5 * (mesh.vertices.row(a) + mesh.vertices.row(b)));
    return midpoint[key] = static_cast<int>(vertices.size()) - 1;
  };
  TriMesh out;
  out.faces.resize(4 * mesh.NumFaces(), 3);
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const int a = mesh.faces(f, 0), b = mesh.faces(f, 1), c = mesh.faces(f, 2);
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    out.faces.row(4 * f) << a, ab, ca;
    out.faces.row(4 * f + 1) << ab, b, bc;
    out.faces.row(4 * f + 2) << ca, bc, c;
    out.faces.row(4 * f + 3) << ab, bc, ca;
  }
  out.vertices.resize(static_cast<int>(vertices.size()), 3);
  for (size_t v = 0; v < vertices.size(); ++v) out.vertices.row(static_cast<int>(v)) = vertices[v];
  return out;
}

// A copy of the hand's URDF whose every visual geometry is a subdivided OBJ; returns its path.
fs::path WriteDenseCopy(const HandModel& hand, int levels, const fs::path& dir, int* triangles) {
  fs::create_directories(dir / "meshes");
  std::ifstream in(hand.urdf_path());
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string xml = buffer.str();
  *triangles = 0;
  for (const Link& link : hand.links()) {
    // The link's element, and within it each <geometry> in document order (the model's order).
    const std::regex element("<link\\s+name=\"" + link.name + "\"[\\s\\S]*?</link>");
    std::smatch m;
    if (link.visuals.empty() || !std::regex_search(xml, m, element)) continue;
    std::string text = m.str();
    size_t at = 0;
    for (size_t v = 0; v < link.visuals.size(); ++v) {
      TriMesh mesh = link.visuals[v].mesh;
      for (int k = 0; k < levels; ++k) mesh = Subdivide(mesh);
      *triangles += mesh.NumFaces();
      const std::string file = "meshes/" + link.name + "_" + std::to_string(v) + ".obj";
      WriteObj(dir / file, mesh);
      const size_t start = text.find("<geometry>", at), end = text.find("</geometry>", start);
      const std::string replacement = "<geometry><mesh filename=\"" + file + "\"/></geometry>";
      text.replace(start, end + 11 - start, replacement);
      at = start + replacement.size();
    }
    xml.replace(m.position(), m.length(), text);
  }
  const fs::path urdf = dir / (hand.name() + "_dense.urdf");
  std::ofstream(urdf) << xml;
  return urdf;
}

// CPU seconds of `f` (this process, all threads): what the stage costs, whatever else the
// machine runs.
double Seconds(const std::function<void()>& f) {
  auto now = [] {
    timespec t{};
    ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  };
  const double t0 = now();
  f();
  return now() - t0;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Every stage on one hand (a synthesis attempt and a shake test: the median of `attempts`);
// returns the seconds per stage in a fixed order.
std::vector<double> Stages(const fs::path& urdf, const std::string& name,
                           const KeypointSet& keypoints_of_original, int attempts,
                           std::vector<std::string>* names, int* kept) {
  std::vector<double> t;
  std::unique_ptr<HandModel> hand;
  t.push_back(Seconds([&] { hand = std::make_unique<HandModel>(HandModel::Load(urdf, name)); }));
  t.push_back(
      Seconds([&] { SampleHandCloud(*hand, RestPose(*hand), kHandCloudSize, kHandCloudSeed); }));
  t.push_back(Seconds([&] { PrepareSimHand(*hand); }));
  t.push_back(Seconds([&] { ComputeCollisionMatrix(*hand, MakeSelfCollisionSpheres(*hand)); }));
  t.push_back(Seconds([&] { CheckHand(*hand, std::nullopt); }));
  const KeypointSet keypoints = keypoints_of_original;
  std::unique_ptr<SynthHand> synth;
  t.push_back(Seconds([&] { synth = std::make_unique<SynthHand>(*hand, keypoints); }));
  const SynthObject object =
      MakeSynthObject("sphere", LoadMesh(ResolveObject("sphere", std::nullopt)));
  std::vector<Eigen::VectorXd> q;
  std::vector<double> each;
  for (int a = 0; a < attempts; ++a) {
    each.push_back(Seconds([&] {
      const SynthCandidate c = SynthesizeGrasp(*synth, object, AttemptSeed(0, name, "sphere", a));
      *kept += c.kept;
      q.push_back(c.q);
    }));
  }
  t.push_back(Median(each));
  for (const Engine engine : {Engine::kOde, Engine::kMujoco}) {
    const SimOptions options = ProtocolOptions(Protocol::kGenDexGrasp, engine);
    each.clear();
    for (const Eigen::VectorXd& p : q) {
      each.push_back(Seconds([&] { RunShakeTest(synth->sim_hand(), object.sim, p, options); }));
    }
    t.push_back(Median(each));
  }
  *names = {"load the hand",         "1000-point hand cloud", "shake-test spheres + cloud",
            "collision matrix",      "hand-info checks",      "prepare synthesis",
            "one synthesis attempt", "one shake test (ODE)",  "one shake test (MuJoCo)"};
  return t;
}

int Run(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "quadhand";
  const int levels = argc > 2 ? std::stoi(argv[2]) : 6;
  const int attempts = argc > 3 ? std::stoi(argv[3]) : 6;
  const HandModel hand = LoadHand(name, std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  const fs::path dir = fs::temp_directory_path() / ("geomatch-dense-" + name);
  int triangles = 0, original = 0;
  for (const Link& l : hand.links()) {
    for (const Visual& v : l.visuals) original += v.mesh.NumFaces();
  }
  const fs::path dense = WriteDenseCopy(hand, levels, dir, &triangles);
  std::vector<std::string> names;
  int kept_original = 0, kept_dense = 0;
  const auto a = Stages(hand.urdf_path(), name, keypoints, attempts, &names, &kept_original);
  const auto b = Stages(dense, name, keypoints, attempts, &names, &kept_dense);
  std::printf("%s: %d triangles, dense copy %d (%s); %d synthesis attempts on the sphere\n",
              name.c_str(), original, triangles, dense.c_str(), attempts);
  std::printf("%-28s %10s %10s %8s\n", "stage (CPU s)", "original", "dense", "ratio");
  for (size_t i = 0; i < names.size(); ++i) {
    std::printf("%-28s %10.4f %10.4f %8.1f\n", names[i].c_str(), a[i], b[i],
                a[i] > 0 ? b[i] / a[i] : 0.0);
  }
  std::printf("kept: %d of %d (original), %d of %d (dense)\n", kept_original, attempts, kept_dense,
              attempts);
  return 0;
}

}  // namespace
}  // namespace geomatch

int main(int argc, char** argv) {
  try {
    return geomatch::Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_dense_hand: error: " << e.what() << "\n";
    return 1;
  }
}
