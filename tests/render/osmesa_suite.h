#pragma once
// A test suite that draws: one headless OSMesa context and renderer for all of its tests, made
// before the first and freed after the last.
#include <gtest/gtest.h>

#include "render/renderer.h"

namespace geomatch::render_test {

class OsMesaSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    context_ = render::CreateContext("osmesa", {64, 64}).release();
    renderer_ = new render::Renderer(*context_);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete context_;
    renderer_ = nullptr;
    context_ = nullptr;
  }
  inline static render::GlContext* context_ = nullptr;
  inline static render::Renderer* renderer_ = nullptr;
};

}  // namespace geomatch::render_test
