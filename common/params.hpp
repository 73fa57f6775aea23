#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <charconv>
#include <concepts>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

// Parameters are declared once: key, member of a plain struct, default, unit,
// range and description. Loading validates every value and fails with the file, the key and
// what was expected; algorithms only ever see the plain struct.
namespace alight::common {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& where, const std::string& key, const std::string& message)
      : std::runtime_error(where + ": " + (key.empty() ? "" : "key '" + key + "': ") + message),
        where_(where),
        key_(key) {}
  const std::string& where() const { return where_; }
  const std::string& key() const { return key_; }

 private:
  std::string where_;
  std::string key_;
};

namespace detail {

// Text -> value for the types a parameter may have. Returns nullopt when the text is not of the
// type; the caller words the error.
template <class T>
std::optional<T> parse_text(std::string_view text) {
  if constexpr (std::is_same_v<T, std::string>) {
    return std::string(text);
  } else if constexpr (std::is_same_v<T, bool>) {
    if (text == "true" || text == "yes" || text == "on" || text == "1") return true;
    if (text == "false" || text == "no" || text == "off" || text == "0") return false;
    return std::nullopt;
  } else if constexpr (std::is_integral_v<T>) {
    T v{};
    const auto* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (r.ec != std::errc{} || r.ptr != end) return std::nullopt;
    return v;
  } else if constexpr (std::is_floating_point_v<T>) {
    // from_chars for double is in GCC 11+, but it rejects a leading '+', which YAML allows.
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    T v{};
    const auto* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (r.ec != std::errc{} || r.ptr != end) return std::nullopt;
    return v;
  } else {
    static_assert(sizeof(T) == 0, "unsupported parameter type");
  }
}

template <class T>
std::string type_name() {
  if constexpr (std::is_same_v<T, std::string>) return "a string";
  else if constexpr (std::is_same_v<T, bool>) return "true or false";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else return "a number";
}

template <class T>
std::string to_text(const T& v) {
  if constexpr (std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else {
    std::ostringstream s;
    s << v;
    return s.str();
  }
}

template <class T>
struct IsVector : std::false_type {};
template <class U>
struct IsVector<std::vector<U>> : std::true_type {};

// A fixed-size Eigen column vector is a list of exactly N numbers.
template <class T>
struct IsFixedVector : std::false_type {};
template <int N>
struct IsFixedVector<Eigen::Matrix<double, N, 1>> : std::true_type {
  static constexpr int size = N;
};

template <class T>
struct ElemOf {
  using type = T;
};
template <class U>
struct ElemOf<std::vector<U>> {
  using type = U;
};
template <int N>
struct ElemOf<Eigen::Matrix<double, N, 1>> {
  using type = double;
};

}  // namespace detail

// Inclusive bounds of a numeric parameter (for a vector: of each element).
template <class T>
struct Range {
  std::optional<T> min;
  std::optional<T> max;
};

template <class S>
class ParamTable {
 public:
  explicit ParamTable(std::string section) : section_(std::move(section)) {}

  const std::string& section() const { return section_; }

  // A scalar (bool, integer, floating point or string) or a std::vector of numbers.
  // The member may belong to a base of S (type_identity keeps it out of deduction).
  template <class T>
  ParamTable& add(std::string key, std::type_identity_t<T S::*> member, T def, std::string unit, std::string description,
                  Range<typename detail::ElemOf<T>::type> range = {}) {
    using Elem = typename detail::ElemOf<T>::type;
    const std::string q = qualified(key);
    Entry e;
    e.key = key;
    e.unit = std::move(unit);
    e.description = std::move(description);
    e.set_default = [member, def](S& s) { s.*member = def; };
    e.expected = expected_text<T, Elem>(range);
    e.default_text = text_of<T>(def);
    e.from_yaml = [member, range, q](S& s, const YAML::Node& n, const std::string& where) {
      s.*member = parse_node<T, Elem>(n, range, where, q);
    };
    e.from_text = [member, range, q](S& s, std::string_view t, const std::string& where) {
      s.*member = parse_text_checked<T, Elem>(t, range, where, q);
    };
    entries_.push_back(std::move(e));
    return *this;
  }

