#include "render.h"

#include <cmath>

#include "font.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "progress.h"

namespace ogskel::cli {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(ParseViews, AllSubsetsAndErrors) {
  EXPECT_THAT(*ParseViews("all"), ElementsAre(View::kFront, View::kSide, View::kTop));
  EXPECT_THAT(*ParseViews("top,front"), ElementsAre(View::kTop, View::kFront));
  EXPECT_THAT(ParseViews("front,back").status().message(), HasSubstr("unknown view 'back'"));
  EXPECT_THAT(ParseViews("side,side").status().message(), HasSubstr("twice"));
  EXPECT_FALSE(ParseViews("").ok());
}

int CountPixels(const Image& img, bool (*pred)(const std::uint8_t*)) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += pred(img.at(x, y));
  return n;
}
bool IsRed(const std::uint8_t* p) { return p[0] > 180 && p[1] < 80 && p[2] < 80; }
bool IsGrey(const std::uint8_t* p) {
  return p[0] < 230 && std::abs(p[0] - p[1]) < 16 && std::abs(p[1] - p[2]) < 20;
}
bool IsBlue(const std::uint8_t* p) { return p[2] > 180 && p[0] < 80; }

TEST(Render, PointsAndSkeletonAppearAtTheRightSize) {
  std::vector<float> xyz;
  for (int i = 0; i < 2000; ++i) {
    const double t = i * 0.01, a = i * 2.39996;
    xyz.insert(xyz.end(), {float(t), float(std::cos(a)), float(std::sin(a))});
  }
  Skeleton sk;
  for (int i = 0; i <= 4; ++i) sk.nodes.push_back({{i * 5.0, 0, 0}, 1, 1});
  for (std::uint32_t i = 0; i < 4; ++i) sk.edges.push_back({i, i + 1});
  RenderOptions o;
  o.width = 900;
  const Image img = Render({xyz.data(), xyz.size() / 3}, &sk, o);
  EXPECT_EQ(img.width, 900);
  EXPECT_GT(img.height, 300);
  EXPECT_LT(img.height, 400);
  EXPECT_EQ(img.rgb.size(), std::size_t(img.width) * img.height * 3);
  EXPECT_GT(CountPixels(img, IsRed), 500);
  EXPECT_GT(CountPixels(img, IsGrey), 2000);
  EXPECT_GT(CountPixels(img, IsBlue), 20);  // endpoints

  const Image points_only = Render({xyz.data(), xyz.size() / 3}, nullptr, o);
  EXPECT_EQ(CountPixels(points_only, IsRed), 0);
  EXPECT_GT(CountPixels(points_only, IsGrey), 2000);

  o.views = {View::kTop};
  o.width = 300;
  const Image one = Render({xyz.data(), xyz.size() / 3}, &sk, o);
  EXPECT_EQ(one.width, 300);
}

TEST(Render, DegenerateInputsDoNotCrash) {
  RenderOptions o;
  o.width = 64;
  EXPECT_EQ(Render({nullptr, 0}, nullptr, o).width, 63);  // three panels of 21
  const float one[3] = {1, 2, 3};
  const float bad[6] = {NAN, 0, 0, 1, INFINITY, 2};
  Skeleton sk;
  sk.nodes.push_back({{1, 2, 3}, 1, 0});
  sk.edges.push_back({0, 7});  // malformed: skipped
  EXPECT_GT(Render({one, 1}, &sk, o).height, 0);
  EXPECT_GT(Render({bad, 2}, nullptr, o).height, 0);
}

TEST(Font, WidthAndDrawing) {
  EXPECT_EQ(TextWidth("", 2), 0);
  EXPECT_EQ(TextWidth("AB", 1), 11);
  Image img(40, 10, 255, 255, 255);
  DrawText(img, 1, 1, "Hi?~", 1, {0, 0, 0});
  int dark = 0;
  for (std::size_t i = 0; i < img.rgb.size(); ++i) dark += img.rgb[i] == 0;
  EXPECT_GT(dark, 30);
  DrawText(img, -100, -100, "CLIPPED", 3, {0, 0, 0});  // off the image: no crash
}

// File names are drawn as they are: every lower-case letter has a glyph of
// its own, neither its capital nor the '?' of unknown characters.
TEST(Font, LowerCaseIsItsOwnGlyph) {
  auto draw = [](char c) {
    Image img(8, 9, 255, 255, 255);
    DrawText(img, 1, 1, std::string(1, c), 1, {0, 0, 0});
    return img.rgb;
  };
  const auto unknown = draw('~');
  for (char c = 'a'; c <= 'z'; ++c) {
    EXPECT_NE(draw(c), draw(static_cast<char>(c - 'a' + 'A'))) << c;
    EXPECT_NE(draw(c), unknown) << c;
  }
}

TEST(ProgressBar, FormatsPhaseAndPercent) {
  const std::string s = ProgressBar::Format("a.ply", Phase::kGraph, 0.5, 10);
  EXPECT_THAT(s, HasSubstr("a.ply ["));
  EXPECT_THAT(s, HasSubstr(" 50% graph"));
  EXPECT_THAT(ProgressBar::Format("x", Phase::kRefine, 1.0, 10), HasSubstr("100% refine"));
  EXPECT_THAT(ProgressBar::Format("x", Phase::kValidate, -3, 10), HasSubstr("  0% validate"));
}

TEST(ProgressBar, SilentWhenDisabledOrFast) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar off(false, "x", f, std::chrono::milliseconds(0));
    off.Update(Phase::kOctree, 0.5);
    ProgressBar slow_to_start(true, "x", f, std::chrono::milliseconds(100000));
    slow_to_start.Update(Phase::kOctree, 0.5);
  }
  EXPECT_EQ(std::ftell(f), 0);
  {
    ProgressBar on(true, "x", f, std::chrono::milliseconds(0));
    on.Update(Phase::kOctree, 0.5);
    EXPECT_TRUE(on.drawn());
  }
  EXPECT_GT(std::ftell(f), 0);
  std::fclose(f);
}

}  // namespace
}  // namespace ogskel::cli
