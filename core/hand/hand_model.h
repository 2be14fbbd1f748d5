#pragma once
// A robot hand loaded from a URDF: a tree of links with visual geometry, joined by joints.
// Frames: every link has its own frame (URDF convention); the root link's frame is the hand
// base frame, which the pose's root translation/rotation places in the world. Units: metres,
// radians.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/tri_mesh.h"
#include "core/hand/hand_profile.h"

namespace geomatch {

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };
const char* JointTypeName(JointType type);

struct Visual {
  Eigen::Isometry3d T_link_visual = Eigen::Isometry3d::Identity();
  TriMesh mesh;         // in the visual frame, URDF scale applied
  std::string source;   // resolved mesh file, or "box"/"cylinder"/"sphere"
};

struct Link {
  std::string name;
  int parent_joint = -1;  // -1 for the root
  std::vector<Visual> visuals;
};

struct Mimic {
  std::string joint;  // empty if the joint is not a mimic
  double multiplier = 1;
  double offset = 0;
};

// A coupled joint moves with an actuated one: value = multiplier * q_joints[dof] + offset. A mimic
// of a mimic is resolved to the actuated joint at the end of the chain, the factors composed.
struct Coupling {
  int dof = -1;  // -1: not coupled
  double multiplier = 1;
  double offset = 0;
};

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d T_parent_joint = Eigen::Isometry3d::Identity();  // origin, parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();                   // unit, joint frame
  double lower = 0, upper = 0;  // radians or metres; continuous joints get [-pi, pi]
  int dof = -1;                 // index among the actuated joints; -1 for fixed and coupled joints
  // As the URDF says it. A hand's profile decides whether it couples the joint (see
  // HandProfile::mimic): then `coupling` is set and dof is -1; otherwise the joint is a DOF.
  Mimic mimic;
  Coupling coupling;
  // The URDF's limits. `lower`/`upper` are narrower where a coupled joint would otherwise leave
  // its own limits within the actuated joint's range.
  double urdf_lower = 0, urdf_upper = 0;

  bool Moves() const { return type != JointType::kFixed; }
  bool Coupled() const { return coupling.dof >= 0; }
};

class HandModel {
 public:
  // Loads the URDF; meshes are found by MeshResolver with `mesh_roots` searched first.
  // Throws geomatch::Error naming the file on malformed XML, a missing mesh, a bad tree.
  static HandModel Load(const std::filesystem::path& urdf_path, const std::string& name,
                        const HandProfile& profile = {},
                        const std::vector<std::filesystem::path>& mesh_roots = {});

  const std::string& name() const { return name_; }
  // What resolves this hand again (LoadHand): its name when found by name, else its URDF's
  // absolute path. Files record it through HandRefFor (core/data/catalog.h).
  const std::string& ref() const { return ref_.empty() ? name_ : ref_; }
  void set_ref(std::string ref) { ref_ = std::move(ref); }
  const std::filesystem::path& urdf_path() const { return urdf_path_; }
  const HandProfile& profile() const { return profile_; }
  // Links in topological order: index 0 is the root, a parent comes before its children.
  const std::vector<Link>& links() const { return links_; }
  // Joints in depth-first order from the root, children in URDF document order; the actuated
  // ones among them (movable and not coupled), in this order, are the pose's joint angles
  // (MultiDex order).
  const std::vector<Joint>& joints() const { return joints_; }
  int NumDof() const { return static_cast<int>(dof_joints_.size()); }
  // Joint index of actuated joint `dof`.
  int DofJoint(int dof) const { return dof_joints_[dof]; }
  // Joints coupled to an actuated one (mimic joints the profile couples), in joint order.
  int NumCoupled() const;
  // -1 when no link has that name.
  int LinkIndex(const std::string& link_name) const;

  Eigen::VectorXd LowerLimits() const;  // NumDof()
  Eigen::VectorXd UpperLimits() const;
  // Joint angles of the rest pose: lower + profile.rest_fraction * (upper - lower).
  Eigen::VectorXd RestJoints() const;
  // Per DOF: true for a wrist DOF, one that carries the whole hand, i.e. every leaf link of a
  // tree with at least two leaves hangs below it (shadowhand's WRJ2 and WRJ1). A finger DOF
  // moves only some leaves. A single chain has no wrist DOFs.
  std::vector<bool> WristDofs() const;

 private:
  std::string name_;
  std::string ref_;
  std::filesystem::path urdf_path_;
  HandProfile profile_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> dof_joints_;
};

}  // namespace geomatch