  // One of a fixed set of names, stored as an enum (or any copyable type).
  template <class E>
  ParamTable& add_choice(std::string key, E S::*member, E def,
                         std::vector<std::pair<std::string, E>> choices, std::string description) {
    Entry e;
    e.key = key;
    e.description = std::move(description);
    e.set_default = [member, def](S& s) { s.*member = def; };
    std::string names;
    for (const auto& [name, value] : choices) {
      names += (names.empty() ? "" : ", ") + name;
      if (value == def) e.default_text = name;
    }
    e.expected = "one of: " + names;
    auto parse = [member, choices, expected = e.expected, q = qualified(key)](
                     S& s, std::string_view t, const std::string& where) {
      for (const auto& [name, value] : choices) {
        if (name == t) {
          s.*member = value;
          return;
        }
      }
      throw ConfigError(where, q, "expected " + expected + ", got '" + std::string(t) + "'");
    };
    e.from_text = parse;
    e.from_yaml = [parse, q = qualified(key)](S& s, const YAML::Node& n, const std::string& where) {
      if (!n.IsScalar()) throw ConfigError(where, q, "expected a name, got a " + kind(n));
      parse(s, n.Scalar(), where);
    };
    entries_.push_back(std::move(e));
    return *this;
  }

  // A condition on the loaded values (across keys, or beyond a range), checked after the file
  // and the command-line overrides are applied; `key` names where the error is reported.
  ParamTable& require(std::string key, std::function<bool(const S&)> ok, std::string expected) {
    checks_.push_back({std::move(key), std::move(ok), std::move(expected)});
    return *this;
  }

  void validate(const S& s, const std::string& where) const {
    for (const auto& c : checks_) {
      if (!c.ok(s)) throw ConfigError(where, qualified(c.key), "expected " + c.expected);
    }
  }

  S defaults() const {
    S s{};
    for (const auto& e : entries_) e.set_default(s);
    return s;
  }

  // Reads this section's mapping (a null node means "all defaults"). Keys this table does not
  // declare are errors: a typo must not silently fall back to a default. With check, the
  // require() conditions are checked too (Config checks them after the overrides instead).
  S load(const YAML::Node& node, const std::string& where, bool check = true) const {
    S s = defaults();
    if (!node || node.IsNull()) {
      if (check) validate(s, where);
      return s;
    }
    if (!node.IsMap()) throw ConfigError(where, section_, "expected a mapping of keys, got a " + kind(node));
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      const Entry* e = find(key);
      if (e == nullptr) throw ConfigError(where, qualified(key), "unknown key; known keys: " + known_keys());
      e->from_yaml(s, kv.second, where);
    }
    if (check) validate(s, where);
    return s;
  }

  // Applies one "key=value" override (key without the section prefix).
  void set(S& s, std::string_view key, std::string_view value, const std::string& where) const {
    const Entry* e = find(key);
    if (e == nullptr) {
      throw ConfigError(where, qualified(std::string(key)), "unknown key; known keys: " + known_keys());
    }
    e->from_text(s, value, where);
  }

  bool has(std::string_view key) const { return find(key) != nullptr; }

  // One line a parameter: key, default, unit, expected values, description.
  std::string describe() const {
    std::string out;
    for (const auto& e : entries_) {
      out += "  " + qualified(e.key) + " = " + e.default_text + (e.unit.empty() ? "" : " " + e.unit) +
             "  (" + e.expected + ")  " + e.description + "\n";
    }
    return out;
  }

 private:
  struct Entry {
    std::string key, unit, description, expected, default_text;
    std::function<void(S&)> set_default;
    std::function<void(S&, const YAML::Node&, const std::string&)> from_yaml;
    std::function<void(S&, std::string_view, const std::string&)> from_text;
  };

