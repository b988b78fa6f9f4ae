#include "sim/render.h"

#include "gtest/gtest.h"
#include "sim/demonstrator.h"

namespace glean::sim {
namespace {

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(RenderTest, DrawsBothViewsTheObjectsAndThePaths) {
  const ArmModel arm;
  absl::StatusOr<Scene> scene = SampleScene(arm, 7, TaskByIndex(3));
  ASSERT_TRUE(scene.ok());
  absl::StatusOr<Demonstration> d = Demonstrate(arm, *scene, DemoOptions());
  ASSERT_TRUE(d.ok()) << d.status();
  EpisodeReport r = d->report;
  r.frames = d->frames;
  const std::string svg = RenderEpisodeSvg(*scene, r, "demo <7>");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("top view"), std::string::npos);
  EXPECT_NE(svg.find("side view"), std::string::npos);
  EXPECT_NE(svg.find("demo &lt;7&gt;"), std::string::npos);
  EXPECT_NE(svg.find("task: block 1 onto disc 1"), std::string::npos);
  EXPECT_NE(svg.find("success"), std::string::npos);
  EXPECT_EQ(Count(svg, "<polyline"), 6);  // gripper and two blocks, in each view
  EXPECT_EQ(Count(svg, "<circle"), 3);    // two discs and the grasp mark
  // Without frames there are no paths.
  r.frames.resize(0, 0);
  EXPECT_EQ(Count(RenderEpisodeSvg(*scene, r, ""), "<polyline"), 0);
}

}  // namespace
}  // namespace glean::sim
