#include "bench/soak/proc_status.h"

#include <dirent.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace glean::soak {
namespace {

bool ReadText(const std::string& path, std::string* text) {
  std::ifstream in(path);
  if (!in) return false;
  std::stringstream s;
  s << in.rdbuf();
  *text = s.str();
  return true;
}

}  // namespace

absl::StatusOr<ProcStatus> ReadProcStatus(pid_t pid) {
  std::string text;
  if (!ReadText(absl::StrCat("/proc/", pid, "/status"), &text)) {
    return absl::NotFoundError(absl::StrCat("pid ", pid, ": no /proc/", pid, "/status"));
  }
  ProcStatus out;
  bool rss = false, threads = false;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (absl::ConsumePrefix(&line, "VmRSS:")) {
      // "   123456 kB"
      double kb = 0;
      rss = absl::SimpleAtod(absl::StripSuffix(absl::StripAsciiWhitespace(line), " kB"), &kb);
      out.rss_mb = kb / 1024.0;
    } else if (absl::ConsumePrefix(&line, "Threads:")) {
      threads = absl::SimpleAtoi(absl::StripAsciiWhitespace(line), &out.threads);
    }
  }
  if (!rss || !threads) {
    return absl::DataLossError(
        absl::StrCat("/proc/", pid,
                     "/status: no VmRSS or Threads line (the process may be a "
                     "zombie)"));
  }
  return out;
}

absl::StatusOr<pid_t> FindChild(const std::string& binary) {
  const std::string base = binary.substr(binary.rfind('/') + 1);
  const std::string comm_prefix = base.substr(0, 15);
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return absl::NotFoundError("/proc: cannot open");
  pid_t found = -1;
  while (dirent* e = ::readdir(proc)) {
    int pid = 0;
    if (!absl::SimpleAtoi(e->d_name, &pid)) continue;
    std::string stat, comm;
    if (!ReadText(absl::StrCat("/proc/", pid, "/stat"), &stat)) continue;
    if (!ReadText(absl::StrCat("/proc/", pid, "/comm"), &comm)) continue;
    // stat: "pid (comm) state ppid ..."; the comm may hold spaces, so split after its ')'.
    const size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::vector<std::string> fields = absl::StrSplit(stat.substr(close + 2), ' ');
    int ppid = 0;
    if (fields.size() < 2 || !absl::SimpleAtoi(fields[1], &ppid) || ppid != ::getpid()) continue;
    if (absl::StartsWith(comm_prefix, std::string(absl::StripTrailingAsciiWhitespace(comm)))) {
      found = pid;
      break;
    }
  }
  ::closedir(proc);
  if (found < 0) {
    return absl::NotFoundError(
        absl::StrCat("binary ", base, ": no child process of pid ", ::getpid(), " runs it"));
  }
  return found;
}

}  // namespace glean::soak
