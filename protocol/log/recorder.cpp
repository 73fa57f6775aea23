#include "protocol/log/recorder.hpp"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace alight::protocol::log {

std::string Recorder::open(const std::string& dir, const std::string& program, const std::string& config_snapshot,
                           const common::Clock& clock, const std::string& clock_name) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
  Header h;
  h.program = program;
  h.clock = clock_name;
  h.clock_at_start_ns = clock.now().count();
  h.unix_at_start_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
  h.config = config_snapshot;
  clock_ = &clock;
  const std::string base = program.substr(0, program.find(' '));
  // Two runs in one second (a campaign's) get a suffix rather than an error.
  for (int n = 0; n < 100; ++n) {
    // Built by append: GCC 12 for ARM warns falsely on "literal" + string&& (-Wrestrict, PR 105329).
    std::string name = base;
    name.append("-").append(stamp);
    if (n > 0) name.append("-").append(std::to_string(n));
    name.append(".alog");
    const std::string path = (std::filesystem::path(dir) / name).string();
    if (std::filesystem::exists(path)) continue;
    return writer_.open(path, h);
  }
  return dir + ": 100 logs of this second already";
}

void Recorder::message(uint32_t session, bool sent, const Message& m) {
  if (!clock_) return;
  writer_.append(MessageRecord{clock_->now().count(), sent ? Direction::kSent : Direction::kReceived, session, m});
}

void Recorder::mocap(const std::string& body, const vrpn::BodyPose& p) {
  if (!clock_) return;
  MocapRecord r;
  r.time_ns = p.receive_time_ns;
  r.body = body;
  r.p_world = p.p_world;
  r.q_world_body = p.q_world_body;
  r.v_world = p.v_world;
  r.velocity_valid = p.velocity_valid;
  r.server_time_s = p.server_time_s;
  writer_.append(r);
}

std::function<void(const vrpn::BodyPose&)> Recorder::pose_handler() {
  return [this](const vrpn::BodyPose& p) {
    if (is_open()) mocap(p.body == 0 ? "drone" : "target", p);
  };
}

void Recorder::event(const std::string& text) {
  if (!clock_) return;
  writer_.append(EventRecord{clock_->now().count(), text});
}

std::string config_snapshot(const std::vector<std::pair<std::string, std::string>>& named_files,
                            const std::vector<std::string>& overrides) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "files" << YAML::Value << YAML::BeginMap;
  for (const auto& [role, path] : named_files) {
    std::ifstream in(path);
    std::stringstream text;
    if (in) text << in.rdbuf();
    out << YAML::Key << role << YAML::Value << YAML::BeginMap << YAML::Key << "path" << YAML::Value << path
        << YAML::Key << "text" << YAML::Value << YAML::Literal << (in ? text.str() : "(could not be read)")
        << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "overrides" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : overrides) out << o;
  out << YAML::EndSeq << YAML::EndMap;
  return out.c_str();
}

}  // namespace alight::protocol::log
