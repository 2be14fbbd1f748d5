#include "core/hand/hand_model.h"
#include "core/common/input_file.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <unordered_set>

#include "core/common/error.h"
#include "core/common/xml_check.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/primitives.h"
#include "core/hand/mesh_resolver.h"

namespace geomatch {
namespace fs = std::filesystem;

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFixed: return "fixed";
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "?";
}

namespace {

// Collects urdfdom's console messages so a parse failure becomes one line naming the file
// instead of several lines on stderr.
class CaptureOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

urdf::ModelInterfaceSharedPtr ParseUrdf(const fs::path& path, const std::string& xml) {
  static std::mutex mutex;  // console_bridge's handler is global
  std::lock_guard<std::mutex> lock(mutex);
  CaptureOutput capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    capture.first_error = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string why = capture.first_error.empty() ? "not a valid URDF" : capture.first_error;
    std::replace(why.begin(), why.end(), '\n', ' ');
    ThrowFileError(path, "cannot parse URDF: " + why);
  }
  return model;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << pose.position.x, pose.position.y, pose.position.z;
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  return T;
}

// Position of each joint's first <joint name="..."> in the file: the document order that
// pytorch_kinematics (and hence MultiDex) uses for the joint vector.
std::map<std::string, size_t> JointDocumentOrder(const std::string& xml) {
  static const std::regex kJointTag(R"(<joint\b[^>]*?\bname\s*=\s*["']([^"']+)["'])");
  std::map<std::string, size_t> order;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), kJointTag);
       it != std::sregex_iterator(); ++it) {
    order.emplace((*it)[1].str(), static_cast<size_t>(it->position()));
  }
  return order;
}

// A joint of the URDF as the model keeps it (its dof and child link are set by the walk).
Joint MakeJoint(const urdf::Joint& uj, int parent_link, const fs::path& urdf_path) {
  Joint joint;
  joint.name = uj.name;
  joint.parent_link = parent_link;
  joint.T_parent_joint = ToIsometry(uj.parent_to_joint_origin_transform);
  const Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);
  switch (uj.type) {
    case urdf::Joint::REVOLUTE: joint.type = JointType::kRevolute; break;
    case urdf::Joint::CONTINUOUS: joint.type = JointType::kContinuous; break;
    case urdf::Joint::PRISMATIC: joint.type = JointType::kPrismatic; break;
    case urdf::Joint::FIXED: joint.type = JointType::kFixed; break;
    default:
      ThrowFileError(urdf_path, "joint '" + uj.name + "' has an unsupported type (floating/planar)");
  }
  if (joint.type != JointType::kFixed) {
    if (!(axis.norm() > 1e-9)) ThrowFileError(urdf_path, "joint '" + uj.name + "' has a zero axis");
    joint.axis = axis.normalized();
    if (joint.type == JointType::kContinuous) {
      joint.lower = -M_PI;
      joint.upper = M_PI;
    } else if (uj.limits) {
      joint.lower = uj.limits->lower;
      joint.upper = uj.limits->upper;
    }
    if (!(joint.lower <= joint.upper)) {
      ThrowFileError(urdf_path, "joint '" + uj.name + "' has lower limit above upper limit");
    }
  }
  joint.urdf_lower = joint.lower;
  joint.urdf_upper = joint.upper;
  if (uj.mimic) {
    joint.mimic = {uj.mimic->joint_name, uj.mimic->multiplier, uj.mimic->offset};
    if (!std::isfinite(joint.mimic.multiplier) || !std::isfinite(joint.mimic.offset)) {
      ThrowFileError(urdf_path, "joint '" + uj.name + "' has a non-finite mimic multiplier or offset");
    }
  }
  return joint;
}

// The joint a mimic names, checked: it exists, is not the joint itself and moves.
int MimicTarget(const std::vector<Joint>& joints, int j, const fs::path& urdf_path) {
  const Joint& joint = joints[j];
  if (joint.mimic.joint == joint.name) ThrowFileError(urdf_path, "joint '" + joint.name + "' mimics itself");
  for (size_t t = 0; t < joints.size(); ++t) {
    if (joints[t].name != joint.mimic.joint) continue;
    if (!joints[t].Moves()) {
      ThrowFileError(urdf_path, "joint '" + joint.name + "' mimics '" + joint.mimic.joint + "', a fixed joint");
    }
    return static_cast<int>(t);
  }
  ThrowFileError(urdf_path, "joint '" + joint.name + "' mimics '" + joint.mimic.joint + "', which the URDF does not have");
}

