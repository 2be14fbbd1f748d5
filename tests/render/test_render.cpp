// Renderer tests on the offscreen OSMesa context: golden images (tolerance compare), not-blank
// checks, the driver really being Mesa's, camera fitting, and the five data-set hands at rest.
// Regenerate the golden images after an intended change of the pictures:
//   GEOMATCH_UPDATE_GOLDEN=1 build/tests/test_render --gtest_filter='Golden*'
// Set GEOMATCH_RENDER_OUT=DIR to keep every picture the tests make, for looking at them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "scene/scene_builder.h"
#include "core/common/error.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/keypoints.h"
#include "core/hand/kinematics.h"
#include "render/camera.h"
#include "render/label_layout.h"
#include "render/plot.h"
#include "render/renderer.h"
#include "tests/render/osmesa_suite.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using render::Image;

std::filesystem::path GoldenDir() { return std::filesystem::path(GEOMATCH_SOURCE_DIR) / "tests" / "golden"; }

void Keep(const Image& image, const std::string& name) {
  if (const char* dir = std::getenv("GEOMATCH_RENDER_OUT"); dir && *dir) {
    std::filesystem::create_directories(dir);
    render::WritePng(std::filesystem::path(dir) / (name + ".png"), image);
  }
}

class RenderTest : public render_test::OsMesaSuite {
 protected:
  static Image Shoot(render::Scene scene, const std::string& view, int w = 480, int h = 360) {
    render::OrbitCamera camera;
    camera.SetView(view);
    camera.Fit(render::SceneBounds(scene), float(w) / float(h));
    scene.camera = camera.ToCamera();
    return renderer_->Render(scene, w, h);
  }
};

render::Scene GripperWithKeypoints() {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const auto T = LinkTransforms(hand, RestPose(hand));
  render::Scene scene;
  app::HandDrawable(hand).Draw(scene, T);
  KeypointSet set;
  for (const char* link : {"a_distal", "b_distal", "c_distal", "a_proximal", "b_proximal", "c_proximal"}) {
    set.keypoints.push_back({link, Eigen::Vector3d(-0.008, 0, 0.03)});
  }
  app::AddKeypointMarkers(scene, KeypointPositions(hand, set, T), 0.004f);
  return scene;
}

// The bundled sphere and a field over 2048 of its surface samples: their height z.
struct SphereField {
  TriMesh sphere = LoadMesh(ResolveObject("sphere", std::nullopt));
  PointCloud cloud = SampleSurface(sphere, 2048, 0).cloud;
  std::vector<float> z;
  SphereField() {
    for (int i = 0; i < cloud.Size(); ++i) z.push_back(static_cast<float>(cloud.points(i, 2)));
  }
};

render::Scene SphereHeatmap() {
  const SphereField f;
  render::Scene scene;
  app::AddObject(scene, app::ToGeometry(f.sphere));
  app::AddHeatmap(scene, f.cloud.points, f.z, render::Colormap::kViridis, "z (m)", 0.0015f);
  return scene;
}

// The same field painted on the sphere's surface (interpolated at its refined mesh's vertices).
render::Scene SpherePainted() {
  const SphereField f;
  render::Scene scene;
  app::AddPaintedObject(scene, app::PaintedGeometry(f.sphere, f.cloud.points, f.z, render::Colormap::kViridis), f.z,
                        render::Colormap::kViridis, "z (m)");
  return scene;
}

// Along the middle column of the object's silhouette: the colour near its top and near its bottom.
std::pair<const uint8_t*, const uint8_t*> TopAndBottom(const Image& image) {
  const int x = image.width / 2 - 40;
  const uint8_t* bg = image.Pixel(2, 2);
  auto is_background = [&](int y) {
    const uint8_t* p = image.Pixel(x, y);
    return std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) < 24;
  };
  // The fitted sphere is centred in the picture (the grid below it is not background either).
  int top = 0;
  while (top < image.height && is_background(top)) ++top;
  const int bottom = image.height - 1 - top;
  EXPECT_LT(top + 20, bottom);
  return {image.Pixel(x, top + 6), image.Pixel(x, bottom - 6)};
}

void ExpectMatchesGolden(const Image& image, const std::string& name) {
  Keep(image, name);
  const auto path = GoldenDir() / (name + ".png");
  if (const char* update = std::getenv("GEOMATCH_UPDATE_GOLDEN"); update && std::string(update) == "1") {
    render::WritePng(path, image);
    GTEST_SKIP() << "golden image rewritten: " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing; see the header of this file";
  const Image golden = render::ReadPng(path);
  const double within = render::FractionWithin(image, golden, 2);
  EXPECT_GE(within, 0.99) << name << ": only " << within * 100 << "% of channel values within 2";
}

// Fraction of pixels that differ from the background colour.
double Coverage(const Image& image) {
  const uint8_t* bg = image.Pixel(0, image.height - 1);
  size_t differ = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.Pixel(x, y);
      differ += std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 24;
    }
  }
  return double(differ) / (double(image.width) * image.height);
}

