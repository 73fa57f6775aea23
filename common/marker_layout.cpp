#include "common/marker_layout.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iterator>
#include <set>

#include "common/params.hpp"

namespace alight::common {

std::array<Eigen::Vector3d, 4> MarkerLayout::corners(size_t i) const {
  const MarkerSpec& m = markers[i];
  const double h = m.side_m / 2;
  const double c = std::cos(m.rotation_rad), s = std::sin(m.rotation_rad);
  std::array<Eigen::Vector3d, 4> out;
  const Eigen::Vector2d local[4] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d p(c * local[k].x() - s * local[k].y(), s * local[k].x() + c * local[k].y());
    out[k] = Eigen::Vector3d(m.center_m.x() + p.x(), m.center_m.y() + p.y(), 0);
  }
  return out;
}

const MarkerSpec* MarkerLayout::find(int id) const {
  for (const auto& m : markers) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

double MarkerLayout::plate_half_width_m() const {
  double reach = 0, cell = 0;
  for (size_t i = 0; i < markers.size(); ++i) {
    // Half-extent of a rotated square along x or y: (side / 2) (|cos| + |sin|).
    const double half = markers[i].side_m / 2 *
                        (std::abs(std::cos(markers[i].rotation_rad)) + std::abs(std::sin(markers[i].rotation_rad)));
    reach = std::max(reach, std::max(std::abs(markers[i].center_m.x()), std::abs(markers[i].center_m.y())) + half);
    cell = std::max(cell, cell_m(i));
  }
  return reach + quiet_zone_cells * cell;
}

namespace {
// OpenCV's predefined dictionaries, in the order of its enum (DICT_4X4_50 = 0, ...).
constexpr const char* kDictionaries[] = {
    "DICT_4X4_50", "DICT_4X4_100", "DICT_4X4_250", "DICT_4X4_1000", "DICT_5X5_50", "DICT_5X5_100",
    "DICT_5X5_250", "DICT_5X5_1000", "DICT_6X6_50", "DICT_6X6_100", "DICT_6X6_250", "DICT_6X6_1000",
    "DICT_7X7_50", "DICT_7X7_100", "DICT_7X7_250", "DICT_7X7_1000"};
}  // namespace

int MarkerLayout::dictionary_id() const {
  for (int i = 0; i < static_cast<int>(std::size(kDictionaries)); ++i) {
    if (dictionary == kDictionaries[i]) return i;
  }
  return -1;
}

MarkerLayout default_earuco_layout() {
  MarkerLayout l;
  l.markers = {{190, 0.285, {0, 0}, 0}, {979, 0.05, {0, 0}, 0}};
  return l;
}

MarkerLayout load_marker_layout(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path, "", "cannot open the marker layout for reading");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", "not valid YAML: " + e.msg);
  }
  MarkerLayout l;
  auto number = [&](const YAML::Node& n, const std::string& key) {
    if (!n || !n.IsScalar()) throw ConfigError(path, key, "expected a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(path, key, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) throw ConfigError(path, key, "expected a finite number");
    return v;
  };
  if (root["dictionary"]) l.dictionary = root["dictionary"].as<std::string>();
  const int dict = l.dictionary_id();
  if (dict < 0) throw ConfigError(path, "dictionary", "expected one of OpenCV's DICT_NXN_M names (N 4 to 7, M 50, 100, 250 or 1000), got '" + l.dictionary + "'");
  l.marker_bits = 4 + dict / 4;
  if (root["quiet_zone_cells"]) {
    l.quiet_zone_cells = number(root["quiet_zone_cells"], "quiet_zone_cells");
    if (l.quiet_zone_cells < 1) throw ConfigError(path, "quiet_zone_cells", "expected at least 1 (the outer marker is not detected without a white margin)");
  }
  const YAML::Node ms = root["markers"];
  if (!ms || !ms.IsSequence() || ms.size() == 0) throw ConfigError(path, "markers", "expected a non-empty list");
  std::set<int> ids;
  for (size_t i = 0; i < ms.size(); ++i) {
    const std::string k = "markers[" + std::to_string(i) + "]";
    MarkerSpec m;
    const double id = number(ms[i]["id"], k + ".id");
    const int max_id = std::stoi(l.dictionary.substr(l.dictionary.rfind('_') + 1)) - 1;
    if (id != std::floor(id) || id < 0 || id > max_id) {
      throw ConfigError(path, k + ".id", "expected an integer id in [0, " + std::to_string(max_id) + "] for " + l.dictionary);
    }
    m.id = static_cast<int>(id);
    if (!ids.insert(m.id).second) throw ConfigError(path, k + ".id", "id " + std::to_string(m.id) + " appears twice");
    m.side_m = number(ms[i]["side_m"], k + ".side_m");
    if (m.side_m <= 0.005 || m.side_m > 5) throw ConfigError(path, k + ".side_m", "expected a side in (0.005, 5] m");
    if (ms[i]["center_m"]) {
      const YAML::Node c = ms[i]["center_m"];
      if (!c.IsSequence() || c.size() != 2) throw ConfigError(path, k + ".center_m", "expected [x, y] in metres");
      m.center_m = {number(c[0], k + ".center_m"), number(c[1], k + ".center_m")};
    }
    if (ms[i]["rotation_deg"]) m.rotation_rad = number(ms[i]["rotation_deg"], k + ".rotation_deg") * M_PI / 180;
    for (const auto& kv : ms[i]) {
      const auto key = kv.first.as<std::string>();
      if (key != "id" && key != "side_m" && key != "center_m" && key != "rotation_deg") {
        throw ConfigError(path, k + "." + key, "unknown key; known keys: id, side_m, center_m, rotation_deg");
      }
    }
    l.markers.push_back(m);
  }
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (key != "dictionary" && key != "quiet_zone_cells" && key != "markers") {
      throw ConfigError(path, key, "unknown key; known keys: dictionary, quiet_zone_cells, markers");
    }
  }
  return l;
}

}  // namespace alight::common
