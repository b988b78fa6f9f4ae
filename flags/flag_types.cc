#include "flags/flag_types.h"

namespace glean::flags {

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

}  // namespace glean::flags