TEST_F(RenderTest, ContextIsOsMesaOnMesa) {
  EXPECT_EQ(context_->Name(), "osmesa");
  EXPECT_TRUE(context_->Headless());
  const std::string driver = renderer_->DriverInfo();
  EXPECT_NE(driver.find("Mesa"), std::string::npos) << driver;
  EXPECT_NE(driver.find("Core Profile"), std::string::npos) << driver;
  EXPECT_GE(renderer_->Samples(), 2) << "multisampling unavailable";
}

TEST_F(RenderTest, GoldenGripperAtRestWithKeypoints) {
  const Image image = Shoot(GripperWithKeypoints(), "iso");
  EXPECT_GT(render::DistinctColors(image), 200);
  EXPECT_GT(Coverage(image), 0.05);
  ExpectMatchesGolden(image, "gripper3_rest_keypoints");
}

TEST_F(RenderTest, GoldenSphereHeatmap) {
  const Image image = Shoot(SphereHeatmap(), "front");
  EXPECT_GT(render::DistinctColors(image), 200);
  // The top of the sphere is yellow (high z), the bottom purple (low z), as viridis says.
  const auto [high, low] = TopAndBottom(image);
  EXPECT_GT(high[1], low[1] + 60) << "top should be yellow-green, bottom purple";
  EXPECT_GT(low[2], low[1]) << "bottom should be purple";
  ExpectMatchesGolden(image, "sphere_heatmap");
}

TEST_F(RenderTest, GoldenSpherePaintedWithItsField) {
  const Image image = Shoot(SpherePainted(), "front");
  EXPECT_GT(render::DistinctColors(image), 200);
  // The surface itself carries the colours: yellow on top, purple below, a band of greens and
  // blues between (no tan object colour showing through).
  const auto [high, low] = TopAndBottom(image);
  EXPECT_GT(high[1], low[1] + 60) << "top should be yellow-green, bottom purple";
  EXPECT_GT(low[2], low[1]) << "bottom should be purple";
  const int x = image.width / 2;
  const uint8_t* middle = image.Pixel(x, image.height / 2);
  EXPECT_GT(middle[1], middle[0]) << "the middle should be a viridis green-blue, not the object's tan";
  ExpectMatchesGolden(image, "sphere_painted");
}

TEST_F(RenderTest, SameSceneSamePixels) {
  const Image a = Shoot(GripperWithKeypoints(), "side");
  const Image b = Shoot(GripperWithKeypoints(), "side");
  EXPECT_EQ(render::FractionWithin(a, b, 0), 1.0);
}

TEST_F(RenderTest, EmptySceneIsUniformBackground) {
  const Image image = renderer_->Render(render::Scene{}, 64, 48);
  EXPECT_EQ(render::DistinctColors(image), 1);
  EXPECT_THROW(renderer_->Render(render::Scene{}, 0, 10), Error);
}

TEST_F(RenderTest, FitKeepsTheWholeSceneInView) {
  const render::Scene scene = SphereHeatmap();
  const render::Bounds3f b = render::SceneBounds(scene);
  for (const std::string& view : render::OrbitCamera::ViewNames()) {
    render::OrbitCamera camera;
    camera.SetView(view);
    camera.Fit(b, 16.0f / 9.0f);
    const render::Camera cam = camera.ToCamera();
    const Eigen::Matrix4f vp = render::ProjectionMatrix(cam, 16.0f / 9.0f) * render::ViewMatrix(cam);
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3f p((corner & 1 ? b.max : b.min).x(), (corner & 2 ? b.max : b.min).y(),
                              (corner & 4 ? b.max : b.min).z());
      const Eigen::Vector4f clip = vp * p.homogeneous();
      EXPECT_LE(std::abs(clip.x() / clip.w()), 1.0f) << view;
      EXPECT_LE(std::abs(clip.y() / clip.w()), 1.0f) << view;
    }
  }
  EXPECT_THROW(render::OrbitCamera().SetView("diagonal"), Error);
}

