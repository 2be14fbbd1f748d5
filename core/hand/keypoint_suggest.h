#pragma once
// A starting set of keypoints for a hand nobody has annotated yet, for a person to edit, judged
// at a closing pose (halfway from rest to the joint-limit corner that brings the fingertip links
// closest together), so the points face each other as they do when the hand grasps:
//   1. fingertips: on each link with geometry below which no link has geometry, the most distal
//      point whose normal faces the other fingertips (the pad, not its corner); ties go to the
//      point nearest the fingers' mid-plane, so mirror-image fingers get mirror-image points;
//   2. ordered left to right: by their coordinate along the principal spread of the tips across
//      the approach direction (palm centroid -> mean tip), signed so it agrees with the base
//      frame's +y (or +x when the spread is perpendicular to y);
//   3. the rest, until there are six: the palm point nearest the grasp centre, then the inner
//      points of the fingers' middle links (left to right), then the inner points of the tips,
//      then of the links above the middle ones, then palm points 1 cm either side of the palm
//      centre (across the closing direction), then the palm's extremes across the hand.
// Points are vertices of the hand cloud given (the network's graph), so they need no snapping.
// The palm centre the IK start needs is the palm point nearest the grasp centre.
#include "core/hand/hand_cloud.h"
#include "core/hand/keypoints.h"

namespace geomatch {

// `cloud` is the hand cloud sampled at the rest pose. Throws geomatch::Error if the hand has
// fewer than two fingertip links or too few surface points.
KeypointSet SuggestKeypoints(const HandModel& hand, const HandCloud& cloud);

// Index of the cloud vertex nearest to `p_world` given the cloud at the link transforms.
int NearestCloudVertex(const HandCloud& cloud, const std::vector<Eigen::Isometry3d>& T_world_links,
                       const Eigen::Vector3d& p_world);

}  // namespace geomatch
