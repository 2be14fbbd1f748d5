// The `geomatch` Python module (pybind11): hands, objects, the shake test, IK, the renderer and
// the data-set reader, with NumPy arrays in and out. No LibTorch: importing it costs what the
// headless CLI costs. Errors are geomatch.Error (a ValueError) with the CLI's one-line messages;
// the GIL is released while the shake test, IK and rendering run.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene_builder.h"
#include "core/common/data_paths.h"
#include "core/common/error.h"
#include "core/common/process_pool.h"
#include "core/data/catalog.h"
#include "core/data/grasp_dataset.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/keypoints.h"
#include "core/hand/kinematics.h"
#include "core/ik/ik_solver.h"
#include "core/eval/shake_batch.h"
#include "core/sim/convex_decomposition.h"
#include "core/sim/shake.h"
#include "python/py_arrays.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace py = pybind11;

namespace geomatch::python {
namespace {

DataRoot Root(const std::optional<std::string>& data) { return DataDir(data.value_or("")); }

// A hand with what the shake test and IK need, built once.
struct PyHand {
  PyHand(const std::string& name_or_urdf, const std::optional<std::string>& data)
      : model(std::make_shared<HandModel>(LoadHand(name_or_urdf, Root(data)))) {
    if (const auto file = DefaultKeypointFile(*model)) keypoints = LoadKeypoints(*file, *model);
  }
  const SimHand& Sim() {
    if (!sim) sim = std::make_unique<SimHand>(PrepareSimHand(*model));
    return *sim;
  }
  const KeypointSet& Keypoints() const {
    if (!keypoints) throw Error("hand '" + model->name() + "' has no keypoint file (annotate one in the inspector)");
    return *keypoints;
  }
  Eigen::VectorXd Pose(const py::handle& q) const { return PoseVector(q, PoseSize(*model), model->name()); }
  std::shared_ptr<HandModel> model;
  std::optional<KeypointSet> keypoints;
  std::unique_ptr<SimHand> sim;
};

struct PyObject {
  PyObject(const std::string& name_or_mesh, const std::optional<std::string>& data)
      : name(name_or_mesh), mesh(LoadMesh(ResolveObject(name_or_mesh, Root(data)))) {}
  const SimObject& Sim() {
    if (!sim) sim = std::make_unique<SimObject>(MakeSimObject(name, mesh));
    return *sim;
  }
  std::string name;
  TriMesh mesh;
  std::unique_ptr<SimObject> sim;
};

py::dict ShakeDict(const GraspOutcome& o) {
  py::dict d;
  d["success"] = o.success;
  d["blew_up"] = o.blew_up;
  d["failure"] = o.failure;
  d["cause"] = o.cause;
  d["lost_at"] = o.lost_at;
  d["displacement"] = ToArray(std::vector<double>(o.displacement.begin(), o.displacement.end()));
  d["settle_displacement"] = o.settle_displacement;
  d["settle_rotation"] = o.settle_rotation;
  d["trial_contacts"] = std::vector<int>(o.trial_contacts.begin(), o.trial_contacts.end());
  d["initial_penetration"] = o.initial_penetration;
  d["contacts"] = o.contacts;
  d["refined_q"] = ToArray(o.refined_q);
  d["seconds"] = o.seconds;
  if (o.epsilon) {  // quality at the settled contacts (docs/PROTOCOL.md, "Grasp quality")
    d["epsilon"] = *o.epsilon;
    d["volume"] = o.volume.value_or(0.0);
    d["quality_contacts"] = o.quality_contacts;
  }
  if (o.trials_count > 0) {
    d["trials"] = o.trials_count;
    d["p_hat"] = static_cast<double>(o.trials_held) / o.trials_count;
  }
  return d;
}

BatchOptions Physics(const std::string& protocol, const std::string& engine, int trials, uint64_t trial_seed) {
  BatchOptions o;
  o.sim = ProtocolOptions(ParseProtocol(protocol), ParseEngine(engine));
  if (trials < 0 || trials > 1000) throw Error("trials must be within 0..1000");
  if (trials > 0) o.trials = DefaultTrials(trials, trial_seed);
  return o;
}

GraspEntry Entry(const PyHand& hand, const PyObject& object, Eigen::VectorXd q) {
  GraspEntry g;
  g.hand = hand.model->name();
  g.object = object.name;
  g.q = std::move(q);
  return g;
}

py::dict ShakeTest(PyHand& hand, PyObject& object, const py::handle& q, const std::string& protocol,
                   const std::string& engine, int trials, uint64_t trial_seed) {
  const BatchOptions options = Physics(protocol, engine, trials, trial_seed);
  const GraspEntry grasp = Entry(hand, object, hand.Pose(q));
  const SimHand& sim_hand = hand.Sim();
  const SimObject& sim_object = object.Sim();
  GraspOutcome o;
  {
    py::gil_scoped_release release;
    o = TestGrasp(sim_hand, sim_object, grasp, 0, options);
  }
  return ShakeDict(o);
}

// Many poses over forked workers (core/eval/shake_batch.h: each test is a function of its pose
// alone, so the results do not depend on `jobs`); the same dicts as shake_test, in order.
py::list ShakeTestBatch(PyHand& hand, PyObject& object, const py::handle& qs, const std::string& protocol,
                        const std::string& engine, int trials, uint64_t trial_seed, int jobs) {
  const std::vector<Eigen::VectorXd> poses = PoseRows(qs, PoseSize(*hand.model), hand.model->name());
  BatchOptions options = Physics(protocol, engine, trials, trial_seed);
  if (jobs < 1) throw Error("jobs must be at least 1");
  options.jobs = jobs;
  GraspAssets assets;
  assets.sim.emplace(hand.model->name(), hand.Sim());
  assets.objects.emplace(object.name, object.Sim());
  if (options.sim.engine == Engine::kMujoco) ObjectPieces(assets.objects.at(object.name));
  std::vector<GraspEntry> grasps;
  std::vector<int> indices;
  for (size_t i = 0; i < poses.size(); ++i) {
    grasps.push_back(Entry(hand, object, poses[i]));
    indices.push_back(static_cast<int>(i));
  }
  std::vector<GraspOutcome> outcomes;
  {
    py::gil_scoped_release release;
    outcomes = RunShakeBatch(assets, grasps, indices, options);
  }
  py::list out;
  for (const GraspOutcome& o : outcomes) out.append(ShakeDict(o));
  return out;
}

py::dict Ik(PyHand& hand, PyObject* object, const py::handle& contacts, const py::handle& normals,
            const py::handle& weights, bool penetration, int restarts, const py::handle& start) {
  IkProblem problem;
  problem.targets = KeypointMatrix(contacts, "contacts");
  if (!normals.is_none()) {
    problem = ContactProblem(problem.targets, KeypointMatrix(normals, "normals"));
  }
  if (!weights.is_none()) problem.weights = WeightVector(weights);
  if (!start.is_none()) problem.start = PoseVector(start, PoseSize(*hand.model), hand.model->name(), "start");
  if (penetration && !object) throw Error("penetration=True needs an object");
  IkOptions options;
  options.penetration = penetration;
  if (restarts > 0) options.restarts = restarts;
  std::optional<SurfaceDistance> surface;
  if (object) {
    surface.emplace(object->mesh);
    problem.object_centre = Bounds(object->mesh).center();
    problem.object_surface = &*surface;
  }
  const IkSolver solver(*hand.model, hand.Keypoints(), options);
  IkResult r;
  {
    py::gil_scoped_release release;
    r = solver.Solve(problem);
  }
  py::dict d;
  d["q"] = ToArray(r.q);
  d["rms_error"] = r.rms_error;
  d["max_error"] = r.max_error;
  d["max_penetration"] = r.max_penetration;
  d["iterations"] = r.iterations;
  d["starts"] = r.starts;
  d["seconds"] = r.seconds;
  d["termination"] = r.termination;
  return d;
}

py::array Render(PyHand* hand, PyObject* object, const py::handle& q, const std::string& view, std::pair<int, int> size) {
  const auto [width, height] = size;
  if (width < 16 || height < 16 || width > 8192 || height > 8192) throw Error("size must be within 16..8192 pixels");
  if (!hand && !object) throw Error("nothing to render: give a hand and/or an object");
  render::OrbitCamera camera;
  camera.SetView(view);  // throws, naming the valid views
  render::Scene scene;
  std::unique_ptr<app::HandDrawable> drawable;
  std::vector<Eigen::Isometry3d> T;
  if (object) app::AddObject(scene, app::ToGeometry(object->mesh));
  if (hand) {
    T = LinkTransforms(*hand->model, q.is_none() ? RestPose(*hand->model) : hand->Pose(q));
    drawable = std::make_unique<app::HandDrawable>(*hand->model);
    drawable->Draw(scene, T);
  }
  render::Image image;
  {
    py::gil_scoped_release release;
    auto context = render::CreateContext("osmesa", {width, height});
    render::Renderer renderer(*context);
    camera.Fit(render::SceneBounds(scene), float(width) / float(height));
    scene.camera = camera.ToCamera();
    image = renderer.Render(scene, width, height);
  }
  py::array_t<uint8_t> out({image.height, image.width, 3});
  auto a = out.mutable_unchecked<3>();
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      for (int c = 0; c < 3; ++c) a(y, x, c) = image.Pixel(x, y)[c];
    }
  }
  return out;
}

