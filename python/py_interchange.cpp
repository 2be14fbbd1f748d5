// geomatch.import_dexgraspnet: DexGraspNet's grasps (pickled NumPy lists of dicts, which only
// Python reads) into a grasps file, through the C++ mapping (core/formats/dexgraspnet_qpos.h)
// and writer. An object scale other than 1 gets a scaled copy of the mesh beside the output.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <optional>
#include <string>

#include "core/common/atomic_file.h"
#include "core/common/data_paths.h"
#include "core/common/error.h"
#include "core/common/input_file.h"
#include "core/data/catalog.h"
#include "core/formats/dexgraspnet_qpos.h"
#include "core/formats/grasps_file.h"
#include "core/formats/joint_grasps_file.h"
#include "core/geometry/mesh_io.h"

namespace py = pybind11;

namespace geomatch::python {
namespace {

namespace fs = std::filesystem;
constexpr double kUnitScale = 1e-12;  // |scale - 1| below this uses the mesh as it is

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

// The .npy's grasps: a list (object array) of dicts, or one dict.
py::list Entries(const fs::path& npy) {
  CheckInputFile(npy);
  py::object loaded;
  try {
    loaded =
        py::module_::import("numpy").attr("load")(npy.string(), py::arg("allow_pickle") = true);
  } catch (const py::error_already_set& e) {
    ThrowFileError(npy, "is not a NumPy file of grasps: " + FirstLine(e.what()));
  }
  py::object items = py::hasattr(loaded, "tolist") ? loaded.attr("tolist")() : loaded;
  if (py::isinstance<py::dict>(items)) items = py::list(py::make_tuple(items));
  if (!py::isinstance<py::list>(items)) ThrowFileError(npy, "holds no list of grasp dicts");
  py::list entries = items.cast<py::list>();
  if (entries.empty()) ThrowFileError(npy, "no grasps in the file");
  return entries;
}

double Number(const py::handle& v, const std::string& where, const std::string& what) {
  try {
    return py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
  } catch (const py::error_already_set&) {
    throw Error(where + ": " + what + " is not a number");
  }
}

struct DexGrasp {
  JointGrasp joints;
  double scale = 1;
};

DexGrasp ReadEntry(const py::handle& entry, const std::string& object, const std::string& where) {
  if (!py::isinstance<py::dict>(entry))
    throw Error(where + ": is not a dict with 'qpos' and 'scale'");
  const py::dict d = entry.cast<py::dict>();
  if (!d.contains("qpos") || !py::isinstance<py::dict>(d["qpos"]))
    throw Error(where + ": has no 'qpos' dict");
  std::map<std::string, double> qpos;
  for (const auto& [key, value] : d["qpos"].cast<py::dict>()) {
    if (!py::isinstance<py::str>(key))
      throw Error(where + ": qpos has a key that is not a joint name");
    const std::string name = key.cast<std::string>();
    qpos[name] = Number(value, where, "qpos '" + name + "'");
  }
  DexGrasp g;
  g.joints = DexGraspNetToJointGrasp(qpos, object, where);
  if (d.contains("scale")) g.scale = Number(d["scale"], where, "'scale'");
  if (!std::isfinite(g.scale) || g.scale <= 0)
    throw Error(where + ": 'scale' must be a finite number above 0");
  return g;
}

// Where the mesh of `scale` goes: <out stem>.<mesh stem>.scale<scale>.obj beside the output.
fs::path ScaledMeshPath(const fs::path& out, const fs::path& mesh, double scale) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", scale);
  return fs::absolute(out).parent_path() /
         (out.stem().string() + "." + mesh.stem().string() + ".scale" + text + ".obj");
}

py::dict ImportDexGraspNet(const std::string& npy, const std::string& object,
                           const std::string& out, const std::string& hand_name,
                           const std::optional<std::string>& data) {
  const fs::path out_path(out);
  PrepareOutput(out_path);
  if (hand_name != "shadowhand") {
    throw Error(
        "import_dexgraspnet: DexGraspNet's grasps are of the Shadow hand: hand must be the data "
        "set's "
        "'shadowhand', not '" +
        hand_name + "'");
  }
  const DataRoot root = DataDir(data.value_or(""));
  const HandModel hand = LoadHand(hand_name, root);
  const fs::path mesh_path = ResolveObject(object, root);
  const py::list entries = Entries(npy);
  // Every grasp is read and checked before anything is written.
  GraspsFile file;
  file.method = "dexgraspnet";
  std::map<double, fs::path> scaled;  // scale -> mesh copy
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string where = npy + ": grasp " + std::to_string(i);
    const DexGrasp g = ReadEntry(entries[i], object, where);
    GraspEntry entry = JointGraspToEntry(hand, HandRefFor(hand, out_path), g.joints, where);
    if (std::abs(g.scale - 1) > kUnitScale) {
      auto [it, added] = scaled.emplace(g.scale, ScaledMeshPath(out_path, mesh_path, g.scale));
      entry.object = it->second.string();
    }
    file.grasps.push_back(std::move(entry));
  }
  py::list meshes;
  if (!scaled.empty()) {
    const TriMesh mesh = LoadMesh(mesh_path);
    for (const auto& [scale, path] : scaled) {
      TriMesh copy = mesh;
      copy.vertices *= scale;
      WriteObj(path, copy);
      meshes.append(path.string());
    }
  }
  WriteGraspsFile(out_path, file);
  py::dict result;
  result["grasps"] = file.grasps.size();
  result["meshes"] = meshes;
  result["out"] = out_path.string();
  return result;
}

}  // namespace

void BindInterchange(py::module_& m) {
  m.def("import_dexgraspnet", &ImportDexGraspNet, py::arg("npy_path"), py::arg("object"),
        py::arg("out_path"), py::arg("hand") = "shadowhand", py::arg("data") = py::none(),
        "DexGraspNet's grasps of one object (its .npy: a pickled list of dicts with 'qpos' and "
        "'scale') as a grasps "
        "file of the data set's shadowhand; `object` is the mesh they were made on (name or file), "
        "scaled copies of "
        "it are written beside out_path for scales other than 1. Returns {'grasps', 'meshes', "
        "'out'}. The joint "
        "mapping: docs/FORMATS.md, \"DexGraspNet grasps\"");
}

}  // namespace geomatch::python