// Couples each movable mimic joint to the actuated joint at the end of its mimic chain, then
// numbers the actuated joints and, with `limits` kNarrow, narrows their limits so that every
// coupled joint stays within its own; with kFollow a coupled joint's limits become the image of
// its actuated joint's range instead. Throws naming the file for a mimic cycle or limits that
// leave an actuated joint no range.
void ResolveMimics(std::vector<Joint>& joints, bool couple, HandProfile::MimicLimits limits,
                   const fs::path& urdf_path, std::vector<int>* dof_joints) {
  const int n = static_cast<int>(joints.size());
  std::vector<int> root(n, -1);
  for (int j = 0; j < n; ++j) {
    if (!joints[j].Moves() || joints[j].mimic.joint.empty()) continue;
    const int target = MimicTarget(joints, j, urdf_path);  // checked in either mode
    if (!couple) continue;
    double multiplier = joints[j].mimic.multiplier, offset = joints[j].mimic.offset;
    int at = target;
    for (int hops = 0; !joints[at].mimic.joint.empty(); ++hops) {
      if (hops > n) ThrowFileError(urdf_path, "joint '" + joints[j].name + "' is in a cycle of mimic joints");
      // value(at) = m_at * value(next) + o_at
      offset += multiplier * joints[at].mimic.offset;
      multiplier *= joints[at].mimic.multiplier;
      at = MimicTarget(joints, at, urdf_path);
    }
    root[j] = at;
    joints[j].coupling = {-1, multiplier, offset};
  }
  dof_joints->clear();
  for (int j = 0; j < n; ++j) {
    if (joints[j].Moves() && root[j] < 0) {
      joints[j].dof = static_cast<int>(dof_joints->size());
      dof_joints->push_back(j);
    } else {
      joints[j].dof = -1;
    }
  }
  const bool follow = limits == HandProfile::MimicLimits::kFollow;
  for (int j = 0; j < n; ++j) {
    if (root[j] < 0) continue;
    Joint& parent = joints[root[j]];
    Coupling& c = joints[j].coupling;
    c.dof = parent.dof;
    if (joints[j].type == JointType::kContinuous || follow) continue;
    const Joint& child = joints[j];
    if (c.multiplier == 0) {
      if (c.offset < child.lower || c.offset > child.upper) {
        ThrowFileError(urdf_path, "joint '" + child.name + "' mimics with multiplier 0 at an offset outside its limits");
      }
      continue;
    }
    double lo = (child.lower - c.offset) / c.multiplier, hi = (child.upper - c.offset) / c.multiplier;
    if (lo > hi) std::swap(lo, hi);
    const bool had_range = parent.upper > parent.lower;
    parent.lower = std::max(parent.lower, lo);
    parent.upper = std::min(parent.upper, hi);
    // A range narrowed to nothing (or to one value, where the URDF gave one) is limits that
    // contradict the multiplier, not a hand that cannot move: say how to go on.
    if (!(parent.lower <= parent.upper) || (had_range && !(parent.upper - parent.lower > 1e-9))) {
      std::ostringstream why;
      why << "joint '" << child.name << "' mimics '" << parent.name << "' with multiplier "
          << c.multiplier << ", but its limits [" << child.lower << ", " << child.upper
          << "] leave '" << parent.name << "' no range within its own [" << parent.urdf_lower
          << ", " << parent.urdf_upper
          << "]; if the limits are wrong, set \"mimic_limits\": \"follow\" in the hand's profile ("
          << ProfileBeside(urdf_path).filename().string()
          << " beside the URDF) to follow the multiplier and ignore '" << child.name
          << "''s own limits";
      ThrowFileError(urdf_path, why.str());
    }
  }
  if (!follow) return;
  // The coupled joint's limits, for the engines' stops: wherever its actuated joint takes it.
  for (int j = 0; j < n; ++j) {
    if (root[j] < 0 || joints[j].type == JointType::kContinuous) continue;
    const Joint& parent = joints[root[j]];
    const Coupling& c = joints[j].coupling;
    double lo = c.multiplier * parent.lower + c.offset, hi = c.multiplier * parent.upper + c.offset;
    if (lo > hi) std::swap(lo, hi);
    joints[j].lower = lo;
    joints[j].upper = hi;
  }
}

