// geomatch render: headless snapshots (OSMesa by default) of a hand, an object, a heatmap cloud
// and keypoints, from one or several named views tiled into one PNG; the same scene as glTF
// (--gltf); and a sheet of many grasps with their verdicts (--sheet, app/render_sheet.cpp).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/cli_range.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "scene/contact_sheet.h"
#include "app/render_sheet.h"
#include "scene/scene_builder.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/input_file.h"
#include "core/formats/contacts_file.h"
#include "core/formats/pose_file.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/keypoints.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake.h"
#include "render/camera.h"
#include "render/gltf_export.h"
#include "render/renderer.h"
#include "render/text.h"

namespace geomatch::app {
namespace {

// A caption at (12, y), in smaller type where it would run past a view `width` pixels wide (two
// views side by side).
render::TextDraw FittedCaption(const std::string& text, float y, int width) {
  render::TextDraw caption{text, {12, y}};
  caption.scale = std::min(caption.scale, (width - 24) / render::TextWidth(text, 1.0f));
  return caption;
}

struct RenderOptions {
  std::string hand, pose, object, cloud, scalar, keypoints, out;
  std::string views = "iso", size = "1280x960", backend = "osmesa", colormap = "viridis";
  std::string scalar_title = "likelihood", protocol = "gendexgrasp", engine = "ode", heatmap = "surface";
  std::string contacts, gltf;
  bool rest = false, no_grid = false;
  double shake_time = -1;  // >= 0: draw the shake test's recorded state at this time (s)
  struct {
    bool sheet = false;
    SheetRequest request;
  } sheet;
};

std::pair<int, int> ParseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w < 16 || h < 16 ||
      w > 8192 || h > 8192) {
    throw Error("bad --size '" + text + "' (want WIDTHxHEIGHT, 16..8192, e.g. 1280x960)");
  }
  return {w, h};
}

std::vector<std::string> SplitViews(const std::string& text) {
  std::vector<std::string> views;
  std::stringstream in(text);
  for (std::string v; std::getline(in, v, ',');) {
    if (v.empty()) continue;
    render::OrbitCamera().SetView(v);  // throws, listing the valid names, for an unknown view
    views.push_back(v);
  }
  if (views.empty()) throw Error("--view needs at least one view name");
  return views;
}

std::vector<float> ReadScalars(const std::filesystem::path& path, int expected) {
  CheckInputFile(path, kMaxTextInputBytes);
  std::ifstream in(path);
  if (!in) ThrowFileError(path, "cannot open");
  std::vector<float> values;
  std::string word;
  while (in >> word) {
    try {
      size_t used = 0;
      const float v = std::stof(word, &used);
      if (used != word.size() || !std::isfinite(v)) throw std::invalid_argument(word);
      values.push_back(v);
    } catch (const std::exception&) {
      ThrowFileError(path, "value " + std::to_string(values.size() + 1) + " is not a finite number: '" + word + "'");
    }
  }
  if (static_cast<int>(values.size()) != expected) {
    ThrowFileError(path, "has " + std::to_string(values.size()) + " values, the cloud has " +
                             std::to_string(expected) + " points");
  }
  return values;
}

// Contacts as small spheres: a contacts file's targets (world) or a shake frame's contacts.
void AddContactMarkers(render::Scene& scene, const std::vector<Eigen::Vector3d>& points) {
  const render::Bounds3f b = render::SceneBounds(scene);
  const float radius =
      b.Empty() ? 0.003f : std::clamp(0.008f * (b.max - b.min).norm(), 0.001f, 0.006f);
  for (const Eigen::Vector3d& p : points) {
    render::MarkerDraw m;
    m.position = p.cast<float>();
    m.radius = radius;
    m.color = Eigen::Vector4f(0.98f, 0.55f, 0.05f, 1);
    scene.markers.push_back(m);
  }
}

