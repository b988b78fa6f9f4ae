#include "sim/render.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace glean::sim {
namespace {

constexpr int kPanel = 420;     // px, each panel square
constexpr double kMargin = 30;  // px around the plot area
constexpr double kSpanCm = 44;  // cm shown across a panel
constexpr const char* kBlockColor[kBlocks] = {"#1f77b4", "#d62728"};
constexpr const char* kDiscColor[kDiscs] = {"#2ca02c", "#ff7f0e"};

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

// Maps world cm (a, b) to panel px; a grows rightwards, b upwards.
struct View {
  double ox, oy, a0, b0;  // panel origin (px) and the cm at the panel's centre
  double scale() const { return (kPanel - 2 * kMargin) / kSpanCm; }
  double X(double a) const { return ox + kPanel / 2.0 + (a - a0) * scale(); }
  double Y(double b) const { return oy + kPanel / 2.0 - (b - b0) * scale(); }
};

std::string Polyline(const View& v, const FrameMatrix& f, int da, double sa, int db,
                     const char* color, double width, bool dashed) {
  std::string pts;
  for (Eigen::Index k = 0; k < f.rows(); ++k) {
    absl::StrAppendFormat(&pts, "%.1f,%.1f ", v.X(sa * f(k, da)), v.Y(f(k, db)));
  }
  return absl::StrFormat(
      "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.1f\"%s/>\n", pts, color,
      width, dashed ? " stroke-dasharray=\"4 3\"" : "");
}

// The panel's box, title, axis labels and ticks every 10 cm; `a_sign` is -1 when the horizontal
// axis shows a coordinate growing leftwards (the tick labels give the coordinate itself).
std::string PanelFrame(const View& v, const std::string& title, const std::string& a_label,
                       const std::string& b_label, double a_sign) {
  std::string s = absl::StrFormat(
      "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
      "stroke=\"#333\"/>\n",
      v.ox + kMargin, v.oy + kMargin, kPanel - 2 * kMargin, kPanel - 2 * kMargin);
  absl::StrAppendFormat(&s,
                        "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-size=\"13\">%s"
                        "</text>\n",
                        v.ox + kPanel / 2.0, v.oy + 18, Escape(title));
  absl::StrAppendFormat(&s, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
                        v.ox + kPanel / 2.0, v.oy + kPanel - 3, Escape(a_label));
  absl::StrAppendFormat(
      &s, "<text transform=\"translate(%.1f,%.1f) rotate(-90)\" text-anchor=\"middle\">%s</text>\n",
      v.ox + 10, v.oy + kPanel / 2.0, Escape(b_label));
  const double half_cm = kSpanCm / 2;
  for (double a = std::ceil((v.a0 - half_cm) / 10) * 10; a <= v.a0 + half_cm; a += 10) {
    absl::StrAppendFormat(&s,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#333\"/>"
                          "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
                          v.X(a), v.oy + kPanel - kMargin, v.X(a), v.oy + kPanel - kMargin + 4,
                          v.X(a), v.oy + kPanel - kMargin + 15, a_sign * a);
  }
  for (double b = std::ceil((v.b0 - half_cm) / 10) * 10; b <= v.b0 + half_cm; b += 10) {
    absl::StrAppendFormat(&s,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#333\"/>"
                          "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n",
                          v.ox + kMargin - 4, v.Y(b), v.ox + kMargin, v.Y(b), v.ox + kMargin - 6,
                          v.Y(b) + 4, b);
  }
  return s;
}

// The line above both panels: the title, the task, the outcome and the failures.
std::string Headline(const EpisodeReport& report, const std::string& title) {
  std::string headline = title;
  if (report.task.given()) {
    absl::StrAppendFormat(&headline, "  task: block %d onto disc %d", report.task.block,
                          report.task.disc);
  }
  absl::StrAppendFormat(&headline, "  %s, placement error %.2f cm",
                        report.success ? "success" : "failure", report.placement_error_cm);
  for (const Failure& fl : report.failures)
    absl::StrAppend(&headline, "  [", FailureName(fl.kind), "]");
  return headline;
}

// The top view: discs, the blocks where they started (dashed) and ended, the paths of the
// gripper and the blocks, and the grasps.
std::string TopView(const Scene& scene, const EpisodeReport& report, const View& top) {
  const FrameMatrix& f = report.frames;
  std::string s;
  s += PanelFrame(top, "top view", "y (cm), the robot's left to the left", "x (cm), forward", -1);
  const double sc = top.scale();
  for (int d = 0; d < kDiscs; ++d) {
    absl::StrAppendFormat(&s,
                          "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\" opacity=\"0.35\" "
                          "stroke=\"%s\"/><text x=\"%.1f\" y=\"%.1f\">disc %d</text>\n",
                          top.X(-scene.disc_xy_cm[d].y()), top.Y(scene.disc_xy_cm[d].x()),
                          kDiscDiameterCm / 2 * sc, kDiscColor[d], kDiscColor[d],
                          top.X(-scene.disc_xy_cm[d].y()) + 14, top.Y(scene.disc_xy_cm[d].x()) + 4,
                          d);
  }
  const double half = kBlockSizeCm / 2;
  for (int b = 0; b < kBlocks; ++b) {
    const Eigen::Vector2d& p = scene.block_xy_cm[b];
    absl::StrAppendFormat(
        &s,
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
        "stroke=\"%s\" stroke-dasharray=\"3 2\"/><text x=\"%.1f\" y=\"%.1f\">"
        "block %d</text>\n",
        top.X(-p.y() - half), top.Y(p.x() + half), 2 * half * sc, 2 * half * sc, kBlockColor[b],
        top.X(-p.y()) + 16, top.Y(p.x()) - 10, b);
    const BlockOutcome& o = report.blocks[b];
    absl::StrAppendFormat(&s,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" "
                          "opacity=\"0.6\" transform=\"rotate(%.1f %.1f %.1f)\"/>\n",
                          top.X(-o.position_cm.y() - half), top.Y(o.position_cm.x() + half),
                          2 * half * sc, 2 * half * sc, kBlockColor[b], -o.yaw_deg,
                          top.X(-o.position_cm.y()), top.Y(o.position_cm.x()));
  }
  if (f.rows() > 0) {
    s += Polyline(top, f, kGripperXyzDim + 1, -1, kGripperXyzDim, "#555", 1.2, true);
    for (int b = 0; b < kBlocks; ++b) {
      s += Polyline(top, f, BlockXyzDim(b) + 1, -1, BlockXyzDim(b), kBlockColor[b], 2, false);
    }
  }
  for (const GraspRecord& g : report.grasps) {
    if (g.frame >= f.rows()) continue;
    absl::StrAppendFormat(&s,
                          "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"none\" stroke=\"black\"/>"
                          "<text x=\"%.1f\" y=\"%.1f\">grasp (frame %d)</text>\n",
                          top.X(-f(g.frame, kGripperXyzDim + 1)), top.Y(f(g.frame, kGripperXyzDim)),
                          top.X(-f(g.frame, kGripperXyzDim + 1)) + 6,
                          top.Y(f(g.frame, kGripperXyzDim)) + 14, g.frame);
  }
  return s;
}

// The side view, x against height: the table, the discs, where the blocks ended and the paths.
std::string SideView(const Scene& scene, const EpisodeReport& report, const View& side,
                     double table_z) {
  const FrameMatrix& f = report.frames;
  const double sc = side.scale();
  const double half = kBlockSizeCm / 2;
  std::string s;
  s += PanelFrame(side, "side view", "x (cm), forward", "z (cm)", 1);
  absl::StrAppendFormat(&s,
                        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#8c564b\" "
                        "stroke-width=\"2\"/><text x=\"%.1f\" y=\"%.1f\">table</text>\n",
                        side.ox + kMargin, side.Y(table_z), side.ox + kPanel - kMargin,
                        side.Y(table_z), side.ox + kMargin + 4, side.Y(table_z) + 14);
  for (int d = 0; d < kDiscs; ++d) {
    absl::StrAppendFormat(&s,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                          "stroke-width=\"5\"/>\n",
                          side.X(scene.disc_xy_cm[d].x() - kDiscDiameterCm / 2), side.Y(table_z),
                          side.X(scene.disc_xy_cm[d].x() + kDiscDiameterCm / 2), side.Y(table_z),
                          kDiscColor[d]);
  }
  for (int b = 0; b < kBlocks; ++b) {
    const BlockOutcome& o = report.blocks[b];
    absl::StrAppendFormat(&s,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" "
                          "opacity=\"0.6\"/>\n",
                          side.X(o.position_cm.x() - half), side.Y(o.position_cm.z() + half),
                          2 * half * sc, 2 * half * sc, kBlockColor[b]);
  }
  if (f.rows() > 0) {
    s += Polyline(side, f, kGripperXyzDim, 1, kGripperXyzDim + 2, "#555", 1.2, true);
    for (int b = 0; b < kBlocks; ++b) {
      s += Polyline(side, f, BlockXyzDim(b), 1, BlockXyzDim(b) + 2, kBlockColor[b], 2, false);
    }
  }
  absl::StrAppendFormat(
      &s, "<text x=\"%.1f\" y=\"%.1f\">dashed: gripper centre; solid: blocks</text>\n",
      side.ox + kMargin + 4, side.oy + kMargin + 14);
  return s;
}

}  // namespace

std::string RenderEpisodeSvg(const Scene& scene, const EpisodeReport& report,
                             const std::string& title) {
  // Top view as the robot sees it: forward (+x) up the page, its left (+y) to the left, so the
  // horizontal axis is -y.
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : scene.block_xy_cm) centre += p / 4;
  for (const auto& p : scene.disc_xy_cm) centre += p / 4;
  const View top{0, 30, -centre.y(), centre.x()};
  const double table_z = Table().top_z_cm;
  const View side{kPanel, 30, centre.x(), table_z + kSpanCm / 2 - 8};

  std::string s = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d "
      "%d\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
      "<g font-family=\"sans-serif\" font-size=\"11\">\n",
      2 * kPanel, kPanel + 30, 2 * kPanel, kPanel + 30);
  absl::StrAppendFormat(&s, "<text x=\"10\" y=\"20\" font-size=\"13\">%s</text>\n",
                        Escape(Headline(report, title)));
  s += TopView(scene, report, top);
  s += SideView(scene, report, side, table_z);
  return s + "</g>\n</svg>\n";
}

}  // namespace glean::sim