void BindHand(py::module_& m) {
  py::class_<PyHand>(m, "Hand", "A hand from its name or a URDF path (data= or GEOMATCH_DATA finds the data set's).")
      .def(py::init<const std::string&, const std::optional<std::string>&>(), py::arg("name_or_urdf"),
           py::arg("data") = py::none())
      .def_property_readonly("name", [](const PyHand& h) { return h.model->name(); })
      .def_property_readonly("dof", [](const PyHand& h) { return h.model->NumDof(); })
      .def_property_readonly("pose_size", [](const PyHand& h) { return PoseSize(*h.model); })
      .def_property_readonly("joint_names",
                             [](const PyHand& h) {
                               std::vector<std::string> names;
                               for (int d = 0; d < h.model->NumDof(); ++d) names.push_back(h.model->joints()[h.model->DofJoint(d)].name);
                               return names;
                             })
      .def_property_readonly("link_names",
                             [](const PyHand& h) {
                               std::vector<std::string> names;
                               for (const auto& l : h.model->links()) names.push_back(l.name);
                               return names;
                             })
      .def_property_readonly("limits",
                             [](const PyHand& h) {
                               return py::make_tuple(ToArray(h.model->LowerLimits()), ToArray(h.model->UpperLimits()));
                             },
                             "(lower, upper) joint limits, radians or metres, in MultiDex order")
      .def("rest_pose", [](const PyHand& h) { return ToArray(RestPose(*h.model)); })
      .def(
          "fk", [](const PyHand& h, const py::handle& q) { return TransformsArray(LinkTransforms(*h.model, h.Pose(q))); },
          py::arg("q"), "link poses T_world_link at q, shape (links, 4, 4)")
      .def_property_readonly("keypoints",
                             [](const PyHand& h) {
                               const KeypointSet& k = h.Keypoints();
                               std::vector<std::string> links;
                               Eigen::MatrixXd p(k.keypoints.size(), 3);
                               for (size_t i = 0; i < k.keypoints.size(); ++i) {
                                 links.push_back(k.keypoints[i].link);
                                 p.row(i) = k.keypoints[i].p_link.transpose();
                               }
                               return py::make_tuple(links, ToArray(p));
                             },
                             "(links, points): the hand's 6 keypoints in their link frames (m)")
      .def(
          "keypoint_positions",
          [](const PyHand& h, const py::handle& q) {
            return ToArray(Eigen::MatrixXd(KeypointPositions(*h.model, h.Keypoints(), LinkTransforms(*h.model, h.Pose(q)))));
          },
          py::arg("q"), "the keypoints in the world at q, shape (6, 3)")
      .def(
          "surface_points",
          [](const PyHand& h, const py::handle& q, int n, uint64_t seed) {
            if (n < 1 || n > 1000000) throw Error("n must be within 1..1000000");
            const Eigen::VectorXd pose = h.Pose(q);
            const PointCloud c =
                HandCloudInWorld(SampleHandCloud(*h.model, RestPose(*h.model), n, seed), LinkTransforms(*h.model, pose));
            return py::make_tuple(ToArray(Eigen::MatrixXd(c.points)), ToArray(Eigen::MatrixXd(c.normals)));
          },
          py::arg("q"), py::arg("n") = kHandCloudSize, py::arg("seed") = kHandCloudSeed,
          "(points, normals) of n area-weighted surface samples at q, world frame");
}