// The hand at its pose, or at a time of its shake test (then the object moves too, the frame's
// contacts are added, and `shake_caption` says what happened).
void AddHand(const RenderOptions& o, const DataRoot& data,
             const std::optional<TriMesh>& object_mesh, size_t views, render::Scene& scene,
             std::string* shake_caption) {
  const HandModel hand = LoadHand(o.hand, data);
  const Eigen::VectorXd q = o.pose.empty() ? RestPose(hand) : ReadPose(o.pose, hand);
  std::vector<Eigen::Isometry3d> T = LinkTransforms(hand, q);
  std::vector<Eigen::Vector3d> contacts;
  if (o.shake_time >= 0) {
    // The grasp's state at that time of its shake test: hand links and object as recorded.
    const SimOptions sim = ProtocolOptions(ParseProtocol(o.protocol), ParseEngine(o.engine));
    const ShakeResult r = RunShakeTest(PrepareSimHand(hand), MakeSimObject(o.object, *object_mesh),
                                       q, sim, /*record=*/true);
    const ShakeFrame& frame = FrameAt(r, o.shake_time);
    T = frame.links;
    scene.meshes.front().model = frame.object.matrix().cast<float>();
    for (const FrameContact& c : frame.contacts) contacts.push_back(c.point);
    const double moved =
        (frame.object.translation() - r.frames.front().object.translation()).norm();
    char text[200];
    // One view has room for the verdict too; stdout always has it.
    std::snprintf(
        text, sizeof text, "t = %.2f s (%s), object moved %.1f mm%s", frame.time,
        PhaseAt(sim, frame.time).c_str(), 1000 * moved,
        views > 1 ? "" : (r.success ? "; test held" : "; test failed: " + r.failure).c_str());
    *shake_caption = text;
    std::cout << "shake test: " << (r.success ? "held" : "failed: " + r.failure)
              << "; showing t = " << frame.time << " s of " << r.frames.back().time << " s ("
              << frame.contacts.size() << " contacts)\n";
  }
  HandDrawable(hand).Draw(scene, T, o.cloud.empty() ? 1.0f : 0.85f);
  if (!o.keypoints.empty()) {
    const KeypointSet set = LoadKeypoints(o.keypoints, hand);
    const render::Bounds3f b = render::SceneBounds(scene);
    AddKeypointMarkers(scene, KeypointPositions(hand, set, T), 0.012f * (b.max - b.min).norm());
  }
  if (!contacts.empty()) AddContactMarkers(scene, contacts);
}

render::Scene BuildScene(const RenderOptions& o, const DataRoot& data, size_t views,
                         std::string* shake_caption) {
  render::Scene scene;
  scene.grid = !o.no_grid;
  const render::Colormap colormap = render::ColormapFromName(o.colormap);
  std::optional<PointCloud> cloud;
  std::vector<float> scalars;
  if (!o.cloud.empty()) {
    cloud = ReadPointCloud(o.cloud);
    if (!o.scalar.empty()) scalars = ReadScalars(o.scalar, cloud->Size());
  }
  // A field over the object's cloud is painted on its surface (--heatmap surface or both).
  const bool paint = !o.object.empty() && !scalars.empty() && o.heatmap != "points";
  const bool dots = !paint || o.heatmap == "both";
  std::optional<TriMesh> object_mesh;
  if (!o.object.empty()) {
    object_mesh = LoadMesh(ResolveObject(o.object, data));
    if (paint) {
      AddPaintedObject(scene, PaintedGeometry(*object_mesh, cloud->points, scalars, colormap), scalars, colormap,
                       o.scalar_title);
    } else {
      AddObject(scene, ToGeometry(*object_mesh));
    }
  }
  if (!o.hand.empty()) AddHand(o, data, object_mesh, views, scene, shake_caption);
  if (cloud && dots) {
    const Eigen::Vector3d extent = cloud->points.colwise().maxCoeff() - cloud->points.colwise().minCoeff();
    AddHeatmap(scene, cloud->points, scalars, colormap, o.scalar_title,
               static_cast<float>(std::max(extent.norm(), 1e-3) * (paint ? 0.004 : 0.007)));
  }
  if (!o.contacts.empty()) {
    const ContactSet set = ReadContacts(o.contacts);
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; k < set.points.rows(); ++k) points.push_back(set.points.row(k).transpose());
    AddContactMarkers(scene, points);
  }
  return scene;
}

