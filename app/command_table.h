#pragma once
// The commands that need the network and so run in geomatch-learn, the only program linked with
// LibTorch. `geomatch` hands them over (main.cpp) and lists them in its --help; geomatch-learn
// registers them with the same help (app/learn/). One table, read by both.
#include <string_view>

namespace geomatch::app {

struct LearnCommand {
  std::string_view name;    // as typed after `geomatch` ("train"; "dataset import" for a nested one)
  std::string_view learn;   // geomatch-learn's name for it
  std::string_view help;
  bool listed = true;       // false for an older name kept working
};

inline constexpr LearnCommand kLearnCommands[] = {
    {"train", "train", "train the GeoMatch network on a grasp data set (resumes --out/last.pt)"},
    {"predict", "predict", "contacts, IK poses (and shake tests) for a hand on an object with a trained model"},
    {"contact-metrics", "contact-metrics", "a model's contact-map metrics (P_F and AR ranks, top-1 errors) per hand"},
    {"evaluate", "contact-metrics", "old name of contact-metrics", false},
    {"learn-bench", "bench", "time a training step and inference at a preset"},
    {"dataset import", "dataset import", "make a data set from MultiDex's PyTorch pickles"},
    {"dataset export", "dataset export", "write kept grasps as MultiDex pickles"},
};

// The entry that argv[1] (and argv[2] for a nested name) names, or nullptr.
inline const LearnCommand* FindLearnCommand(int argc, char** argv) {
  for (const LearnCommand& c : kLearnCommands) {
    const size_t space = c.name.find(' ');
    if (space == std::string_view::npos) {
      if (argc > 1 && c.name == argv[1]) return &c;
    } else if (argc > 2 && c.name.substr(0, space) == argv[1] && c.name.substr(space + 1) == argv[2]) {
      return &c;
    }
  }
  return nullptr;
}

// The help of the listed entry `name` (empty if none).
inline std::string_view LearnHelp(std::string_view name) {
  for (const LearnCommand& c : kLearnCommands) {
    if (c.name == name && c.listed) return c.help;
  }
  return {};
}

}  // namespace geomatch::app
