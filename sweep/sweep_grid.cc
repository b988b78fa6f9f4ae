#include "sweep/sweep_grid.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/status_macros.h"

namespace glean::sweep {
namespace {

using glean::v1::SweepConfig;
using glean::v1::SweepTrial;
using glean::v1::TrainConfig;

absl::Status Bad(absl::string_view field, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("sweep config: ", field, ": ", what));
}

// How layer l (0-based) gets its meta-prior in a trial.
struct LayerRule {
  std::vector<double> grid;  // its own values (crossed), or
  double times_layer_1 = 0;  // tied to layer 1
};

absl::StatusOr<std::vector<LayerRule>> LayerRules(const SweepConfig& config,
                                                  const TrainConfig& base) {
  const int layers = base.architecture().layers_size();
  if (config.meta_prior_size() == 0) return Bad("meta_prior", "no layer given; need layer 1's");
  if (config.meta_prior_size() > layers) {
    return Bad("meta_prior", absl::StrCat(config.meta_prior_size(),
                                          " layers given; the base "
                                          "config has ",
                                          layers));
  }
  std::vector<LayerRule> rules(layers);
  for (int l = 0; l < layers; ++l) {
    const std::string field = absl::StrCat("meta_prior[", l, "]");
    const bool named = l < config.meta_prior_size();
    const glean::v1::LayerMetaPrior none;
    const glean::v1::LayerMetaPrior& m = named ? config.meta_prior(l) : none;
    const bool has_grid = m.grid().values_size() > 0 || m.grid().has_log_range();
    if (has_grid && m.times_layer_1() != 0) {
      return Bad(field, "gives both a grid and times_layer_1; give one");
    }
    if (l == 0) {
      if (!has_grid) return Bad(field, "layer 1 needs a grid (values or log_range)");
      GLEAN_ASSIGN_OR_RETURN(rules[0].grid, GridValues(m.grid(), absl::StrCat(field, ".grid")));
    } else if (has_grid) {
      GLEAN_ASSIGN_OR_RETURN(rules[l].grid, GridValues(m.grid(), absl::StrCat(field, ".grid")));
    } else if (m.times_layer_1() != 0) {
      if (!(m.times_layer_1() > 0 && m.times_layer_1() <= 1000)) {
        return Bad(field, absl::StrCat("times_layer_1 = ", m.times_layer_1(), "; need (0, 1000]"));
      }
      rules[l].times_layer_1 = m.times_layer_1();
    } else {
      const double w1 = base.architecture().layers(0).meta_prior();
      const double wl = base.architecture().layers(l).meta_prior();
      if (!(w1 > 0)) {
        return Bad(field,
                   "not given, and the base config's layer 1 meta-prior is 0, so it has "
                   "no ratio to keep; give a grid or times_layer_1");
      }
      rules[l].times_layer_1 = wl / w1;
    }
  }
  return rules;
}

std::string ValuesInWords(const std::vector<double>& v) {
  if (v.size() <= 4) return absl::StrCat("{", absl::StrJoin(v, ", "), "}");
  return absl::StrCat("{", v.front(), ", ", v[1], ", ..., ", v.back(), "} (", v.size(), " values)");
}

}  // namespace

absl::StatusOr<std::vector<double>> GridValues(const glean::v1::ValueGrid& grid,
                                               absl::string_view field) {
  const bool listed = grid.values_size() > 0;
  if (listed && grid.has_log_range()) return Bad(field, "gives both values and log_range");
  std::vector<double> out;
  if (listed) {
    out.assign(grid.values().begin(), grid.values().end());
  } else if (grid.has_log_range()) {
    const glean::v1::LogRange& r = grid.log_range();
    if (!(r.from() > 0 && r.from() <= 1000)) {
      return Bad(field, absl::StrCat("log_range.from = ", r.from(), "; need (0, 1000]"));
    }
    if (!(r.to() > 0 && r.to() <= 1000)) {
      return Bad(field, absl::StrCat("log_range.to = ", r.to(), "; need (0, 1000]"));
    }
    if (r.count() < 1 || r.count() > 1000) {
      return Bad(field, absl::StrCat("log_range.count = ", r.count(), "; need 1..1000"));
    }
    if (r.count() > 1 && r.from() == r.to()) {
      return Bad(field, absl::StrCat("log_range from = to = ", r.from(), " with count ", r.count(),
                                     "; the values would repeat"));
    }
    const double a = std::log(r.from()), b = std::log(r.to());
    for (int i = 0; i < r.count(); ++i) {
      // The ends exactly as written; the points between are rounded to 6 significant digits,
      // so that they read as they are used.
      double v = r.count() == 1 ? r.from() : std::exp(a + (b - a) * i / (r.count() - 1));
      if (i == 0) v = r.from();
      if (i == r.count() - 1) v = r.to();
      if (i > 0 && i < r.count() - 1) {
        const double scale = std::pow(10.0, std::floor(std::log10(v)) - 5);
        v = std::round(v / scale) * scale;
      }
      out.push_back(v);
    }
  } else {
    return Bad(field, "empty; give values or log_range");
  }
  std::set<double> seen;
  for (size_t i = 0; i < out.size(); ++i) {
    if (!(std::isfinite(out[i]) && out[i] >= 0 && out[i] <= 1000)) {
      return Bad(field, absl::StrCat("value ", i, " = ", out[i], "; need [0, 1000]"));
    }
    if (!seen.insert(out[i]).second) {
      return Bad(field, absl::StrCat("value ", out[i], " is listed twice"));
    }
  }
  return out;
}