  static std::string kind(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Map: return "mapping";
      case YAML::NodeType::Sequence: return "sequence";
      case YAML::NodeType::Scalar: return "scalar";
      default: return "null";
    }
  }

  std::string qualified(const std::string& key) const { return section_ + "." + key; }

  const Entry* find(std::string_view key) const {
    for (const auto& e : entries_) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }

  std::string known_keys() const {
    std::string out;
    for (const auto& e : entries_) out += (out.empty() ? "" : ", ") + e.key;
    return out;
  }

  template <class T, class Elem>
  static std::string expected_text(const Range<Elem>& r) {
    std::string base;
    if constexpr (detail::IsFixedVector<T>::value) {
      // append, not "literal" + string&&: GCC 12 for ARM warns falsely there (-Wrestrict, PR 105329).
      base = std::string("a list of ").append(std::to_string(detail::IsFixedVector<T>::size)).append(" numbers");
    } else if constexpr (detail::IsVector<T>::value) {
      base = "a list of " + detail::type_name<Elem>().substr(detail::type_name<Elem>().find(' ') + 1) + "s";
    } else {
      base = detail::type_name<T>();
    }
    if constexpr (std::is_arithmetic_v<Elem> && !std::is_same_v<Elem, bool>) {
      if (r.min && r.max) return base + " in [" + detail::to_text(*r.min) + ", " + detail::to_text(*r.max) + "]";
      if (r.min) return base + " >= " + detail::to_text(*r.min);
      if (r.max) return base + " <= " + detail::to_text(*r.max);
    }
    return base;
  }

  template <class T>
  static std::string text_of(const T& v) {
    if constexpr (detail::IsVector<T>::value || detail::IsFixedVector<T>::value) {
      std::string out = "[";
      for (size_t i = 0; i < static_cast<size_t>(v.size()); ++i) out += (i ? ", " : "") + detail::to_text(v[i]);
      return out + "]";
    } else {
      return detail::to_text(v);
    }
  }

  template <class Elem>
  static Elem checked_scalar(std::string_view t, const Range<Elem>& r, const std::string& where,
                             const std::string& key, const std::string& expected) {
    const auto v = detail::parse_text<Elem>(t);
    if (!v) throw ConfigError(where, key, "expected " + expected + ", got '" + std::string(t) + "'");
    if constexpr (std::is_floating_point_v<Elem>) {
      if (*v != *v || *v == std::numeric_limits<Elem>::infinity() || *v == -std::numeric_limits<Elem>::infinity()) {
        throw ConfigError(where, key, "expected a finite number, got '" + std::string(t) + "'");
      }
    }
    if constexpr (std::is_arithmetic_v<Elem> && !std::is_same_v<Elem, bool>) {
      if ((r.min && *v < *r.min) || (r.max && *v > *r.max)) {
        throw ConfigError(where, key, "expected " + expected + ", got '" + std::string(t) + "'");
      }
    }
    return *v;
  }

  template <class T, class Elem>
  static T parse_text_checked(std::string_view t, const Range<Elem>& r, const std::string& where,
                               const std::string& key) {
    const std::string expected = expected_text<T, Elem>(r);
    if constexpr (detail::IsFixedVector<T>::value) {
      const auto list = parse_text_checked<std::vector<double>, double>(t, r, where, key);
      if (list.size() != static_cast<size_t>(detail::IsFixedVector<T>::size)) {
        throw ConfigError(where, key, "expected " + expected + ", got " + std::to_string(list.size()));
      }
      return T(Eigen::Map<const T>(list.data()));
    } else if constexpr (detail::IsVector<T>::value) {
      // Command-line form: "1,2,3" or "[1, 2, 3]".
      std::string text(t);
      if (!text.empty() && text.front() == '[' && text.back() == ']') text = text.substr(1, text.size() - 2);
      T out;
      std::stringstream ss(text);
      std::string item;
      while (std::getline(ss, item, ',')) {
        const auto b = item.find_first_not_of(' ');
        const auto e = item.find_last_not_of(' ');
        if (b == std::string::npos) throw ConfigError(where, key, "expected " + expected + ", got '" + std::string(t) + "'");
        out.push_back(checked_scalar<Elem>(std::string_view(item).substr(b, e - b + 1), r, where, key, expected));
      }
      return out;
    } else {
      return checked_scalar<Elem>(t, r, where, key, expected);
    }
  }

  template <class T, class Elem>
  static T parse_node(const YAML::Node& n, const Range<Elem>& r, const std::string& where,
                       const std::string& key) {
    const std::string expected = expected_text<T, Elem>(r);
    if constexpr (detail::IsFixedVector<T>::value) {
      const auto list = parse_node<std::vector<double>, double>(n, r, where, key);
      if (list.size() != static_cast<size_t>(detail::IsFixedVector<T>::size)) {
        throw ConfigError(where, key, "expected " + expected + ", got " + std::to_string(list.size()));
      }
      return T(Eigen::Map<const T>(list.data()));
    } else if constexpr (detail::IsVector<T>::value) {
      if (!n.IsSequence()) throw ConfigError(where, key, "expected " + expected + ", got a " + kind(n));
      T out;
      for (const auto& item : n) {
        if (!item.IsScalar()) throw ConfigError(where, key, "expected " + expected + ", got a nested " + kind(item));
        out.push_back(checked_scalar<Elem>(item.Scalar(), r, where, key, expected));
      }
      return out;
    } else {
      if (!n.IsScalar()) throw ConfigError(where, key, "expected " + expected + ", got a " + kind(n));
      return checked_scalar<Elem>(n.Scalar(), r, where, key, expected);
    }
  }

  struct Check {
    std::string key;
    std::function<bool(const S&)> ok;
    std::string expected;
  };

  std::string section_;
  std::vector<Entry> entries_;
  std::vector<Check> checks_;
};

}  // namespace alight::common
