// The main job's success-against-tries comparison: its settings, its counts and its report section.
#include "app/demo/demo_tries.h"

#include <algorithm>
#include <cstdio>

#include "app/cli_util.h"
#include "app/demo/demo.h"
#include "core/common/error.h"
#include "core/eval/grasp_eval.h"
#include "core/formats/grasps_file.h"
#include "core/sim/shake.h"
#include "render/plot.h"

namespace geomatch::app {

fs::path TriesCurve::ModelDir(const fs::path& out, size_t i) const {
  return i == 0 ? out / ("model" + model_tag) : out / ("model" + model_tag + "-seed" + std::to_string(seeds.at(i)));
}

std::string TriesCurve::TriesList() const {
  std::string list;
  for (size_t k : tries) list += (list.empty() ? "" : ",") + std::to_string(k);
  return list;
}

std::string ModelTag(const DemoArgs& a) {
  return a.train_per_object > 0 ? "-n" + std::to_string(a.train_per_object) : std::string();
}

TriesCurve MakeTriesCurve(const DemoArgs& a) {
  TriesCurve c;
  c.model_tag = ModelTag(a);
  if (a.ceiling < 0 || a.ceiling > 20) throw Error("--ceiling must be within 0..20");
  if (a.ceiling > 0 && a.tries.empty()) throw Error("--ceiling is part of the comparison: it needs --tries");
  if (a.tries.empty()) return c;
  c.ceiling = a.ceiling;
  c.tries = ParseTries(a.tries);
  if (a.seeds < 1 || a.seeds > 10) throw Error("--seeds must be within 1..10");
  constexpr uint64_t kFirstSeed = 42;  // the preset's seed: the main model is seeds[0]'s
  for (int s = 0; s < a.seeds; ++s) c.seeds.push_back(kFirstSeed + static_cast<uint64_t>(s));
  for (const std::string& p : SplitList(a.protocols)) {
    ParseProtocol(p);  // unknown names fail here, before any work
    if (std::find(c.protocols.begin(), c.protocols.end(), p) == c.protocols.end()) c.protocols.push_back(p);
  }
  if (c.protocols.empty()) throw Error("--protocols needs at least one of gendexgrasp, gravity");
  return c;
}

const std::vector<CurveMethod>& CurveMethods() {
  static const std::vector<CurveMethod> m = {
      {"geomatch", "GeoMatch"}, {"random", "random contacts + IK"}, {"approach", "approach and close"}};
  return m;
}

const CurveMethod kCeilingMethod = {"true-contacts", "true contacts + IK (a perfect predictor, 1 try)"};

void AddCurveReport(const std::vector<GraspEntry>& grasps, const fs::path& report, const std::vector<uint64_t>& seed_of,
                    const std::string& method, const std::string& protocol, CurveResults* results) {
  if (grasps.size() != seed_of.size()) throw Error("the comparison's grasps and their seeds differ in number");
  for (const GraspOutcome& o : ReadReport(report).grasps) {
    if (o.index < 0 || o.index >= static_cast<int>(grasps.size()) || !grasps[o.index].tries) {
      ThrowFileError(report, "grasp " + std::to_string(o.index) + " is not one of the comparison's best-of-k grasps");
    }
    const int k = *grasps[o.index].tries;
    for (const std::string& hand : {o.hand, std::string()}) {
      RateCount& c = results->by_hand[protocol][method][hand][k];
      c.successes += o.success;
      ++c.grasps;
    }
    RateCount& s = results->by_seed[protocol][method][seed_of[o.index]][k];
    s.successes += o.success;
    ++s.grasps;
  }
}

namespace {

std::string Cell(const RateCount& c) {
  if (c.grasps == 0) return "-";
  const RateInterval w = WilsonInterval(c.successes, c.grasps);
  char text[96];
  std::snprintf(text, sizeof text, "%.0f%% [%.0f, %.0f] (%d/%d)", 100.0 * c.successes / c.grasps, 100 * w.low, 100 * w.high,
                c.successes, c.grasps);
  return text;
}

double Rate(const RateCount& c) { return c.grasps ? static_cast<double>(c.successes) / c.grasps : 0; }

const RateCount& Find(const std::map<int, RateCount>& m, int k) {
  static const RateCount none;
  const auto it = m.find(k);
  return it == m.end() ? none : it->second;
}

// The curves of one hand (or all), one series per method, as PNG.
void WriteCurvePng(const fs::path& path, const std::string& title, const TriesCurve& curve,
                   const std::map<std::string, std::map<std::string, std::map<int, RateCount>>>& by_method,
                   const std::string& hand, int width, int height) {
  const Eigen::Vector4f colours[] = {
      {0.15f, 0.35f, 0.8f, 1}, {0.9f, 0.45f, 0.1f, 1}, {0.2f, 0.6f, 0.25f, 1}, {0.55f, 0.2f, 0.6f, 1}};
  std::vector<CurveMethod> methods = CurveMethods();
  if (by_method.count(kCeilingMethod.key)) methods.push_back({kCeilingMethod.key, "true contacts + IK (1 try)"});
  std::vector<render::PlotSeries> series;
  for (size_t m = 0; m < methods.size(); ++m) {
    render::PlotSeries s;
    s.name = methods[m].label;
    s.color = colours[m % 4];
    const auto method = by_method.find(methods[m].key);
    for (size_t k : curve.tries) {
      const RateCount& c = method == by_method.end() || !method->second.count(hand)
                               ? RateCount{}
                               : Find(method->second.at(hand), static_cast<int>(k));
      if (c.grasps == 0) continue;
      const RateInterval w = WilsonInterval(c.successes, c.grasps);
      s.x.push_back(static_cast<double>(k));
      s.y.push_back(100 * Rate(c));
      s.low.push_back(100 * w.low);
      s.high.push_back(100 * w.high);
    }
    series.push_back(std::move(s));
  }
  render::PlotAxes axes;
  axes.log2_x = true;
  axes.y_min = 0;
  axes.y_max = 100;
  fs::create_directories(path.parent_path());
  render::WritePng(path, render::LinePlot(series, title, "tries per grasp (% held, 95% Wilson intervals)", width, height, axes));
}

}  // namespace

void WriteCurveSection(const fs::path& out, const TriesCurve& curve, const CurveResults& results,
                       const std::vector<std::string>& hands, std::ostringstream& md, std::ostringstream& html) {
  if (!curve.enabled()) return;
  std::string seeds;
  for (uint64_t s : curve.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
  for (const std::string& protocol : curve.protocols) {
    const auto p = results.by_hand.find(protocol);
    if (p == results.by_hand.end()) continue;
    const std::string title = "Success against tries, " + protocol + " protocol";
    md << "## " << title << "\n\n"
       << "Each grasp is the best-touching of its first k tries (predict/baseline --tries " << curve.TriesList()
       << "): k AR chains for GeoMatch, k random contact sets through the same IK and touch choice, k approaches "
          "for approach and close. Training seeds (and the methods' sampling seeds): "
       << seeds << ". Cells: % held [95% Wilson interval] (held/grasps).\n\n| hand | method |";
    for (size_t k : curve.tries) md << " " << k << " |";
    md << "\n|---|---|";
    for (size_t i = 0; i < curve.tries.size(); ++i) md << "---|";
    md << "\n";
    std::vector<std::string> rows = hands;
    rows.push_back("");
    std::vector<CurveMethod> row_methods = CurveMethods();
    row_methods.push_back(kCeilingMethod);
    for (const std::string& hand : rows) {
      for (const CurveMethod& m : row_methods) {
        const auto method = p->second.find(m.key);
        if (method == p->second.end() || !method->second.count(hand)) continue;
        md << "| " << (hand.empty() ? "**all**" : hand) << " | " << m.label << " |";
        for (size_t k : curve.tries) md << " " << Cell(Find(method->second.at(hand), static_cast<int>(k))) << " |";
        md << "\n";
      }
    }
    // Per training seed, all hands pooled: how much of the spread the seed explains.
    md << "\nPer seed, all hands:\n\n| method | seed |";
    for (size_t k : curve.tries) md << " " << k << " |";
    md << "\n|---|---|";
    for (size_t i = 0; i < curve.tries.size(); ++i) md << "---|";
    md << "\n";
    for (const CurveMethod& m : CurveMethods()) {
      const auto per_seed = results.by_seed.at(protocol).find(m.key);
      if (per_seed == results.by_seed.at(protocol).end()) continue;
      for (const auto& [seed, counts] : per_seed->second) {
        md << "| " << m.label << " | " << seed << " |";
        for (size_t k : curve.tries) md << " " << Cell(Find(counts, static_cast<int>(k))) << " |";
        md << "\n";
      }
    }
    // The questions, answered from the counts (no verdict is assumed).
    const auto geo = p->second.find("geomatch"), rnd = p->second.find("random");
    if (geo != p->second.end() && rnd != p->second.end()) {
      md << "\nGeoMatch against random contacts + IK:\n\n";
      const int k1 = static_cast<int>(curve.tries.front());
      int ahead = 0, compared = 0;
      std::string per_hand;
      for (const std::string& h : hands) {
        if (!geo->second.count(h) || !rnd->second.count(h)) continue;
        const RateCount &g = Find(geo->second.at(h), k1), &r = Find(rnd->second.at(h), k1);
        ++compared;
        ahead += Rate(g) > Rate(r);
        per_hand += (per_hand.empty() ? "" : "; ") + h + " " + std::to_string(g.successes) + "/" + std::to_string(g.grasps) +
                    " vs " + std::to_string(r.successes) + "/" + std::to_string(r.grasps);
      }
      const RateCount &g_all = Find(geo->second.at(""), k1), &r_all = Find(rnd->second.at(""), k1);
      const RateInterval gi = WilsonInterval(g_all.successes, g_all.grasps), ri = WilsonInterval(r_all.successes, r_all.grasps);
      md << "- with " << k1 << " tr" << (k1 == 1 ? "y" : "ies") << " each: GeoMatch ahead on " << ahead << " of " << compared
         << " hands (" << per_hand << "); pooled " << Cell(g_all) << " vs " << Cell(r_all) << ": the intervals "
         << (gi.low > ri.high ? "do not overlap (GeoMatch ahead)"
             : ri.low > gi.high ? "do not overlap (GeoMatch behind)"
                                : "overlap")
         << ".\n";
      const auto truth = p->second.find(kCeilingMethod.key);
      if (k1 == 1 && truth != p->second.end() && truth->second.count("")) {
        md << "- the pose step's ceiling: " << curve.ceiling << " grasp(s) per hand and object that hold under this "
           << "protocol, their own contacts through the same pose step (baseline --method true-contacts), "
           << Cell(Find(truth->second.at(""), 1)) << " against random's " << Cell(r_all) << " at 1 try.\n";
      }
      for (size_t k : curve.tries) {
        if (!std::count(curve.tries.begin(), curve.tries.end(), 2 * k)) continue;
        const RateCount &g = Find(geo->second.at(""), static_cast<int>(k)), &r = Find(rnd->second.at(""), static_cast<int>(2 * k));
        md << "- GeoMatch with " << k << " against random with " << 2 * k << ": " << Cell(g) << " vs " << Cell(r) << " ("
           << (Rate(g) >= Rate(r) ? "matches or beats" : "behind") << ").\n";
      }
    }
    const std::string png = "tries/" + protocol + ".png";
    WriteCurvePng(out / png, title + ", all hands", curve, p->second, "", 800, 500);
    md << "\n![" << title << "](" << png << ")\n\n";
    html << "<h2>" << title << "</h2><img src='" << png << "'><br>";
    for (const std::string& h : hands) {
      const std::string hand_png = "tries/" + protocol + "-" + h + ".png";
      WriteCurvePng(out / hand_png, h + " (" + protocol + ")", curve, p->second, h, 560, 360);
      md << "![" << h << "](" << hand_png << ") ";
      html << "<img src='" << hand_png << "' style='max-width:32%'>";
    }
    md << "\n\n";
    html << "<p>Table: report.md</p>";
  }
}

}  // namespace geomatch::app