absl::StatusOr<std::vector<SweepTrial>> ExpandTrials(const SweepConfig& config,
                                                     const TrainConfig& base) {
  GLEAN_ASSIGN_OR_RETURN(std::vector<LayerRule> rules, LayerRules(config, base));
  std::vector<double> w_init = {base.architecture().w_init()};
  if (config.w_init().values_size() > 0 || config.w_init().has_log_range()) {
    GLEAN_ASSIGN_OR_RETURN(w_init, GridValues(config.w_init(), "w_init"));
  }
  std::vector<uint64_t> seeds(config.seeds().begin(), config.seeds().end());
  if (seeds.empty()) seeds.push_back(base.seed());
  std::set<uint64_t> unique(seeds.begin(), seeds.end());
  if (unique.size() != seeds.size()) return Bad("seeds", "a seed is listed twice");

  // The crossed axes, outermost first: each layer with its own grid, then w_I.
  std::vector<std::vector<double>> axes;
  for (const LayerRule& r : rules)
    if (!r.grid.empty()) axes.push_back(r.grid);
  axes.push_back(w_init);
  int64_t settings = 1;
  for (const auto& axis : axes) settings *= static_cast<int64_t>(axis.size());
  if (settings * static_cast<int64_t>(seeds.size()) > kMaxTrials) {
    return Bad("grid", absl::StrCat(settings, " settings x ", seeds.size(),
                                    " seeds = ", settings * static_cast<int64_t>(seeds.size()),
                                    " trials; at most ", kMaxTrials));
  }
  std::vector<SweepTrial> trials;
  for (int64_t s = 0; s < settings; ++s) {
    // Setting s in mixed radix, the last axis fastest.
    std::vector<double> chosen(axes.size());
    int64_t rest = s;
    for (int a = static_cast<int>(axes.size()) - 1; a >= 0; --a) {
      chosen[a] = axes[a][rest % axes[a].size()];
      rest /= static_cast<int64_t>(axes[a].size());
    }
    std::vector<double> w(rules.size());
    int axis = 0;
    for (size_t l = 0; l < rules.size(); ++l)
      if (!rules[l].grid.empty()) w[l] = chosen[axis++];
    for (size_t l = 0; l < rules.size(); ++l)
      if (rules[l].grid.empty()) w[l] = rules[l].times_layer_1 * w[0];
    for (uint64_t seed : seeds) {
      SweepTrial t;
      t.set_index(static_cast<int>(trials.size()));
      for (double v : w) t.add_meta_prior(v);
      t.set_w_init(chosen.back());
      t.set_seed(seed);
      t.set_setting(static_cast<int>(s));
      trials.push_back(std::move(t));
    }
  }
  return trials;
}

std::string GridInWords(const SweepConfig& config, const TrainConfig& base) {
  absl::StatusOr<std::vector<LayerRule>> rules = LayerRules(config, base);
  if (!rules.ok()) return std::string(rules.status().message());
  std::vector<std::string> parts;
  for (size_t l = 0; l < rules->size(); ++l) {
    const LayerRule& r = (*rules)[l];
    parts.push_back(r.grid.empty() ? absl::StrCat("w", l + 1, " = ", r.times_layer_1, " x w1")
                                   : absl::StrCat("w", l + 1, " in ", ValuesInWords(r.grid)));
  }
  absl::StatusOr<std::vector<double>> w_init = GridValues(config.w_init(), "w_init");
  parts.push_back(w_init.ok() ? absl::StrCat("w_I in ", ValuesInWords(*w_init))
                              : absl::StrCat("w_I = ", base.architecture().w_init()));
  std::vector<uint64_t> seeds(config.seeds().begin(), config.seeds().end());
  if (seeds.empty()) seeds.push_back(base.seed());
  parts.push_back(absl::StrCat("seeds {", absl::StrJoin(seeds, ", "), "}"));
  if (config.epochs() > 0) parts.push_back(absl::StrCat(config.epochs(), " epochs"));
  return absl::StrJoin(parts, ", ");
}

}  // namespace glean::sweep
