#include "config/scenario/scalar_text.h"

#include <cmath>
#include <cstdlib>

#include "agent/control/geometry.h"

namespace swarm {

bool ParseDoubleText(const std::string& text, double* value) {
  // YAML's special floats, then strict strtod on the whole text.
  if (text == ".nan" || text == ".NaN" || text == ".NAN" || text == "nan" || text == "NaN") {
    *value = std::nan("");
    return true;
  }
  if (text == ".inf" || text == "+.inf" || text == ".Inf" || text == "inf") {
    *value = HUGE_VAL;
    return true;
  }
  if (text == "-.inf" || text == "-.Inf" || text == "-inf") {
    *value = -HUGE_VAL;
    return true;
  }
  // strtod would also take hex floats and "infinity": not YAML numbers.
  if (text.empty() || text.find_first_of("xXnN") != std::string::npos) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

bool ParseLongText(const std::string& text, long* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtol(text.c_str(), &end, 10);
  return end == text.c_str() + text.size();
}

bool ParseAngleText(const std::string& text, double* value) {
  if (ParseDoubleText(text, value)) return true;
  // [sign][coefficient][*]pi[/divisor], spaces ignored.
  std::string s;
  for (char ch : text) {
    if (ch != ' ' && ch != '\t') s += ch;
  }
  const std::size_t at = s.find("pi");
  if (at == std::string::npos) return false;
  std::string head = s.substr(0, at);
  const std::string tail = s.substr(at + 2);
  double sign = 1.0;
  if (!head.empty() && (head[0] == '-' || head[0] == '+')) {
    sign = head[0] == '-' ? -1.0 : 1.0;
    head.erase(0, 1);
  }
  if (!head.empty() && head.back() == '*') {
    head.pop_back();
    if (head.empty()) return false;  // "*pi"
  }
  double coefficient = 1.0;
  if (!head.empty() && (head[0] == '-' || head[0] == '+' || !ParseDoubleText(head, &coefficient) ||
                        !std::isfinite(coefficient))) {
    return false;
  }
  double divisor = 1.0;
  if (!tail.empty()) {
    if (tail[0] != '/' || !ParseDoubleText(tail.substr(1), &divisor) || !std::isfinite(divisor) ||
        divisor == 0.0 || tail[1] == '-' || tail[1] == '+') {
      return false;
    }
  }
  *value = sign * coefficient * kPi / divisor;
  return true;
}

}  // namespace swarm
