#include "common/config.hpp"

#include <fstream>
#include <sstream>

namespace alight::common {

namespace {

YAML::Node parse_root(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, "", "not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  if (root.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(name, "", "expected a mapping of sections at the top level");
  return root;
}

}  // namespace

Config Config::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", "cannot open the file for reading");
  std::stringstream buf;
  buf << in.rdbuf();
  return Config(parse_root(buf.str(), path), path);
}

Config Config::from_string(const std::string& yaml, const std::string& name) {
  return Config(parse_root(yaml, name), name);
}

void Config::add_overrides(const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    const std::string key = o.substr(0, eq);
    const auto dot = key.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == key.size()) {
      throw ConfigError("command line --set " + o, "", "expected section.key=value");
    }
    overrides_.push_back({key, o.substr(eq + 1), false});
  }
}

void Config::check_all_used() const {
  for (const auto& kv : root_) {
    const std::string section = kv.first.as<std::string>();
    if (!used_.contains(section)) {
      std::string known;
      for (const auto& s : used_) known += (known.empty() ? "" : ", ") + s;
      throw ConfigError(name_, section, "unknown section; this program reads: " + known);
    }
  }
  for (const auto& o : overrides_) {
    if (!o.used) {
      throw ConfigError("command line --set " + o.key + "=" + o.value, o.key,
                        "no such section or key in this program");
    }
  }
}

}  // namespace alight::common
