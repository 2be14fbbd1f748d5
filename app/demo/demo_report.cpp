// The main job's report: report.md and index.html with the success tables, per-object results,
// the loss curve and the grasp snapshots.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "app/cli_util.h"
#include "app/demo/demo.h"
#include "core/common/atomic_file.h"

namespace geomatch::app {
namespace {

// One table per experiment: Table 1 (GeoMatch and the baselines), then each experiment's
// columns beside plain GeoMatch, in Markdown and HTML.
void WriteTables(const Plan& plan, const std::vector<MethodResult>& methods, std::ostringstream& md,
                 std::ostringstream& tables_html) {
  std::vector<std::string> groups = {""};
  for (const auto& m : methods) {
    if (std::find(groups.begin(), groups.end(), m.group) == groups.end()) groups.push_back(m.group);
  }
  for (const std::string& group : groups) {
    std::vector<const MethodResult*> columns;
    for (const auto& m : methods) {
      if (m.group == group || (&m == &methods[0] && !group.empty())) columns.push_back(&m);
    }
    const std::string title = group.empty() ? "Success on held-out objects" : group;
    md << "## " << title << "\n\n| hand |";
    tables_html << "<h2>" << title << "</h2><table><tr><th>hand</th>";
    for (const auto* m : columns) {
      md << " " << m->label << " |";
      tables_html << "<th>" << m->label << "</th>";
    }
    md << "\n|---|";
    for (size_t i = 0; i < columns.size(); ++i) md << "---|";
    md << "\n";
    tables_html << "</tr>";
    for (const std::string& h : plan.hands) {
      md << "| " << h << " |";
      tables_html << "<tr><td>" << h << "</td>";
      for (const auto* m : columns) {
        const auto it = m->per_hand.find(h);
        const std::string cell = it == m->per_hand.end() ? "-" : Percent(it->second.successes, it->second.grasps);
        md << " " << cell << " |";
        tables_html << "<td>" << cell << "</td>";
      }
      md << "\n";
      tables_html << "</tr>";
    }
    md << "| **all** |";
    tables_html << "<tr><th>all</th>";
    for (const auto* m : columns) {
      md << " **" << Percent(m->successes, m->grasps) << "** |";
      tables_html << "<th>" << Percent(m->successes, m->grasps) << "</th>";
    }
    md << "\n\n";
    tables_html << "</tr></table>";
  }
}

}  // namespace

MethodResult Summary(const std::string& label, const fs::path& report) {
  MethodResult m;
  m.label = label;
  const auto outcomes = ReadReport(report).grasps;
  m.per_hand = Summarise(outcomes);
  for (const auto& o : outcomes) {
    ++m.grasps;
    m.successes += o.success;
  }
  return m;
}

std::string Percent(int a, int b) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << (b ? 100.0 * a / b : 0.0) << "% (" << a << "/" << b << ")";
  return s.str();
}

void WriteReport(const fs::path& out, const Plan& plan, const std::vector<MethodResult>& methods,
                 const std::vector<Snapshot>& snaps, const std::map<std::string, double>& seconds, double total,
                 const TriesCurve& curve, const CurveResults& curve_results) {
  std::ostringstream md, html;
  md << "# GeoMatch main job\n\n"
     << "Hands: " << plan.hands.size() << "; ";
  if (plan.dataset.empty()) {
    md << "training objects: " << plan.train.size() << " (" << plan.per_object << " synthesised grasps each per hand";
    if (plan.keypoint_radius > 0) md << ", contacts within " << 1000 * plan.keypoint_radius << " mm of a keypoint";
    md << ")";
  } else {
    md << "trained on the existing data set " << plan.dataset;
  }
  md << "; held-out objects: ";
  for (size_t i = 0; i < plan.test.size(); ++i) md << (i ? ", " : "") << ObjectKey(plan.test[i]);
  md << ". " << plan.grasps << " grasps per hand, object and method (GeoMatch: keypoint 0 at ranks " << plan.ranks
     << " of P_F). Success = the object held through the six pushes of the shake test (docs/PROTOCOL.md).";
  if (plan.sampled_first) md << " In the comparison against tries every GeoMatch try is a sampled chain (predict --first-chain sampled).";
  if (plan.spread > 0) {
    md << " In the comparison against tries GeoMatch's AR steps are scored with a one-sidedness weight of "
       << plan.spread << " (predict --spread).";
  }
  md << "\n\n";
  std::ostringstream tables_html;
  WriteTables(plan, methods, md, tables_html);
  WriteCurveSection(out, curve, curve_results, plan.hands, md, tables_html);
  md << "## Per object (GeoMatch)\n\n| hand | object | held |\n|---|---|---|\n";
  for (const auto& [hand, s] : methods[0].per_hand) {
    for (const auto& [object, c] : s.per_object) md << "| " << hand << " | " << ObjectKey(object) << " | " << c.first << "/" << c.second << " |\n";
  }
  md << "\n## Training\n\n![loss curve](model/loss.png)\n\n## GeoMatch grasps\n\n"
     << "Each row: the grasp from keypoint 0's top-ranked vertex (hand, object and the six "
        "keypoints), and the contact likelihood P_F of keypoint 0 on the object cloud.\n\n";
  for (const Snapshot& s : snaps) {
    md << "### " << s.hand << " on " << s.object << "\n\n![grasp](" << s.grasp_png << ") ![P_F keypoint 0](" << s.heatmap_png
       << ")\n\n";
  }
  md << "## Time\n\n| step (all of its kind) | seconds |\n|---|---|\n";
  for (const auto& [step, t] : seconds) md << "| " << step << " | " << std::lround(t) << " |\n";
  md << "| total | " << std::lround(total) << " |\n";
  WriteTextAtomically(out / "report.md", md.str());

  html << "<!doctype html><html><head><meta charset='utf-8'><title>GeoMatch main job</title><style>"
       << "body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse}"
       << "td,th{border:1px solid #ccc;padding:4px 10px}img{max-width:49%}</style></head><body>"
       << "<h1>GeoMatch main job</h1>" << tables_html.str();
  html << "<h2>Training</h2><img src='model/loss.png'><h2>GeoMatch grasps</h2>";
  for (const Snapshot& s : snaps) {
    html << "<h3>" << s.hand << " on " << s.object << "</h3><img src='" << s.grasp_png << "'><img src='" << s.heatmap_png
         << "'>";
  }
  html << "<p>Full tables: <a href='report.md'>report.md</a>; logs in <code>logs/</code>.</p></body></html>\n";
  WriteTextAtomically(out / "index.html", html.str());
}

}  // namespace geomatch::app