class VisualLoader {
 public:
  VisualLoader(const fs::path& urdf, const HandProfile& profile,
               const std::vector<fs::path>& roots)
      : urdf_(urdf), profile_(profile), resolver_(urdf, roots) {}

  Visual Load(const urdf::Visual& visual) {
    Visual out;
    out.T_link_visual = ToIsometry(visual.origin);
    const urdf::Geometry& geometry = *visual.geometry;
    switch (geometry.type) {
      case urdf::Geometry::MESH: {
        const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
        const fs::path file = resolver_.Resolve(mesh.filename);
        out.source = file.string();
        out.mesh = Scaled(FileMesh(file), Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z));
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(geometry);
        out.source = "box";
        out.mesh = MakeBox(Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z));
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cyl = static_cast<const urdf::Cylinder&>(geometry);
        out.source = "cylinder";
        out.mesh = MakeCylinder(cyl.radius, cyl.length);
        break;
      }
      case urdf::Geometry::SPHERE: {
        out.source = "sphere";
        out.mesh = MakeSphere(static_cast<const urdf::Sphere&>(geometry).radius);
        break;
      }
    }
    return out;
  }

 private:
  const TriMesh& FileMesh(const fs::path& file) {
    auto it = cache_.find(file);
    if (it != cache_.end()) return it->second;
    TriMesh mesh;
    try {
      mesh = LoadMesh(file);
    } catch (const Error& e) {
      ThrowFileError(urdf_, std::string("bad mesh: ") + e.what());
    }
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".obj" && profile_.obj_up_axis == "y") {
      // Y-up to z-up: (x, y, z) -> (x, -z, y), a +90 deg rotation about x.
      Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
      R.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
      mesh = Transformed(mesh, R);
    }
    return cache_.emplace(file, std::move(mesh)).first->second;
  }

  fs::path urdf_;
  const HandProfile& profile_;
  MeshResolver resolver_;
  std::map<fs::path, TriMesh> cache_;
};

}  // namespace

