#include "core/sim/ode_util.h"

#include <cstdarg>
#include <cstdio>
#include <mutex>

namespace geomatch::sim_detail {

Eigen::Isometry3d BodyPose(dBodyID body) {
  const dReal* p = dBodyGetPosition(body);
  const dReal* q = dBodyGetQuaternion(body);  // w, x, y, z
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return T;
}

void SetBodyPose(dBodyID body, const Eigen::Isometry3d& T) {
  dBodySetPosition(body, T.translation().x(), T.translation().y(), T.translation().z());
  const Eigen::Quaterniond q(T.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetQuaternion(body, dq);
}

// ODE's non-fatal messages, e.g. the direct solver's "LCP internal error, s <= 0" when it drops
// a degenerate contact row: the step still completes, and the blow-up check judges the outcome.
static void IgnoreOdeMessage(int, const char*, va_list) {}

// ODE's internal assertions (dxNormalize4 on a state that went non-finite inside a step) abort the
// process by default. Thrown instead, they end the test as blown up: the world is destroyed
// right after, whatever state the step left.
[[noreturn]] static void ThrowOdeFault(int, const char* format, va_list args) {
  char text[256];
  std::vsnprintf(text, sizeof text, format, args);
  throw OdeFault(text);
}

void EnsureOde() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&IgnoreOdeMessage);
    dSetDebugHandler(&ThrowOdeFault);
    dSetErrorHandler(&ThrowOdeFault);
  });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

double DriveValue(const DofDrive& d) {
  return d.start + (d.slider ? dJointGetSliderPosition(d.joint) : dJointGetHingeAngle(d.joint));
}

double DriveRate(const DofDrive& d) {
  return d.slider ? dJointGetSliderPositionRate(d.joint) : dJointGetHingeAngleRate(d.joint);
}

void SetMotor(const DofDrive& d, double speed, double effort) {
  if (d.slider) {
    dJointSetSliderParam(d.joint, dParamVel, speed);
    dJointSetSliderParam(d.joint, dParamFMax, effort);
  } else {
    dJointSetHingeParam(d.joint, dParamVel, speed);
    dJointSetHingeParam(d.joint, dParamFMax, effort);
  }
}

}  // namespace geomatch::sim_detail