void WritePicture(const RenderOptions& o, render::Scene scene,
                  const std::vector<std::string>& views, const std::string& shake_caption) {
  const auto [width, height] = ParseSize(o.size);
  auto context = render::CreateContext(o.backend, {width, height});
  render::Renderer renderer(*context);
  const int columns = views.size() <= 3 ? static_cast<int>(views.size()) : 2;
  const int rows = static_cast<int>((views.size() + columns - 1) / columns);
  const int tile_w = width / columns, tile_h = height / rows;
  SheetCanvas canvas(static_cast<int>(views.size()), columns, tile_w, tile_h);
  const render::Bounds3f bounds = render::SceneBounds(scene);
  for (size_t i = 0; i < views.size(); ++i) {
    render::OrbitCamera camera;
    camera.SetView(views[i]);
    camera.Fit(bounds, float(tile_w) / float(tile_h));
    scene.camera = camera.ToCamera();
    scene.texts.clear();
    if (views.size() > 1) scene.texts.push_back({views[i], {12, 10}});
    if (!shake_caption.empty()) scene.texts.push_back(FittedCaption(shake_caption, views.size() > 1 ? 34.0f : 10.0f, tile_w));
    canvas.Place(static_cast<int>(i), renderer.Render(scene, tile_w, tile_h));
  }
  render::WritePng(o.out, canvas.image());
  std::cout << "rendered " << views.size() << " view(s) " << canvas.image().width << "x"
            << canvas.image().height << " with " << context->Name() << " (" << renderer.DriverInfo()
            << ") -> " << o.out << "\n";
}