HandModel HandModel::Load(const fs::path& urdf_path, const std::string& name,
                          const HandProfile& profile, const std::vector<fs::path>& mesh_roots) {
  CheckInputFile(urdf_path, kMaxTextInputBytes);
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) ThrowFileError(urdf_path, "cannot open URDF");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string xml = buffer.str();
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) ThrowFileError(urdf_path, "URDF is empty");
  CheckXmlWellFormed(xml, urdf_path);
  const urdf::ModelInterfaceSharedPtr model = ParseUrdf(urdf_path, xml);
  const auto doc_order = JointDocumentOrder(xml);
  auto position = [&](const std::string& joint) {
    auto it = doc_order.find(joint);
    return it == doc_order.end() ? std::string::npos : it->second;
  };

  HandModel hand;
  hand.name_ = name;
  hand.urdf_path_ = urdf_path;
  hand.profile_ = profile;
  VisualLoader loader(urdf_path, profile, mesh_roots);

  // Depth first, children in document order, with an explicit stack: a chain of thousands of
  // links must not overflow the call stack.
  struct Frame {
    int link_index;
    std::vector<urdf::JointSharedPtr> children;
    size_t next = 0;
  };
  std::vector<Frame> stack;
  auto enter = [&](const urdf::Link& link, int parent_joint) {
    const int link_index = static_cast<int>(hand.links_.size());
    Link out;
    out.name = link.name;
    out.parent_joint = parent_joint;
    std::vector<urdf::VisualSharedPtr> visuals = link.visual_array;
    if (visuals.empty() && link.visual) visuals.push_back(link.visual);
    const auto& ignored = profile.ignore_visuals;
    if (std::find(ignored.begin(), ignored.end(), link.name) != ignored.end()) visuals.clear();
    for (const auto& v : visuals) {
      if (v && v->geometry) out.visuals.push_back(loader.Load(*v));
    }
    hand.links_.push_back(std::move(out));
    if (parent_joint >= 0) hand.joints_[parent_joint].child_link = link_index;

    std::vector<urdf::JointSharedPtr> children = link.child_joints;
    std::stable_sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return position(a->name) < position(b->name);
    });
    stack.push_back({link_index, std::move(children)});
  };
  std::unordered_set<std::string> entered = {model->getRoot()->name};
  enter(*model->getRoot(), -1);
  while (!stack.empty()) {
    if (stack.back().next == stack.back().children.size()) {
      stack.pop_back();
      continue;
    }
    const int link_index = stack.back().link_index;
    const urdf::JointSharedPtr uj = stack.back().children[stack.back().next++];
    Joint joint = MakeJoint(*uj, link_index, urdf_path);
    const int joint_index = static_cast<int>(hand.joints_.size());
    hand.joints_.push_back(joint);
    const urdf::LinkConstSharedPtr child = model->getLink(uj->child_link_name);
    if (!child) ThrowFileError(urdf_path, "joint '" + uj->name + "' names a missing child link");
    // A link reached twice (a joint whose child is its own parent, or any loop urdfdom lets
    // through) is no tree: walking on would never end (found by fuzzing: memory ran out).
    if (!entered.insert(child->name).second) {
      ThrowFileError(urdf_path, "joint '" + uj->name + "' leads back to link '" + child->name + "': the links form a loop, not a tree");
    }
    enter(*child, joint_index);
  }
  for (const std::string& name : profile.ignore_visuals) {
    if (hand.LinkIndex(name) < 0) {
      ThrowFileError(profile.source, "ignore_visuals names link '" + name + "', which " +
                                         urdf_path.filename().string() + " does not have");
    }
  }
  if (hand.links_.size() != model->links_.size()) {
    ThrowFileError(urdf_path, "links not connected to the root: " +
                                  std::to_string(model->links_.size() - hand.links_.size()));
  }
  ResolveMimics(hand.joints_, profile.mimic != HandProfile::Mimic::kIndependent,
                profile.mimic_limits, urdf_path, &hand.dof_joints_);
  return hand;
}

int HandModel::NumCoupled() const {
  return static_cast<int>(std::count_if(joints_.begin(), joints_.end(), [](const Joint& j) { return j.Coupled(); }));
}

int HandModel::LinkIndex(const std::string& link_name) const {
  for (size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::VectorXd HandModel::LowerLimits() const {
  Eigen::VectorXd v(NumDof());
  for (int d = 0; d < NumDof(); ++d) v[d] = joints_[dof_joints_[d]].lower;
  return v;
}

Eigen::VectorXd HandModel::UpperLimits() const {
  Eigen::VectorXd v(NumDof());
  for (int d = 0; d < NumDof(); ++d) v[d] = joints_[dof_joints_[d]].upper;
  return v;
}

Eigen::VectorXd HandModel::RestJoints() const {
  return LowerLimits() + profile_.rest_fraction * (UpperLimits() - LowerLimits());
}

std::vector<bool> HandModel::WristDofs() const {
  std::vector<bool> has_child(links_.size(), false);
  for (const Joint& j : joints_) has_child[j.parent_link] = true;
  std::vector<int> leaves_below(joints_.size(), 0);
  int leaves = 0;
  for (size_t l = 0; l < links_.size(); ++l) {
    if (has_child[l]) continue;
    ++leaves;
    for (int j = links_[l].parent_joint; j >= 0; j = links_[joints_[j].parent_link].parent_joint) ++leaves_below[j];
  }
  std::vector<bool> wrist(NumDof(), false);
  if (leaves < 2) return wrist;
  for (int d = 0; d < NumDof(); ++d) wrist[d] = leaves_below[dof_joints_[d]] == leaves;
  return wrist;
}

}  // namespace geomatch
