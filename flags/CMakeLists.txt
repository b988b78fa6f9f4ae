# The command line every glean binary shares (glean::flags, CLI11): the parse with its exit codes
# and the flag types CLI11 lacks. Depends on CLI11 and abseil only.
glean_library(flags
  SOURCES flag_types.cc parse_command_line.cc
  PUBLIC CLI11::CLI11 absl::time
  PRIVATE absl::strings)

glean_test(flags_test SOURCES parse_command_line_test.cc LIBS glean::flags absl::strings)
