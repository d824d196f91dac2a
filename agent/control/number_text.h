#pragma once
// Numbers in validation messages: every digit a double holds (17 significant), so a
// message names the exact value that broke a rule.

#include <sstream>
#include <string>

namespace swarm {

inline std::string NumberText(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace swarm
