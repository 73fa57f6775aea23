#include "ground_station/safe_names.hpp"

#include <cctype>

namespace alight::ground_station {

std::string SafeNames::name_of(const std::string& name) {
  if (const auto it = names_.find(name); it != names_.end()) return it->second;
  std::string safe;
  for (const char c : name) {
    safe +=
        std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' ? c : '_';
  }
  // Dots alone would still name a directory.
  if (safe.find_first_not_of('.') == std::string::npos) safe = "_" + safe;
  std::string unique = safe;
  for (int k = 2; taken_.count(unique); ++k) unique = safe + "_" + std::to_string(k);
  taken_.insert(unique);
  return names_[name] = unique;
}

}  // namespace alight::ground_station
