#include "cli/command_line.h"

#include <csignal>
#include <cstdio>

#include "absl/strings/str_split.h"

namespace glean::cli {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

}  // namespace

int Report(const absl::Status& status) {
  if (status.ok()) return 0;
  std::fprintf(stderr, "glean: %s\n", std::string(status.message()).c_str());
  return status.code() == absl::StatusCode::kCancelled ? 130 : 1;
}

const std::atomic<bool>* StopOnSignals() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return &g_stop;
}

std::vector<std::string> CommaList(const std::string& text) {
  return absl::StrSplit(text, ',', absl::SkipEmpty());
}

const CLI::Validator& NotNegative() {
  static const CLI::Validator* validator = new CLI::Validator(
      [](std::string& text) {
        return !text.empty() && text[0] == '-' ? "'" + text + "' is negative; need an integer >= 0"
                                               : std::string();
      },
      "UINT");
  return *validator;
}

CLI::Option* AddDuration(CLI::App* app, const std::string& name, absl::Duration* out,
                         const std::string& description) {
  CLI::Option* option = app->add_option_function<std::string>(
      name,
      [name, out](const std::string& text) {
        if (!absl::ParseDuration(text, out)) {
          throw CLI::ValidationError(name, "'" + text +
                                               "' is not a duration (a number with a unit: 10m, "
                                               "1.5s, 300ms)");
        }
      },
      description);
  option->type_name("DURATION");
  option->default_str(absl::FormatDuration(*out));
  return option;
}

}  // namespace glean::cli