TEST_F(RenderTest, EveryDataHandRendersAtRest) {
  GEOMATCH_REQUIRE_DATA(data);
  for (const auto& info : testing::kDataHands) {
    const HandModel hand = LoadHand(info.name, data);
    render::Scene scene;
    app::HandDrawable(hand).Draw(scene, LinkTransforms(hand, RestPose(hand)));
    const Image image = Shoot(scene, "iso", 400, 300);
    Keep(image, std::string("hand_") + info.name);
    EXPECT_GT(render::DistinctColors(image), 100) << info.name;
    // Fitted to the view, a hand fills a fair part of the picture, but not all of it.
    const double coverage = Coverage(image);
    EXPECT_GT(coverage, 0.08) << info.name;
    EXPECT_LT(coverage, 0.9) << info.name;
  }
}

// A marker behind an opaque box: hidden, unless it asks for its outline, which shows through.
TEST_F(RenderTest, HiddenMarkersShowTheirOutlineThroughMeshes) {
  auto count_blue = [](const Image& image) {
    int n = 0;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const uint8_t* p = image.Pixel(x, y);
        n += p[2] > 200 && p[0] < 60 && p[1] < 90;
      }
    }
    return n;
  };
  auto shoot = [&](bool outline) {
    render::Scene scene;
    app::AddObject(scene, app::ToGeometry(LoadMesh(ResolveObject("box", std::nullopt))));
    render::MarkerDraw m;
    m.position = Eigen::Vector3f(0, 0.06f, 0);  // behind the 5 cm box, seen from the front (-y)
    m.radius = 0.008f;
    m.color = Eigen::Vector4f(0.05f, 0.15f, 1, 1);
    m.outline_hidden = outline;
    scene.markers.push_back(m);
    return Shoot(scene, "front");
  };
  const Image hidden = shoot(false), outlined = shoot(true);
  Keep(outlined, "hidden_marker_outline");
  EXPECT_EQ(count_blue(hidden), 0);
  EXPECT_GT(count_blue(outlined), 30);
}

TEST(LabelLayout, OverlappingLabelsAreNudgedApart) {
  const std::vector<render::LabelBox> boxes = {{{100, 100}, {40, 20}}, {{104, 102}, {40, 20}},
                                               {{102, 98}, {60, 20}}, {{300, 300}, {40, 20}}};
  const std::vector<Eigen::Vector2f> at = render::PlaceLabels(boxes);
  ASSERT_EQ(at.size(), boxes.size());
  EXPECT_TRUE(at[0].isApprox(Eigen::Vector2f(105, 75)));  // the first keeps its spot
  EXPECT_TRUE(at[3].isApprox(Eigen::Vector2f(305, 275)));  // far from the others: untouched
  for (size_t i = 0; i < at.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      const bool apart = at[i].x() >= at[j].x() + boxes[j].size.x() || at[j].x() >= at[i].x() + boxes[i].size.x() ||
                         at[i].y() >= at[j].y() + boxes[j].size.y() || at[j].y() >= at[i].y() + boxes[i].size.y();
      EXPECT_TRUE(apart) << "labels " << j << " and " << i << " overlap";
    }
    // Nudged, not sent away: within a few label heights of the marker.
    EXPECT_LT((at[i] - boxes[i].anchor).norm(), 120) << i;
  }
}

TEST(Plot, TicksFallOnRoundNumbersWithinTheRange) {
  int decimals = -1;
  EXPECT_EQ(render::PlotTicks(1, 30, 6, &decimals), (std::vector<double>{5, 10, 15, 20, 25, 30}));  // epochs
  EXPECT_EQ(decimals, 0);
  const std::vector<double> loss = render::PlotTicks(0.93, 1.19, 5, &decimals);
  ASSERT_EQ(loss.size(), 5u);
  EXPECT_NEAR(loss.front(), 0.95, 1e-12);
  EXPECT_NEAR(loss[1] - loss[0], 0.05, 1e-12);
  EXPECT_NEAR(loss.back(), 1.15, 1e-12);
  EXPECT_EQ(decimals, 2);
  const std::vector<double> small = render::PlotTicks(0, 1e-3, 4, &decimals);  // 5 intervals of 2e-4
  ASSERT_EQ(small.size(), 6u);
  EXPECT_NEAR(small[1], 2e-4, 1e-15);
  EXPECT_EQ(decimals, 4);
  EXPECT_EQ(render::PlotTicks(2, 2, 5, &decimals), (std::vector<double>{2}));  // an empty range: one tick
}

