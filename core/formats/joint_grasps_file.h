#pragma once
// The joint-name grasps file: grasps of any hand as other tools write them, the base as a
// placement and every joint by its URDF name, so no tool needs the MultiDex q layout. One reader
// and one writer, here; `geomatch grasps import --joints` and `grasps export --joints` use them.
//
//   {"hand": "<name or URDF>",
//    "grasps": [{"object": "<name or mesh>",
//                "base": {"link": "<link>"?,                 (default: the URDF's root link)
//                         "translation": [x, y, z],          (world, m)
//                         "rotation": [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]
//                          | "quaternion": [w, x, y, z]},
//                "joints": {"<joint name>": value, ...}}, ...]}   (rad, or m for sliders)
// Every actuated joint must be given; a coupled (mimic) joint may be, and must then agree with
// its actuated joint. The base link may be any link: the hand's root is placed so that this link
// ends up where "base" says (e.g. a palm, when the URDF's root is a forearm).
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/formats/grasps_file.h"
#include "core/hand/hand_model.h"

namespace geomatch {

struct JointGrasp {
  std::string object;
  std::string base_link;  // empty: the hand's root link
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  std::vector<std::pair<std::string, double>> joints;  // in the file's order
};

struct JointGraspsFile {
  std::string hand;
  std::vector<JointGrasp> grasps;
};

// Throws geomatch::Error naming the file and the grasp: missing or mistyped keys, non-finite
// values, a rotation that is not a rotation (orthonormal with determinant 1, to 1e-6), a
// quaternion far from unit length, a joint named twice, an empty list.
JointGraspsFile ReadJointGraspsFile(const std::filesystem::path& path);
// Atomic (temporary file renamed into place). Rotations are written as matrices.
void WriteJointGraspsFile(const std::filesystem::path& path, const JointGraspsFile& file);

// The grasp as a grasps-file entry of `hand` (recorded as `hand_ref`). Throws geomatch::Error
// "<where>: ..." for an unknown joint or link name, a fixed joint, a missing actuated joint, a
// coupled joint that disagrees with its actuated one, or a pose the hand cannot take.
GraspEntry JointGraspToEntry(const HandModel& hand, const std::string& hand_ref,
                             const JointGrasp& grasp, const std::string& where);
// The entry's pose by joint name: the root link's placement and every moving joint, coupled ones
// included (at the value their coupling gives).
JointGrasp EntryToJointGrasp(const HandModel& hand, const GraspEntry& entry);

}  // namespace geomatch
