#include "experiments/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace glean::experiments {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A "nice" tick step for a range.
double TickStep(double range) {
  const double raw = range / 5, mag = std::pow(10, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

void Fit(const Plot& p, double* x_lo, double* x_hi, double* y_lo, double* y_hi) {
  double xl = std::numeric_limits<double>::infinity(), xh = -xl, yl = xl, yh = -xl;
  auto see = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
    for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
      xl = std::min(xl, xs[i]), xh = std::max(xh, xs[i]);
      yl = std::min(yl, ys[i]), yh = std::max(yh, ys[i]);
    }
  };
  for (const auto& s : p.series) see(s.x, s.y);
  for (const auto& b : p.bands) see(b.x, b.lo), see(b.x, b.hi);
  if (!(xl < xh)) xl = 0, xh = 1;
  if (!(yl < yh)) yl = std::isfinite(yl) ? yl - 1 : 0, yh = std::isfinite(yh) ? yh + 1 : 1;
  *x_lo = p.x_lo < p.x_hi ? p.x_lo : xl;
  *x_hi = p.x_lo < p.x_hi ? p.x_hi : xh;
  *y_lo = p.y_lo < p.y_hi ? p.y_lo : yl - 0.05 * (yh - yl);
  *y_hi = p.y_lo < p.y_hi ? p.y_hi : yh + 0.05 * (yh - yl);
}

// One panel: frame, ticks, grid, the series and the legend, in drawing order (just over 80
// lines; each part is a few lines that only make sense in that order).
std::string Panel(const Plot& p, double ox, double oy, int w, int h) {
  const double left = 55, right = 12, top = 28, bottom = 42;
  double xl, xh, yl, yh;
  Fit(p, &xl, &xh, &yl, &yh);
  const double pw = w - left - right, ph = h - top - bottom;
  auto X = [&](double x) { return ox + left + (x - xl) / (xh - xl) * pw; };
  auto Y = [&](double y) { return oy + top + (1 - (y - yl) / (yh - yl)) * ph; };
  std::string s;
  absl::StrAppendFormat(&s, "<g font-family=\"sans-serif\" font-size=\"11\">\n");
  absl::StrAppendFormat(
      &s, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-size=\"13\">%s</text>\n",
      ox + left + pw / 2, oy + 17, Escape(p.title));
  for (const PlotRect& r : p.rects) {
    absl::StrAppendFormat(&s,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" "
                          "opacity=\"0.5\"/>\n",
                          X(r.x0), Y(r.y1), X(r.x1) - X(r.x0), Y(r.y0) - Y(r.y1), r.color);
  }
  absl::StrAppendFormat(&s,
                        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
                        "stroke=\"#333\"/>\n",
                        ox + left, oy + top, pw, ph);
  const double xs = TickStep(xh - xl), ys = TickStep(yh - yl);
  for (double t = std::ceil(xl / xs) * xs; t <= xh + 1e-12; t += xs) {
    absl::StrAppendFormat(&s,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#333\"/>",
                          X(t), oy + top + ph, X(t), oy + top + ph + 4);
    absl::StrAppendFormat(&s, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
                          X(t), oy + top + ph + 15, std::abs(t) < 1e-12 ? 0.0 : t);
  }
  for (double t = std::ceil(yl / ys) * ys; t <= yh + 1e-12; t += ys) {
    absl::StrAppendFormat(&s,
                          "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#333\"/>",
                          ox + left - 4, Y(t), ox + left, Y(t));
    absl::StrAppendFormat(&s, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n",
                          ox + left - 6, Y(t) + 4, std::abs(t) < 1e-12 ? 0.0 : t);
  }
  absl::StrAppendFormat(&s, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
                        ox + left + pw / 2, oy + h - 8, Escape(p.x_label));
  absl::StrAppendFormat(
      &s, "<text transform=\"translate(%.1f,%.1f) rotate(-90)\" text-anchor=\"middle\">%s</text>\n",
      ox + 13, oy + top + ph / 2, Escape(p.y_label));
  absl::StrAppendFormat(&s,
                        "<clipPath id=\"c%d_%d\"><rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
                        "height=\"%.1f\"/></clipPath>\n",
                        static_cast<int>(ox), static_cast<int>(oy), ox + left, oy + top, pw, ph);
  absl::StrAppendFormat(&s, "<g clip-path=\"url(#c%d_%d)\">\n", static_cast<int>(ox),
                        static_cast<int>(oy));
  for (const PlotBand& b : p.bands) {
    std::string pts;
    for (size_t i = 0; i < b.x.size(); ++i)
      absl::StrAppendFormat(&pts, "%.1f,%.1f ", X(b.x[i]), Y(b.hi[i]));
    for (size_t i = b.x.size(); i-- > 0;)
      absl::StrAppendFormat(&pts, "%.1f,%.1f ", X(b.x[i]), Y(b.lo[i]));
    absl::StrAppendFormat(&s, "<polygon points=\"%s\" fill=\"%s\" opacity=\"%.2f\"/>\n", pts,
                          b.color, b.opacity);
  }
  for (const PlotSeries& ser : p.series) {
    std::string pts;
    for (size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
      if (std::isfinite(ser.x[i]) && std::isfinite(ser.y[i]))
        absl::StrAppendFormat(&pts, "%.1f,%.1f ", X(ser.x[i]), Y(ser.y[i]));
    }
    absl::StrAppendFormat(&s,
                          "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" "
                          "stroke-width=\"%.2f\" opacity=\"%.2f\"%s/>\n",
                          pts, ser.color, ser.width, ser.opacity,
                          ser.dashed ? " stroke-dasharray=\"4 3\"" : "");
  }
  s += "</g>\n";
  double ly = oy + top + 14;
  for (const PlotSeries& ser : p.series) {
    if (ser.label.empty()) continue;
    absl::StrAppendFormat(
        &s,
        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2\"/>",
        ox + left + pw - 150, ly - 4, ox + left + pw - 132, ly - 4, ser.color);
    absl::StrAppendFormat(&s, "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", ox + left + pw - 128, ly,
                          Escape(ser.label));
    ly += 14;
  }
  s += "</g>\n";
  return s;
}

}  // namespace

std::string RenderSvg(const std::vector<Plot>& plots, int columns, int width, int height) {
  columns = std::max(1, std::min(columns, static_cast<int>(plots.size())));
  const int rows = (static_cast<int>(plots.size()) + columns - 1) / columns;
  std::string s = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d "
      "%d\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
      columns * width, rows * height, columns * width, rows * height);
  for (size_t i = 0; i < plots.size(); ++i) {
    const size_t row = i / columns, column = i % columns;
    s += Panel(plots[i], static_cast<double>(column) * width, static_cast<double>(row) * height,
               width, height);
  }
  return s + "</svg>\n";
}

}  // namespace glean::experiments
