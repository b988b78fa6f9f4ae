#include "sweep/trial_runner.h"

#include <unistd.h>

#include "sweep/sweep_directory.h"

namespace glean::sweep {

std::vector<std::string> TrialCommand(const std::string& glean, const std::string& dir,
                                      const std::string& index, const std::string& threads) {
  return {glean, "sweep-trial", "--out", dir, "--trial", index, "--threads", threads};
}

std::vector<int> UnscoredTrials(const std::string& dir, const std::vector<int>& all) {
  std::vector<int> out;
  for (int i : all)
    if (::access(TrialResultPath(dir, i).c_str(), F_OK) != 0) out.push_back(i);
  return out;
}

}  // namespace glean::sweep
