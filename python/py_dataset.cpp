// geomatch.Dataset: a `geomatch synth` data set from Python, one record at a time or as arrays.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "core/common/error.h"
#include "core/hand/kinematics.h"
#include "core/data/grasp_dataset.h"
#include "python/py_arrays.h"

namespace geomatch::python {
namespace {

py::dict RecordDict(const GraspRecord& r) {
  py::dict d;
  d["hand"] = r.hand;
  d["object"] = r.object;
  d["attempt"] = r.attempt;
  d["seed"] = r.seed;
  d["kept"] = r.kept;
  d["q"] = ToArray(r.q);
  d["rejection"] = r.rejection;
  return d;
}

std::vector<const GraspRecord*> Select(const GraspDataset& ds, const std::string& hand, const std::string& object,
                                       bool kept_only) {
  if (!hand.empty() && !ds.manifest().hands.count(hand)) {
    ThrowFileError(ds.dir(), "has no hand '" + hand + "'");
  }
  std::vector<const GraspRecord*> out;
  for (const GraspRecord& r : ds.records()) {
    if ((kept_only && !r.kept) || (!hand.empty() && r.hand != hand) || (!object.empty() && r.object != object)) continue;
    out.push_back(&r);
  }
  return out;
}

}  // namespace

void BindDataset(py::module_& m) {
  py::class_<GraspDataset>(m, "Dataset", "A grasp data set folder made by `geomatch synth` (read-only).")
      .def(py::init([](const std::string& dir) { return GraspDataset::Open(dir); }), py::arg("dir"))
      .def_property_readonly("hands",
                             [](const GraspDataset& d) {
                               std::vector<std::string> names;
                               for (const auto& [name, h] : d.manifest().hands) names.push_back(name);
                               return names;
                             })
      .def_property_readonly("objects",
                             [](const GraspDataset& d) {
                               std::vector<std::string> names;
                               for (const auto& [name, o] : d.manifest().objects) names.push_back(name);
                               return names;
                             })
      .def(
          "records",
          [](const GraspDataset& d, const std::string& hand, const std::string& object, bool kept_only) {
            py::list out;
            for (const GraspRecord* r : Select(d, hand, object, kept_only)) out.append(RecordDict(*r));
            return out;
          },
          py::arg("hand") = "", py::arg("object") = "", py::arg("kept_only") = true,
          "the records as dicts (hand, object, attempt, seed, kept, q, rejection), in file order")
      .def(
          "arrays",
          [](const GraspDataset& d, const std::string& hand, const std::string& object) {
            if (hand.empty()) throw Error("arrays() needs hand= (poses of different hands differ in size)");
            const auto records = Select(d, hand, object, true);
            const int size = kPoseJoints + d.manifest().hands.at(hand).dof;
            py::array_t<double> q({static_cast<py::ssize_t>(records.size()), static_cast<py::ssize_t>(size)});
            auto a = q.mutable_unchecked<2>();
            std::vector<std::string> objects;
            for (size_t i = 0; i < records.size(); ++i) {
              if (records[i]->q.size() != size) ThrowFileError(d.dir(), "a record of '" + hand + "' has a pose of the wrong size");
              for (int k = 0; k < size; ++k) a(i, k) = records[i]->q[k];
              objects.push_back(records[i]->object);
            }
            py::dict out;
            out["q"] = q;
            out["objects"] = objects;
            return out;
          },
          py::arg("hand"), py::arg("object") = "", "the kept grasps of a hand: {'q': (N, pose_size), 'objects': [N names]}")
      .def(
          "cloud",
          [](const GraspDataset& d, const std::string& object) {
            const PointCloud c = d.Cloud(object);
            return py::make_tuple(ToArray(Eigen::MatrixXd(c.points)), ToArray(Eigen::MatrixXd(c.normals)));
          },
          py::arg("object"), "(points, normals) of the object's cloud in the data set");
}

}  // namespace geomatch::python
