#pragma once
// DexGraspNet's grasps: per object a pickled NumPy list of dicts whose 'qpos' names the Shadow
// hand's pose joint by joint. Python unpickles them (geomatch.import_dexgraspnet); this maps one
// qpos onto the data set's shadowhand as a joint-name grasp (core/formats/joint_grasps_file.h).
//
//   'WRJTx', 'WRJTy', 'WRJTz'   the palm's translation (m)
//   'WRJRx', 'WRJRy', 'WRJRz'   the palm's rotation, Euler angles on static axes x, y, z
//                               (transforms3d's euler2mat 'sxyz': R = Rz(rz) Ry(ry) Rx(rx))
//   'robot0:FFJ3' ... 'robot0:THJ0'   22 finger joints (rad)
// DexGraspNet's hand (its MJCF) starts at the palm and numbers each finger's joints from 0 at the
// tip; the data set's URDF starts at the forearm, with the wrist (WRJ2, WRJ1) before the palm,
// and numbers from 1. The mapping (docs/FORMATS.md, "DexGraspNet grasps"):
//   robot0:<F>J<k> -> <F>J<k+1> for F in FF, MF, RF, LF, TH (robot0:LFJ4 -> LFJ5, robot0:THJ0 ->
//   THJ1) sign flipped where the URDF's axis points the other way: FFJ4, MFJ4, THJ2, THJ1 WRJ2 =
//   WRJ1 = 0 (DexGraspNet has no wrist), the base placed at the URDF's "palm" link.
#include <map>
#include <string>

#include "core/formats/joint_grasps_file.h"

namespace geomatch {

// The palm link of the data set's shadowhand, which DexGraspNet's root translation and rotation
// place.
inline constexpr const char* kDexGraspNetBaseLink = "palm";

// Throws geomatch::Error "<where>: ..." for a missing or unknown key or a non-finite value.
JointGrasp DexGraspNetToJointGrasp(const std::map<std::string, double>& qpos,
                                   const std::string& object, const std::string& where);

// R = Rz(rz) Ry(ry) Rx(rx): transforms3d's euler2mat(rx, ry, rz, 'sxyz').
Eigen::Matrix3d EulerStaticXyz(double rx, double ry, double rz);

}  // namespace geomatch