void BindObject(py::module_& m) {
  py::class_<PyObject>(m, "Object", "An object from its name or a mesh file.")
      .def(py::init<const std::string&, const std::optional<std::string>&>(), py::arg("name_or_mesh"),
           py::arg("data") = py::none())
      .def_readonly("name", &PyObject::name)
      .def_property_readonly("vertices", [](const PyObject& o) { return ToArray(Eigen::MatrixXd(o.mesh.vertices)); })
      .def_property_readonly("faces", [](const PyObject& o) { return ToIntArray(o.mesh.faces); })
      .def(
          "sample",
          [](const PyObject& o, int n, uint64_t seed) {
            if (n < 1 || n > 10000000) throw Error("n must be within 1..10000000");
            const PointCloud c = SampleSurface(o.mesh, n, seed).cloud;
            return py::make_tuple(ToArray(Eigen::MatrixXd(c.points)), ToArray(Eigen::MatrixXd(c.normals)));
          },
          py::arg("n"), py::arg("seed") = 0, "(points, normals) of n area-weighted surface samples");
}

}  // namespace

void BindDataset(py::module_& m);  // py_dataset.cpp
void BindPredict(py::module_& m);  // py_predict.cpp
void BindInterchange(py::module_& m);  // py_interchange.cpp

}  // namespace geomatch::python

