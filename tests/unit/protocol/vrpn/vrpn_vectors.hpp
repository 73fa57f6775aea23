#pragma once

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

// Readers for the captured VRPN sessions in tests/data/vrpn/.
namespace alight::protocol::vrpn::testing {

inline std::string vector_dir(const std::string& session) {
  return std::string(ALIGHT_TEST_DATA_DIR) + "/vrpn/" + session;
}

inline std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read test vector " + path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// One row of decoded_tracker_messages.csv / expected_tracker_messages.csv.
struct ExpectedMessage {
  size_t offset = 0;
  uint32_t sec = 0, usec = 0;
  int32_t sender_id = 0;
  std::string sender_name;
  int32_t type_id = 0;
  std::string type_name;
  uint32_t seq = 0;
  int32_t sensor = 0, pad = 0;
  double v[3]{}, q[4]{}, dt = 0;  // q as x, y, z, w
  bool has_dt = false;
};

inline std::vector<ExpectedMessage> read_expected(const std::string& session) {
  const std::string dir = vector_dir(session);
  std::ifstream f(dir + "/expected_tracker_messages.csv");
  if (!f) f.open(dir + "/decoded_tracker_messages.csv");
  if (!f) throw std::runtime_error("no tracker listing in " + dir);
  std::vector<ExpectedMessage> out;
  std::string line;
  std::getline(f, line);  // column names
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) c.push_back(cell);
    if (line.back() == ',') c.emplace_back();
    if (c.size() != 20) throw std::runtime_error("bad row in " + dir + ": " + line);
    ExpectedMessage m;
    m.offset = std::stoul(c[0]);
    m.sec = static_cast<uint32_t>(std::stoul(c[3]));
    m.usec = static_cast<uint32_t>(std::stoul(c[4]));
    m.sender_id = std::stoi(c[5]);
    m.sender_name = c[6];
    m.type_id = std::stoi(c[7]);
    m.type_name = c[8];
    m.seq = static_cast<uint32_t>(std::stoul(c[9]));
    m.sensor = std::stoi(c[10]);
    m.pad = std::stoi(c[11]);
    // strtod reads Python's repr of a double back to the very same double.
    for (int i = 0; i < 3; ++i) m.v[i] = std::strtod(c[12 + i].c_str(), nullptr);
    for (int i = 0; i < 4; ++i) m.q[i] = std::strtod(c[15 + i].c_str(), nullptr);
    m.has_dt = !c[19].empty();
    if (m.has_dt) m.dt = std::strtod(c[19].c_str(), nullptr);
    out.push_back(m);
  }
  return out;
}

inline std::vector<size_t> read_datagram_sizes(const std::string& session) {
  std::ifstream f(vector_dir(session) + "/udp_server_to_client_datagram_sizes.txt");
  std::vector<size_t> out;
  size_t n;
  while (f >> n) out.push_back(n);
  return out;
}

inline bool is_udp_session(const std::string& session) { return session.find("udp") != std::string::npos; }

inline const std::vector<std::string>& all_sessions() {
  static const std::vector<std::string> s = {
      "01_spin_printdevices_tcp",     "02_spin_printdevices_udp",      "03_spin_minimal_tcp_client",
      "04_posegen_minimal_tcp_client", "05_posegen_printdevices_tcp", "06_posegen_printdevices_udp"};
  return s;
}

}  // namespace alight::protocol::vrpn::testing
