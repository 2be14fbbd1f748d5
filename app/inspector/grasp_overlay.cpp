#include "app/inspector/grasp_overlay.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "render/text.h"

namespace geomatch::app {
namespace {

constexpr int kSegments = 16;

// A unit solid of revolution about +z: rings of (radius, z), joined into a triangle strip each;
// a ring of radius 0 is a single point (a cap's centre or an apex).
std::shared_ptr<const render::MeshGeometry> Revolve(const std::vector<std::pair<float, float>>& rings) {
  auto g = std::make_shared<render::MeshGeometry>();
  std::vector<uint32_t> first;
  for (const auto& [r, z] : rings) {
    first.push_back(static_cast<uint32_t>(g->positions.size() / 3));
    for (int i = 0; i < kSegments; ++i) {
      const float a = 2 * static_cast<float>(M_PI) * i / kSegments;
      g->positions.insert(g->positions.end(), {r * std::cos(a), r * std::sin(a), z});
    }
  }
  for (size_t k = 0; k + 1 < rings.size(); ++k) {
    for (uint32_t i = 0; i < kSegments; ++i) {
      const uint32_t j = (i + 1) % kSegments;
      const uint32_t a = first[k] + i, b = first[k] + j, c = first[k + 1] + i, d = first[k + 1] + j;
      g->indices.insert(g->indices.end(), {a, b, d, a, d, c});
    }
  }
  return g;
}

const std::shared_ptr<const render::MeshGeometry>& UnitShaft() {
  static const auto g = Revolve({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  return g;
}
const std::shared_ptr<const render::MeshGeometry>& UnitHead() {  // base at z = 0, apex at z = 1
  static const auto g = Revolve({{0, 0}, {1, 0}, {0, 1}});
  return g;
}
const std::shared_ptr<const render::MeshGeometry>& UnitOpenCone() {  // apex at 0, rim at z = 1
  static const auto g = Revolve({{0, 0}, {1, 1}});
  return g;
}

// Places a unit solid along `axis` from `base`: radius `r` across, `length` along.
void Place(render::Scene& scene, const std::shared_ptr<const render::MeshGeometry>& geometry, const Eigen::Vector3f& base,
           const Eigen::Vector3f& axis, float r, float length, const Eigen::Vector4f& color) {
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.translate(base);
  T.rotate(Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), axis.normalized()));
  T.scale(Eigen::Vector3f(r, r, length));
  render::MeshDraw draw;
  draw.geometry = geometry;
  draw.model = T.matrix();
  draw.color = color;
  scene.meshes.push_back(draw);
}

double RoundUp125(double value) {
  const double decade = std::pow(10.0, std::floor(std::log10(value)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= value * (1 - 1e-9)) return m * decade;
  }
  return 10 * decade;
}

const Eigen::Vector4f kContactColor(0.98f, 0.55f, 0.05f, 1), kNormalColor(0.1f, 0.55f, 0.2f, 1);
const Eigen::Vector4f kForceColor(0.85f, 0.1f, 0.1f, 1), kConeColor(0.2f, 0.5f, 0.95f, 0.28f);
const Eigen::Vector4f kCutForceColor(0.4f, 0.02f, 0.05f, 1);
constexpr float kMaxArrow = 0.25f;  // of the overlays' size: longer force arrows are cut
const Eigen::Vector4f kSettleColor(0.45f, 0.45f, 0.5f, 1), kInk(0.08f, 0.08f, 0.1f, 1);

// Returns, in `cut`, how many force arrows were too long to draw to scale.
void AddContacts(render::Scene& scene, const ShakeFrame& frame, const Recording& rec, const PhysicsOverlays& show,
                 double newtons_per_cm, float size, int* cut) {
  render::LineSetDraw normals;
  normals.color = kNormalColor;
  const float cone_half_angle = std::atan(static_cast<float>(rec.options.friction));
  for (const FrameContact& c : frame.contacts) {
    const Eigen::Vector3f p = c.point.cast<float>(), n = c.normal.cast<float>().normalized();
    if (show.contacts) {
      // A marker, so that its outline shows where the finger covers it.
      render::MarkerDraw m;
      m.position = p;
      m.color = kContactColor;
      m.radius = 0.006f * size;
      m.outline_hidden = true;
      scene.markers.push_back(m);
      normals.points.push_back(p);
      normals.points.push_back(p + 0.06f * size * n);
    }
    const float length = static_cast<float>(0.01 * c.force.norm() / newtons_per_cm);  // m of arrow
    if (show.forces && length > 1e-3f * size) {
      // From the contact into the object, as the hand pushes it (the finger would hide an arrow
      // that ends there); a force too strong to draw to scale is cut, in a darker red.
      const float shown = std::min(length, kMaxArrow * size);
      AddArrow(scene, p, p + shown * c.force.cast<float>().normalized(), 0.0035f * size,
               shown < length ? kCutForceColor : kForceColor);
      *cut += shown < length;
    }
    if (show.cones) AddCone(scene, p, n, cone_half_angle, 0.07f * size, kConeColor);
  }
  if (!normals.points.empty()) scene.lines.push_back(std::move(normals));
}

// The object's centre over each push (or trial), and over the settle before them; a blow-up's
// flight is cut where it leaves a few object radii of its start.
void AddTrails(render::Scene& scene, const Recording& rec, float size) {
  const ShakeResult& r = rec.result;
  const double reach = 4 * std::max(rec.object_radius, 0.01);
  const Eigen::Vector3d start = r.frames.front().object * rec.centre_of_mass;
  // Gravity trials restart from the grasp: each trail after the first starts at frame 0's centre.
  auto trail = [&](size_t from, size_t to, const Eigen::Vector4f& color, bool from_grasp) {
    render::LineSetDraw line;
    line.color = color;
    render::PointSetDraw dots;
    std::optional<Eigen::Vector3d> last;
    if (from_grasp) last = start;
    for (size_t i = from; i < to; ++i) {
      const Eigen::Vector3d p = r.frames[i].object * rec.centre_of_mass;
      if ((p - start).norm() > reach) break;
      if (last) {
        line.points.push_back(last->cast<float>());
        line.points.push_back(p.cast<float>());
        dots.positions.push_back(p.cast<float>());  // a line one pixel wide is easily lost
      }
      last = p;
    }
    if (line.points.empty()) return;
    dots.color = color;
    dots.radius = 0.0018f * size;
    render::PointSetDraw end;  // a larger dot where the window ended
    end.positions.push_back(line.points.back());
    end.color = color;
    end.radius = 0.004f * size;
    scene.points.push_back(std::move(dots));
    scene.points.push_back(std::move(end));
    scene.lines.push_back(std::move(line));
  };
  const bool gravity = rec.options.protocol == Protocol::kGravity;
  if (!gravity) trail(0, std::min<size_t>(r.frames.size(), rec.options.settle_steps + 1), kSettleColor, false);
  for (int k = 0; k < 6; ++k) {
    const auto [from, to] = PhaseFrames(r, rec.options, k);
    trail(from, to, TrailColor(k), gravity && k > 0);
  }
  if (r.lost_at >= 0) {
    const auto [from, to] = PhaseFrames(r, rec.options, r.lost_at);
    if (from < to) {
      render::MarkerDraw m;
      m.position = (r.frames[to - 1].object * rec.centre_of_mass).cast<float>();
      m.color = TrailColor(r.lost_at);
      m.radius = 0.008f * size;
      char text[64];
      std::snprintf(text, sizeof text, "lost: %s %.1f cm", kPushNames[r.lost_at], 100 * r.displacement[r.lost_at]);
      m.label = text;
      m.outline_hidden = true;
      scene.markers.push_back(m);
    }
  }
}

// The hand points inside the object at the start, coloured by their depth then, each where its
// link has it at the frame shown; the deepest one marked.
void AddPenetration(render::Scene& scene, const Recording& rec, const ShakeFrame& frame, float size) {
  if (rec.penetration.empty()) return;
  const bool ride = rec.penetration_link.size() == rec.penetration.size();
  auto place = [&](size_t i) {
    return ride ? Eigen::Vector3d(frame.links[rec.penetration_link[i]] * rec.penetration_local[i])
                : rec.penetration[i].point;
  };
  render::PointSetDraw points;
  points.radius = 0.004f * size;
  float deepest = 0;
  size_t deepest_at = 0;
  for (size_t i = 0; i < rec.penetration.size(); ++i) {
    points.positions.push_back(place(i).cast<float>());
    points.scalars.push_back(static_cast<float>(1000 * rec.penetration[i].depth));
    if (points.scalars.back() > deepest) deepest = points.scalars.back(), deepest_at = i;
  }
  points.scalar_min = 0;
  points.scalar_max = std::max(deepest, 0.1f);
  scene.colorbar = render::ColorBarDraw{"inside at start (mm)", render::Colormap::kViridis, 0, points.scalar_max};
  render::MarkerDraw m;
  m.position = points.positions[deepest_at];
  scene.points.push_back(std::move(points));
  m.color = Eigen::Vector4f(0.6f, 0.1f, 0.6f, 1);
  m.radius = 0.007f * size;
  char text[48];
  std::snprintf(text, sizeof text, "deepest %.1f mm", 1000 * rec.result.initial_penetration);
  m.label = text;
  m.outline_hidden = true;
  scene.markers.push_back(m);
}

}  // namespace

float OverlaySize(const TriMesh& object, float scene_size) {
  const Eigen::Vector3d extent = object.vertices.colwise().maxCoeff() - object.vertices.colwise().minCoeff();
  return std::min(scene_size, static_cast<float>(3 * extent.norm()));
}

Eigen::Vector4f TrailColor(int k) {
  static const Eigen::Vector4f kColors[6] = {{0.84f, 0.15f, 0.16f, 1}, {0.96f, 0.5f, 0.05f, 1},
                                             {0.1f, 0.6f, 0.15f, 1},   {0.55f, 0.75f, 0.1f, 1},
                                             {0.12f, 0.4f, 0.8f, 1},   {0.55f, 0.35f, 0.75f, 1}};
  return kColors[std::clamp(k, 0, 5)];
}

double ForceScale(const ShakeResult& result, double target_cm) {
  std::vector<double> forces;
  for (const ShakeFrame& f : result.frames) {
    for (const FrameContact& c : f.contacts) {
      if (c.force.norm() > 0 && c.force.allFinite()) forces.push_back(c.force.norm());
    }
  }
  if (forces.empty()) return 1;
  // The median: settling transients and blow-ups would shrink every other arrow to nothing.
  std::nth_element(forces.begin(), forces.begin() + forces.size() / 2, forces.end());
  return RoundUp125(forces[forces.size() / 2] / target_cm);
}

void AddArrow(render::Scene& scene, const Eigen::Vector3f& tail, const Eigen::Vector3f& tip, float radius,
              const Eigen::Vector4f& color) {
  const Eigen::Vector3f d = tip - tail;
  const float length = d.norm();
  if (length <= 0) return;
  const float head = std::min(0.45f * length, 5 * radius);
  Place(scene, UnitShaft(), tail, d, radius, length - head, color);
  Place(scene, UnitHead(), tail + (length - head) / length * d, d, 2.4f * radius, head, color);
}

void AddCone(render::Scene& scene, const Eigen::Vector3f& apex, const Eigen::Vector3f& axis, float half_angle, float slant,
             const Eigen::Vector4f& color) {
  Place(scene, UnitOpenCone(), apex, axis, slant * std::sin(half_angle), slant * std::cos(half_angle), color);
}

void AddPhysicsOverlays(render::Scene& scene, const Recording& rec, double t, const PhysicsOverlays& show,
                        double newtons_per_cm, float size, float legend_y) {
  if (rec.result.frames.empty()) return;
  const ShakeFrame& frame = FrameAt(rec.result, t);
  int cut = 0;
  AddContacts(scene, frame, rec, show, newtons_per_cm, size, &cut);
  if (show.trails) AddTrails(scene, rec, size);
  if (show.penetration) AddPenetration(scene, rec, frame, size);
  // The legend: one line per overlay shown, in its colour.
  float y = legend_y;
  auto line = [&](const std::string& text, const Eigen::Vector4f& color, float x = 12) {
    scene.texts.push_back({text, {x, y}, color, 2});
    return x + render::TextWidth(text, 2);
  };
  char text[160];
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (const FrameContact& c : frame.contacts) total += c.force;
  if (show.contacts || show.forces) {
    std::snprintf(text, sizeof text, "contacts: %zu, net force %.2f N", frame.contacts.size(), total.norm());
    line(text, kInk);
    y += 20;
  }
  if (show.forces) {
    std::snprintf(text, sizeof text, "force arrows: 1 cm = %g N", newtons_per_cm);
    const float x = line(text, kForceColor);
    if (cut > 0) line(" (" + std::to_string(cut) + " cut: dark)", kCutForceColor, x);
    y += 20;
  }
  if (show.cones) {
    std::snprintf(text, sizeof text, "friction cones: mu = %g", rec.options.friction);
    line(text, Eigen::Vector4f(0.15f, 0.4f, 0.85f, 1));
    y += 20;
  }
  if (show.trails) {
    float x = line("trails:", kInk) + 8;
    if (rec.options.protocol != Protocol::kGravity) x = line("settle", kSettleColor, x) + 8;
    for (int k = 0; k < 6; ++k) x = line(kPushNames[k], TrailColor(k), x) + 8;
  }
}

}  // namespace geomatch::app
