#pragma once
// The one error a bad scenario or formation gives: every violation of a file, one message
// each, naming the file, line and column, the key path, the value and the rule, e.g.
//   my_run.yaml:12:7: agents[3].v = nan: must be finite

#include <stdexcept>
#include <string>
#include <vector>

namespace swarm {

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<std::string> messages);
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

}  // namespace swarm