PYBIND11_MODULE(geomatch, m) {
  using namespace geomatch::python;
  m.doc() = "GeoMatch Studio from Python: URDF hands with FK, objects, the shake test (ODE or MuJoCo), IK, a headless renderer";
  static py::exception<geomatch::Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const geomatch::Error& e) {
      error(e.what());
    }
  });
  m.attr("shake_test_revision") = geomatch::kShakeTestRevision;
  m.attr("mujoco_engine_revision") = geomatch::kMujocoEngineRevision;
  BindHand(m);
  BindObject(m);
  m.def("shake_test", &ShakeTest, py::arg("hand"), py::arg("object"), py::arg("q"), py::arg("protocol") = "gendexgrasp",
        py::arg("engine") = "ode", py::arg("trials") = 0, py::arg("trial_seed") = 0,
        "the shake test of pose q (MultiDex layout); a dict with the verdict and per-push displacements (m); with "
        "trials, p_hat: the share of that many runs from perturbed poses (5 mm, 5 degrees) that held");
  m.def("shake_test_batch", &ShakeTestBatch, py::arg("hand"), py::arg("object"), py::arg("qs"),
        py::arg("protocol") = "gendexgrasp", py::arg("engine") = "ode", py::arg("trials") = 0, py::arg("trial_seed") = 0,
        py::arg("jobs") = 2,
        "the shake test of every row of qs (B, pose_size) over `jobs` worker processes, in order");
  m.def("ik", &Ik, py::arg("hand"), py::arg("object") = nullptr, py::arg("contacts"), py::arg("normals") = py::none(),
        py::arg("weights") = py::none(), py::arg("penetration") = true, py::arg("restarts") = 0,
        py::arg("start") = py::none(),
        "a hand pose whose keypoints reach the 6 contacts (world, m); with normals the targets sit 5 mm out; "
        "with start (a pose) one solve from it instead of the heuristic starts");
  m.def("render", &Render, py::arg("hand") = nullptr, py::arg("object") = nullptr, py::arg("q") = py::none(),
        py::arg("view") = "iso", py::arg("size") = std::make_pair(640, 480),
        "an RGB image (height, width, 3) of the hand at q and the object, rendered offscreen (OSMesa)");
  BindDataset(m);
  BindPredict(m);
  BindInterchange(m);
}
