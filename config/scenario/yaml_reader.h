#pragma once
// The YAML toolkit of the scenario loader (internal to config/scenario): Diagnostics
// collects one message per bad value with file:line:col; MapReader reads a mapping's typed
// values with their rules and reports unknown and duplicate keys. Nothing here knows what
// a scenario is.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "config/scenario/config_error.h"
#include "config/scenario/did_you_mean.h"
#include "config/scenario/scalar_text.h"

namespace swarm::yaml_reader {

enum class Rule { kFinite, kPositive, kNonNegative };

// Collects messages for one source file.
class Diagnostics {
 public:
  explicit Diagnostics(std::string source) : source_(std::move(source)) {}

  void Report(const YAML::Node& near, const std::string& message) {
    std::ostringstream os;
    os << source_;
    if (near.IsDefined() && near.Mark().line >= 0) {
      os << ':' << near.Mark().line + 1 << ':' << near.Mark().column + 1;
    }
    os << ": " << message;
    messages_.push_back(os.str());
  }
  void ReportPlain(const std::string& message) { messages_.push_back(source_ + ": " + message); }

  bool ok() const { return messages_.empty(); }
  std::size_t count() const { return messages_.size(); }
  void ThrowIfAny() const {
    if (!messages_.empty()) throw ConfigError(messages_);
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> messages_;
};

// A YAML map at a key path. Reads typed values with their rules and reports unknown keys.
class MapReader {
 public:
  MapReader(Diagnostics& diag, YAML::Node node, std::string path)
      : diag_(diag), node_(std::move(node)), path_(std::move(path)) {
    if (!node_.IsMap()) {
      diag_.Report(node_, Label() + ": must be a mapping");
      valid_ = false;
      return;
    }
    // yaml-cpp keeps the first of duplicated keys silently; a duplicate is a mistake.
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      if (kv.first.IsScalar() && !seen.insert(kv.first.Scalar()).second) {
        diag_.Report(kv.first, Key(kv.first.Scalar()) + ": duplicate key");
      }
    }
  }
  ~MapReader() { ReportUnknownKeys(); }
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;

  bool valid() const { return valid_; }
  const YAML::Node& node() const { return node_; }
  std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  bool Has(const std::string& key) {
    if (!valid_) return false;
    used_.insert(key);
    return static_cast<bool>(node_[key]);
  }

  YAML::Node Child(const std::string& key) {
    used_.insert(key);
    return valid_ ? node_[key] : YAML::Node(YAML::NodeType::Undefined);
  }

  // A required or defaulted number.
  double Number(const std::string& key, std::optional<double> fallback, Rule rule) {
    const YAML::Node n = Child(key);
    if (!n) {
      if (!fallback) Missing(key, "a number");
      return fallback.value_or(0.0);
    }
    return CheckNumber(diag_, n, Key(key), rule, false);
  }

  double Angle(const std::string& key, std::optional<double> fallback) {
    const YAML::Node n = Child(key);
    if (!n) {
      if (!fallback) Missing(key, "an angle");
      return fallback.value_or(0.0);
    }
    return CheckNumber(diag_, n, Key(key), Rule::kFinite, true);
  }

  int PositiveInteger(const std::string& key, int fallback) {
    const YAML::Node n = Child(key);
    if (!n) return fallback;
    long value = 0;
    if (!n.IsScalar() || !ParseLongText(n.Scalar(), &value) || value < 1 || value > 1000000000) {
      diag_.Report(n, Key(key) + " = " + Text(n) + ": must be an integer >= 1");
      return fallback;
    }
    return static_cast<int>(value);
  }

  std::string String(const std::string& key, std::optional<std::string> fallback) {
    const YAML::Node n = Child(key);
    if (!n) {
      if (!fallback) Missing(key, "a string");
      return fallback.value_or("");
    }
    if (!n.IsScalar() || n.Scalar().empty()) {
      diag_.Report(n, Key(key) + " = " + Text(n) + ": must be a non-empty string");
      return fallback.value_or("");
    }
    return n.Scalar();
  }

  void Missing(const std::string& key, const std::string& what) {
    diag_.Report(node_, Key(key) + ": is required (" + what + ")");
  }

  static std::string Text(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    if (n.IsSequence()) return "[...]";
    if (n.IsMap()) return "{...}";
    return "null";
  }

  static double CheckNumber(Diagnostics& diag, const YAML::Node& n, const std::string& key,
                            Rule rule, bool angle) {
    double value = 0.0;
    bool parsed = false;
    if (n.IsScalar()) {
      parsed = angle ? ParseAngleText(n.Scalar(), &value) : ParseDoubleText(n.Scalar(), &value);
    }
    if (!parsed) {
      diag.Report(n, key + " = " + Text(n) + ": must be " +
                         (angle ? "an angle (a number or k*pi/m)" : "a number"));
      return 0.0;
    }
    if (!std::isfinite(value)) {
      diag.Report(n, key + " = " + Text(n) + ": must be finite");
      return 0.0;
    }
    if (rule == Rule::kPositive && !(value > 0.0)) {
      diag.Report(n, key + " = " + Text(n) + ": must be > 0");
    } else if (rule == Rule::kNonNegative && !(value >= 0.0)) {
      diag.Report(n, key + " = " + Text(n) + ": must be >= 0");
    }
    return value;
  }

 private:
  std::string Label() const { return path_.empty() ? "document" : path_; }

  void ReportUnknownKeys() {
    if (!valid_) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      if (used_.count(key) == 0) {
        // The keys this reader asked for are the ones it knows here.
        diag_.Report(kv.first,
                     Key(key) + ": unknown key" +
                         DidYouMean(key, std::vector<std::string>(used_.begin(), used_.end())));
      }
    }
  }

  Diagnostics& diag_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
  bool valid_ = true;
};

/// Parses YAML text; a syntax error is a ConfigError naming source:line:col.
YAML::Node LoadYaml(Diagnostics& diag, const std::string& text);
/// The whole file; a file that cannot be opened is a ConfigError.
std::string ReadFile(const std::string& path);
/// The node at a dotted key path under `root` ("controller.limits.v_max"), or the deepest
/// ancestor that exists (so a message about a missing key points at its parent).
YAML::Node NodeAtOrAncestor(const YAML::Node& root, const std::string& path);

}  // namespace swarm::yaml_reader
