#include "config/scenario/yaml_reader.h"

#include <filesystem>
#include <fstream>
#include <system_error>

namespace swarm::yaml_reader {

YAML::Node LoadYaml(Diagnostics& diag, const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << diag.source() << ':' << e.mark.line + 1 << ':' << e.mark.column + 1
       << ": YAML syntax error: " << e.msg;
    throw ConfigError({os.str()});
  }
}

std::string ReadFile(const std::string& path) {
  // A directory opens as an empty stream, which would read as "document: must be a mapping".
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError({path + ": is a directory (a scenario or formation is a YAML file)"});
  }
  std::ifstream in(path);
  if (!in) throw ConfigError({path + ": cannot open file"});
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

YAML::Node NodeAtOrAncestor(const YAML::Node& root, const std::string& path) {
  // reset(), not operator=: a YAML::Node is a reference, and assigning to it would write
  // the child into the document.
  YAML::Node at;
  at.reset(root);
  std::size_t begin = 0;
  while (begin < path.size()) {
    const std::size_t end = std::min(path.find('.', begin), path.size());
    const std::string key = path.substr(begin, end - begin);
    if (!at.IsMap()) return at;
    // The const subscript: the non-const one would add the key to the document.
    const YAML::Node child = static_cast<const YAML::Node&>(at)[key];
    if (!child) return at;
    at.reset(child);
    begin = end + 1;
  }
  return at;
}

}  // namespace swarm::yaml_reader
