#include "base/parse_flags.h"

#include <cstdlib>
#include <iostream>
#include <string>

#include "absl/flags/internal/parse.h"
#include "absl/flags/internal/usage.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "base/version.h"

namespace glean {
namespace {

// absl's own flags (--flagfile, --helpfull, ...) are defined in its absl/flags/ sources.
bool IsProgramFlagFile(absl::string_view file) { return !absl::StrContains(file, "absl/"); }

}  // namespace

std::vector<char*> ParseFlags(int argc, char** argv, absl::string_view program,
                              absl::string_view usage) {
  absl::SetProgramUsageMessage(usage);
  // absl matches flag files against the program's name (glean-server against server_main.cc
  // finds none); list the program's flags wherever they are defined instead.
  const std::string name(program);
  absl::FlagsUsageConfig config;
  config.contains_help_flags = IsProgramFlagFile;
  config.contains_helpshort_flags = config.contains_help_flags;
  config.version_string = [name] { return VersionLine(name) + "\n"; };
  absl::SetFlagsUsageConfig(config);
  // absl 20220623 exits 1 after --help; asked-for help is no error. The internal entry points
  // are the only way to parse without its usage handling in this version.
  std::vector<char*> positional = absl::flags_internal::ParseCommandLineImpl(
      argc, argv, absl::flags_internal::ArgvListAction::kRemoveParsedArgs,
      absl::flags_internal::UsageFlagsAction::kIgnoreUsage,
      absl::flags_internal::OnUndefinedFlag::kAbortIfUndefined);
  if (absl::flags_internal::HandleUsageFlags(std::cout, absl::ProgramUsageMessage()) != -1) {
    std::cout.flush();
    std::exit(0);
  }
  return positional;
}

}  // namespace glean
