// Line plots as SVG: the experiments' figures (trajectories, x over time, KLD over time).
#ifndef GLEAN_EXPERIMENTS_SVG_PLOT_H_
#define GLEAN_EXPERIMENTS_SVG_PLOT_H_

#include <string>
#include <vector>

namespace glean::experiments {

struct PlotSeries {
  std::vector<double> x, y;
  std::string color = "#1f77b4";
  double width = 1.0;
  double opacity = 1.0;
  std::string label;  // shown in the legend when not empty
  bool dashed = false;
};

// A shaded band between lo and hi (e.g. mean +- sd).
struct PlotBand {
  std::vector<double> x, lo, hi;
  std::string color = "#1f77b4";
  double opacity = 0.2;
};

struct PlotRect {  // e.g. a goal area
  double x0, y0, x1, y1;
  std::string color = "#cccccc";
};

struct Plot {
  std::string title, x_label, y_label;
  // Axis ranges; when lo >= hi the range is fitted to the data.
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;
  std::vector<PlotRect> rects;
};

// One SVG holding the plots in a grid of `columns`, each panel width x height pixels.
std::string RenderSvg(const std::vector<Plot>& plots, int columns, int width = 360,
                      int height = 320);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_SVG_PLOT_H_
