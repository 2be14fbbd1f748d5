#include "app/hand_info_parts.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <deque>
#include <iostream>
#include <map>
#include <sstream>

#include "app/hand_sweep.h"
#include "core/hand/kinematics.h"
#include "core/hand/linkage_check.h"

namespace geomatch::app {
namespace {

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << 1000 * m << " mm";
  return s.str();
}

std::string PairName(const HandModel& hand, int a, int b) {
  return hand.links()[a].name + " / " + hand.links()[b].name;
}

constexpr CollisionReason kDisabled[] = {CollisionReason::kAdjacent, CollisionReason::kDefault,
                                         CollisionReason::kAlways, CollisionReason::kNever,
                                         CollisionReason::kUser};

}  // namespace

std::string* AddCollisionsOption(CLI::App* command) {
  static std::deque<std::string> storage;  // one slot per subcommand, alive for the process
  std::string* file = &storage.emplace_back();
  command
      ->add_option("--collisions", *file,
                   "SRDF (or a file of its <disable_collisions>/<enable_collisions>) that "
                   "overrides the hand's self-collision matrix (docs/FORMATS.md)")
      ->check(CLI::ExistingFile);
  return file;
}

nlohmann::json CollisionMatrixJson(const HandModel& hand, const CollisionMatrix& matrix) {
  nlohmann::json disabled = nlohmann::json::object();
  for (const CollisionReason r : kDisabled)
    disabled[CollisionReasonName(r)] = nlohmann::json::array();
  nlohmann::json checked = nlohmann::json::array(), pairs = nlohmann::json::array();
  for (const CollisionPair& p : matrix.pairs) {
    const nlohmann::json names = {hand.links()[p.a].name, hand.links()[p.b].name};
    (p.reason == CollisionReason::kChecked ? checked : disabled[CollisionReasonName(p.reason)])
        .push_back(names);
    nlohmann::json entry = {{"link1", names[0]},
                            {"link2", names[1]},
                            {"reason", CollisionReasonName(p.reason)},
                            {"fraction", p.fraction}};
    if (!p.note.empty()) entry["note"] = p.note;
    pairs.push_back(entry);
  }
  nlohmann::json j = {{"hash", matrix.Hash(hand)},
                      {"samples", matrix.samples},
                      {"last_change", matrix.last_change},
                      {"stable", matrix.stable},
                      {"checked", checked},
                      {"disabled", disabled},
                      {"pairs", pairs}};
  if (!matrix.override_file.empty()) j["override"] = matrix.override_file;
  return j;
}

void PrintCollisionMatrix(const HandModel& hand, const CollisionMatrix& matrix) {
  std::cout << "  self-collision matrix (" << matrix.samples << " joint-space samples, "
            << (matrix.stable ? "stable: no pair changed class after sample " +
                                    std::to_string(matrix.last_change)
                              : "NOT stable: a pair changed class at sample " +
                                    std::to_string(matrix.last_change))
            << (matrix.from_cache ? "; cached" : "")
            << "): " << matrix.Count(CollisionReason::kChecked) << " pairs checked, "
            << matrix.pairs.size() - matrix.Count(CollisionReason::kChecked) << " disabled, hash "
            << matrix.Hash(hand) << "\n";
  if (!matrix.override_file.empty())
    std::cout << "    overridden by " << matrix.override_file << "\n";
  for (const CollisionReason r : kDisabled) {
    std::vector<std::string> items;
    for (const CollisionPair& p : matrix.pairs) {
      if (p.reason != r) continue;
      std::string item = PairName(hand, p.a, p.b);
      if (r == CollisionReason::kAlways)
        item += " (" + std::to_string(std::lround(100 * p.fraction)) + "%)";
      if (!p.note.empty()) item += " (" + p.note + ")";
      items.push_back(item);
    }
    if (items.empty()) continue;
    // Wrapped at 100 columns.
    std::string line =
        "    " + std::string(CollisionReasonName(r)) + " (" + std::to_string(items.size()) + "):";
    for (size_t i = 0; i < items.size(); ++i) {
      const std::string item = " " + items[i] + (i + 1 < items.size() ? "," : "");
      if (line.size() + item.size() > 100) {
        std::cout << line << "\n";
        line = "      ";
      }
      line += item;
    }
    std::cout << line << "\n";
  }
}

void WriteSweep(const HandModel& hand, const HandCheck& check, const CollisionMatrix& matrix,
                const std::filesystem::path& png) {
  const HandCollision spheres = MakeSelfCollisionSpheres(hand);
  const std::vector<Eigen::VectorXd> poses = ClosingSweep(hand, kSweepPoses);
  std::vector<SweepPanel> panels;
  for (size_t i = 0; i < poses.size(); ++i) {
    SweepPanel p;
    p.joints = poses[i];
    const int percent = static_cast<int>(std::lround(100.0 * i / (poses.size() - 1)));
    p.title = percent == 0     ? "lower limits"
              : percent == 100 ? "upper limits"
                               : "lower + " + std::to_string(percent) + "%";
    if (check.aperture_links.first >= 0) {
      p.notes.push_back("aperture " + Mm(LinkGapAt(hand, check.aperture_links.first,
                                                   check.aperture_links.second, p.joints)));
    }
    const auto T = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), p.joints));
    p.red_links.assign(hand.links().size(), false);
    const std::vector<PairOverlap> overlaps = CollidingPairs(spheres, matrix, T);
    for (size_t k = 0; k < overlaps.size(); ++k) {
      const PairOverlap& o = overlaps[k];
      if (k < 2) {
        p.alerts.push_back("overlap " + Mm(o.overlap) +
                           (k == 1 && overlaps.size() > 2
                                ? " (+" + std::to_string(overlaps.size() - 2) + " more)"
                                : "") +
                           ":");
        p.alerts.push_back("  " + hand.links()[o.a].name + " / " + hand.links()[o.b].name);
      }
      p.red_links[o.a] = p.red_links[o.b] = true;
    }
    for (const LinkageGap& g : check.linkages) {
      if (g.max_gap <= kLinkageTear) continue;
      const double gap = LinkGapAt(hand, g.a, g.b, p.joints);
      if (gap <= kLinkageTear) continue;
      p.alerts.push_back("linkage torn " + Mm(gap) + ":");
      p.alerts.push_back("  " + hand.links()[g.a].name + " / " + hand.links()[g.b].name);
      p.red_links[g.a] = p.red_links[g.b] = true;
    }
    panels.push_back(std::move(p));
  }
  render::WritePng(png, DrawSweep(hand, panels, 320, 280));
}

}  // namespace geomatch::app