// Interval bars on a log2 x axis (the comparison's success against tries): the bars are the only
// difference from the same plot without them, each sits at its point's log2 position, and one
// spans its interval's rows.
TEST(Plot, IntervalBarsSitAtTheirPointsOnALog2Axis) {
  render::PlotSeries s;
  s.name = "method";
  s.x = {1, 2, 4, 8, 16};
  s.y = {50, 50, 50, 50, 50};
  render::PlotAxes axes;
  axes.log2_x = true;
  axes.y_min = 0;
  axes.y_max = 100;
  const int width = 600, height = 400;
  const render::Image plain = render::LinePlot({s}, "t", "tries", width, height, axes);
  s.low = {40, 40, 20, 40, 40};
  s.high = {60, 60, 80, 60, 60};
  const render::Image bars = render::LinePlot({s}, "t", "tries", width, height, axes);
  // The plot's frame (plot.cpp): left 70, right width - 20, one legend row under the title, and
  // half a step of room either side of log2 x in [0, 4].
  const int left = 70, right = width - 20, top = 60, bottom = height - 50;
  auto px = [&](double log2x) { return left + (log2x + 0.25) / 4.5 * (right - left); };
  auto py = [&](double y) { return bottom - y / 100 * (bottom - top); };
  int differing = 0, low_row = -1, high_row = height;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (std::equal(plain.Pixel(x, y), plain.Pixel(x, y) + 3, bars.Pixel(x, y))) continue;
      ++differing;
      double nearest = 1e9;
      for (int e = 0; e <= 4; ++e) nearest = std::min(nearest, std::abs(x - px(e)));
      EXPECT_LE(nearest, 4.5) << "a changed pixel at x " << x << " is no point's bar";
      if (std::abs(x - px(2)) < 1.5) {
        low_row = std::max(low_row, y);
        high_row = std::min(high_row, y);
      }
    }
  }
  EXPECT_GT(differing, 5 * 20) << "no bars were drawn";
  EXPECT_NEAR(low_row, py(20), 2.5);
  EXPECT_NEAR(high_row, py(80), 2.5);
}

TEST(RenderBackends, UnknownNamesListTheValidOnes) {
  try {
    render::CreateContext("vulkan", {});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("osmesa, glfw"), std::string::npos) << e.what();
  }
}

TEST(RenderBackends, ShadersAreEmbedded) {
  for (const char* name : {"mesh.vert", "mesh.frag", "sphere.vert", "sphere.frag", "line.vert",
                           "line.frag", "overlay.vert"}) {
    EXPECT_NE(render::ShaderSource(name), nullptr) << name;
  }
}

// The GLFW window context draws the same pixels as OSMesa. Needs a display (ctest runs it
// under xvfb-run); skipped without one.
TEST(RenderBackends, GlfwMatchesOsMesa) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) GTEST_SKIP() << "no DISPLAY";
  const render::Scene scene = GripperWithKeypoints();
  auto shoot = [&](const std::string& backend) {
    auto context = render::CreateContext(backend, {320, 240});
    render::Renderer renderer(*context);
    render::Scene s = scene;
    render::OrbitCamera camera;
    camera.SetView("iso");
    camera.Fit(render::SceneBounds(s), 320.0f / 240.0f);
    s.camera = camera.ToCamera();
    return renderer.Render(s, 320, 240);
  };
  const Image offscreen = shoot("osmesa");
  const Image window = shoot("glfw");
  Keep(window, "glfw_gripper3");
  EXPECT_GE(render::FractionWithin(offscreen, window, 2), 0.99);
}


// A log2 axis is ticked only at the x values measured: tries 1 and 4 get grid lines, 2 does not
// (a tick at k = 2 read as a measurement that was never made).
TEST(Plot, Log2AxisTicksOnlyTheMeasuredValues) {
  render::PlotSeries s;
  s.name = "method";
  s.x = {1, 4};
  s.y = {50, 50};
  render::PlotAxes axes;
  axes.log2_x = true;
  axes.y_min = 0;
  axes.y_max = 100;
  const int width = 600, height = 400;
  const render::Image im = render::LinePlot({s}, "t", "tries", width, height, axes);
  // The frame as above: log2 x in [0, 2] with a quarter step either side.
  const int left = 70, right = width - 20, top = 60, bottom = height - 50;
  auto px = [&](double log2x) { return static_cast<int>(std::lround(left + (log2x + 0.25) / 2.5 * (right - left))); };
  const int row = static_cast<int>(std::lround(bottom - 0.7 * (bottom - top)));  // y = 70: no y tick, no data
  auto grey_near = [&](int x0) {  // a grid line within a pixel of x0
    for (int x = x0 - 1; x <= x0 + 1; ++x) {
      const uint8_t* p = im.Pixel(x, row);
      if (p[0] < 235 && p[0] > 180 && p[0] == p[1] && p[1] == p[2]) return true;
    }
    return false;
  };
  EXPECT_TRUE(grey_near(px(0)));   // k = 1
  EXPECT_TRUE(grey_near(px(2)));   // k = 4
  EXPECT_FALSE(grey_near(px(1)));  // k = 2: not measured
}

}  // namespace
}  // namespace geomatch
