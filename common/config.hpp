#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/params.hpp"

namespace alight::common {

// One YAML configuration document (a mapping of sections) plus "section.key=value" overrides
// from the command line. Each part of a program reads its section through its ParamTable; at
// the end check_all_used() turns a section or an override nobody read into an error, so a typo
// fails at start-up instead of being ignored.
class Config {
 public:
  // Throws ConfigError naming the file when it cannot be read or is not a YAML mapping.
  static Config from_file(const std::string& path);
  static Config from_string(const std::string& yaml, const std::string& name);

  // Each override is "section.key=value"; throws ConfigError on a malformed one.
  void add_overrides(const std::vector<std::string>& overrides);

  template <class S>
  S get(const ParamTable<S>& table) {
    used_.insert(table.section());
    S s = table.load(root_[table.section()], name_, false);
    for (auto& [key, value, used] : overrides_) {
      const auto dot = key.find('.');
      if (key.substr(0, dot) != table.section()) continue;
      table.set(s, key.substr(dot + 1), value, "command line --set " + key + "=" + value);
      used = true;
    }
    table.validate(s, origin(table.section()));
    return s;
  }
  // Where a section's values came from, for an error about them: the file, "with the command
  // line's --set" where an override of the section was given.
  std::string origin(const std::string& section) const {
    for (const auto& o : overrides_)
      if (o.key.substr(0, o.key.find('.')) == section)
        return name_ + " with the command line's --set";
    return name_;
  }

  void check_all_used() const;
  const std::string& name() const { return name_; }

 private:
  Config(YAML::Node root, std::string name) : root_(std::move(root)), name_(std::move(name)) {}

  struct Override {
    std::string key;
    std::string value;
    bool used = false;
  };

  YAML::Node root_;
  std::string name_;
  std::set<std::string> used_;
  std::vector<Override> overrides_;
};

}  // namespace alight::common
