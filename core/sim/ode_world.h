#pragma once
// The ODE engine (core/sim internal; RunShakeTest in shake.cpp drives its worlds through
// MakeOdeWorld, core/sim/sim_world.h):
//   object  a free trimesh body with its centre of mass at the body origin;
//   hand    links merged across fixed joints into rigid bodies of options.link_mass (lighter
//           ones leave QuickStep unconverged); collision geometry: spheres sitting just inside
//           each link's surface (ODE's sphere-trimesh collider is its most robust one;
//           convex-trimesh needs libccd-free preprocessing and is less stable); the root held
//           kinematically at its pose; every DOF a hinge or slider driven like a PD through
//           ODE's implicit joint motors, which stays stable with light links;
//   step    each protocol step is options.substeps ODE steps; QuickStep, or ODE's direct
//           solver for hands with coupled joints.
#include "core/sim/sim_world.h"