void Run(const RenderOptions& o, const std::string& data_flag) {
  if (o.sheet.sheet) {
    if (!o.hand.empty() || !o.object.empty() || !o.cloud.empty() || !o.pose.empty() ||
        !o.gltf.empty()) {
      throw Error(
          "--sheet draws the grasps of --grasps: it takes no --hand, --object, --q, --cloud or "
          "--gltf");
    }
    if (o.sheet.request.grasps.empty()) throw Error("--sheet needs --grasps");
    if (o.out.empty()) throw Error("--sheet needs -o sheet.png");
    SheetRequest request = o.sheet.request;
    request.out = o.out;
    request.backend = o.backend;
    RenderSheet(request, ResolveDataRoot(data_flag));
    return;
  }
  if (!o.sheet.request.grasps.empty() || !o.sheet.request.report.empty()) {
    throw Error("--grasps and --report are for --sheet");
  }
  // Everything cheap is validated before anything heavy is loaded.
  ParseSize(o.size);
  const std::vector<std::string> views = SplitViews(o.views);
  render::ColormapFromName(o.colormap);
  if (o.hand.empty() && o.object.empty() && o.cloud.empty()) {
    throw Error("nothing to render: give --hand, --object and/or --cloud");
  }
  if (!o.scalar.empty() && o.cloud.empty()) throw Error("--scalar needs --cloud");
  if ((!o.pose.empty() || !o.keypoints.empty()) && o.hand.empty())
    throw Error("--q and --keypoints need --hand");
  if (o.out.empty() && o.gltf.empty())
    throw Error("give -o picture.png, --gltf scene.gltf, or both");
  if (!o.out.empty()) {
    if (std::filesystem::path(o.out).extension() != ".png")
      ThrowFileError(o.out, "output must be a .png file");
    PrepareOutput(o.out);
  }
  if (!o.gltf.empty()) {
    const std::string ext = std::filesystem::path(o.gltf).extension().string();
    if (ext != ".gltf" && ext != ".glb") ThrowFileError(o.gltf, "--gltf must end in .gltf or .glb");
    PrepareOutput(o.gltf);
  }
  if (o.shake_time >= 0 && (o.hand.empty() || o.object.empty()))
    throw Error("--shake-time needs --hand and --object");
  const DataRoot data = ResolveDataRoot(data_flag);
  std::string shake_caption;
  const render::Scene scene = BuildScene(o, data, views.size(), &shake_caption);
  if (!o.gltf.empty()) {
    const render::GltfSummary s = render::ExportGltf(scene, o.gltf);
    std::cout << "exported " << s.nodes << " meshes (" << s.triangles << " triangles, "
              << s.materials << " materials) -> " << o.gltf << "\n";
  }
  if (!o.out.empty()) WritePicture(o, scene, views, shake_caption);
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Render a snapshot PNG headlessly (no display needed)");
  static RenderOptions o;
  cmd->add_option("--hand", o.hand, "hand name or URDF");
  auto* q = cmd->add_option("--q", o.pose, "pose JSON {\"q\": [...]} (MultiDex layout)");
  cmd->add_flag("--rest", o.rest, "hand at its rest pose (the default)")->excludes(q);
  cmd->add_option("--object", o.object, "object name or mesh file");
  cmd->add_option("--cloud", o.cloud, "point cloud (.ply/.xyz) drawn as spheres");
  cmd->add_option("--scalar", o.scalar, "one value per cloud point (text), shown as a heatmap");
  cmd->add_option("--scalar-title", o.scalar_title, "colour bar title")->capture_default_str();
  cmd->add_option("--heatmap", o.heatmap,
                  "with --object: paint the field on the object's surface (interpolated from the cloud), draw the "
                  "cloud's dots, or both")
      ->check(CLI::IsMember({"surface", "points", "both"}))
      ->capture_default_str();
  cmd->add_option("--colormap", o.colormap, "viridis | diverging")->capture_default_str();
  cmd->add_option("--keypoints", o.keypoints, "keypoint JSON of the hand, drawn as numbered markers");
  cmd->add_option("--view", o.views, "view(s), comma-separated for a grid: front,back,side,left,top,iso")
      ->capture_default_str();
  cmd->add_option("--size", o.size, "image size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--backend", o.backend, "osmesa | glfw | auto")->capture_default_str();
  AddProtocolOption(cmd, &o.protocol, "with --shake-time: the physics test, gendexgrasp or gravity");
  AddEngineOption(cmd, &o.engine);
  cmd->add_option("--shake-time", o.shake_time,
                  "run the shake test on --q with --object and draw its state at this time (s, 0..8.33)")
      ->check(FiniteRange(0.0, 8.34));
  cmd->add_flag("--no-grid", o.no_grid, "hide the ground grid");
  cmd->add_option("--contacts", o.contacts,
                  "contacts file (geomatch contacts): its points drawn as small spheres");
  cmd->add_option("--gltf", o.gltf,
                  "also (or instead of -o) write the scene as glTF 2.0: .gltf (+ .bin) or .glb; "
                  "one node per mesh, "
                  "contacts (--contacts, or the shake test's at --shake-time) as spheres");
  cmd->add_flag("--sheet", o.sheet.sheet,
                "one PNG of many grasps of --grasps, a thumbnail each, verdicts from --report");
  cmd->add_option("--grasps", o.sheet.request.grasps, "with --sheet: the grasps file");
  cmd->add_option("--report", o.sheet.request.report,
                  "with --sheet: the eval report of that grasps file (badges, causes)");
  cmd->add_option("--count", o.sheet.request.count,
                  "with --sheet: grasps on the sheet, in file order (1..200)")
      ->capture_default_str();
  cmd->add_option("--columns", o.sheet.request.columns, "with --sheet: thumbnails per row")
      ->capture_default_str();
  cmd->add_flag("--failures", o.sheet.request.failures,
                "with --sheet: only the grasps the report says failed");
  cmd->add_option("-o,--out", o.out, "output PNG");
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] { Run(o, *data); });
}

}  // namespace geomatch::app
