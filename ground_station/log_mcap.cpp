#include "ground_station/log_mcap.hpp"

#include <sodium.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "ground_station/log_commands.hpp"
#include "ground_station/mcap_writer.hpp"
#include "ground_station/safe_names.hpp"
#include "protocol/log/flight_log.hpp"

namespace alight::ground_station {
namespace {
namespace lg = protocol::log;
using nlohmann::json;

// Foxglove's schemas (docs.foxglove.dev, "Schemas"), as the JSON schemas its JSON encoding
// takes: the fields of each that the export writes.
json object(std::string title, json properties) {
  return {{"title", std::move(title)}, {"type", "object"}, {"properties", std::move(properties)}};
}
json number() { return {{"type", "number"}}; }
json integer() { return {{"type", "integer"}}; }
json string() { return {{"type", "string"}}; }
json boolean() { return {{"type", "boolean"}}; }
json bytes() { return {{"type", "string"}, {"contentEncoding", "base64"}}; }
json time_schema() { return object("time", {{"sec", integer()}, {"nsec", integer()}}); }
json vector3() {
  return object("foxglove.Vector3", {{"x", number()}, {"y", number()}, {"z", number()}});
}
json quaternion() {
  return object("foxglove.Quaternion",
                {{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}});
}
json numbers(size_t n) {
  return {{"type", "array"}, {"items", number()}, {"minItems", n}, {"maxItems", n}};
}

json compressed_image_schema() {
  return object("foxglove.CompressedImage", {{"timestamp", time_schema()},
                                             {"frame_id", string()},
                                             {"data", bytes()},
                                             {"format", string()}});
}
json raw_image_schema() {
  return object("foxglove.RawImage", {{"timestamp", time_schema()},
                                      {"frame_id", string()},
                                      {"width", integer()},
                                      {"height", integer()},
                                      {"encoding", string()},
                                      {"step", integer()},
                                      {"data", bytes()}});
}
json pose_in_frame_schema() {
  return object("foxglove.PoseInFrame",
                {{"timestamp", time_schema()},
                 {"frame_id", string()},
                 {"pose", object("foxglove.Pose",
                                 {{"position", vector3()}, {"orientation", quaternion()}})}});
}
json log_schema() {
  return object("foxglove.Log", {{"timestamp", time_schema()},
                                 {"level", integer()},
                                 {"message", string()},
                                 {"name", string()},
                                 {"file", string()},
                                 {"line", integer()}});
}
json target_state_schema() {
  return object("alight.TargetState", {{"capture_time_ns", integer()},
                                       {"frame_seq", integer()},
                                       {"detected", boolean()},
                                       {"filter_valid", boolean()},
                                       {"marker_used", string()},
                                       {"marker_id", integer()},
                                       {"measured", numbers(4)},
                                       {"filtered", numbers(8)},
                                       {"predicted", numbers(8)},
                                       {"prediction_steps", integer()},
                                       {"prediction_horizon_s", number()},
                                       {"covariance_diag", numbers(8)},
                                       {"total_ns", integer()}});
}
json telemetry_schema() {
  return object("alight.Telemetry", {{"time_ns", integer()},
                                     {"mission_phase", integer()},
                                     {"phase_name", string()},
                                     {"last_transition", string()},
                                     {"loop_rate_hz", number()},
                                     {"loop_jitter_p50_us", number()},
                                     {"loop_jitter_p99_us", number()},
                                     {"loop_jitter_max_us", number()},
                                     {"loop_overruns", integer()},
                                     {"battery_v", number()},
                                     {"battery_fraction", number()},
                                     {"link_rtt_ms", number()}});
}
json command_schema() {
  return object("alight.Command",
                {{"command_id", integer()}, {"kind", string()}, {"drone_id", string()}});
}
json command_ack_schema() {
  return object("alight.CommandAck", {{"command_id", integer()},
                                      {"kind", string()},
                                      {"accepted", boolean()},
                                      {"reason", string()}});
}

std::string_view marker_name(protocol::MarkerUsed m) {
  switch (m) {
    case protocol::MarkerUsed::kOuter:
      return "outer";
    case protocol::MarkerUsed::kInner:
      return "inner";
    case protocol::MarkerUsed::kJoint:
      return "joint";
    default:
      return "none";
  }
}
std::string_view command_name(protocol::CommandKind k) {
  switch (k) {
    case protocol::CommandKind::kStartMission:
      return "start";
    case protocol::CommandKind::kLand:
      return "land";
    case protocol::CommandKind::kAbort:
      return "abort";
    case protocol::CommandKind::kKill:
      return "kill";
  }
  return "unknown";
}

json stamp(uint64_t unix_ns) {
  return {{"sec", unix_ns / 1'000'000'000}, {"nsec", unix_ns % 1'000'000'000}};
}
json pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return {{"position", {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}},
          {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}
// A target's [x y z psi ...] as a pose: the heading is a turn about the world's z.
json target_pose(uint64_t unix_ns, const Eigen::VectorXd& s) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(s[3], Eigen::Vector3d::UnitZ()));
  return {{"timestamp", stamp(unix_ns)}, {"frame_id", "world"}, {"pose", pose(s.head<3>(), q)}};
}
template <int N>
json array_of(const Eigen::Matrix<double, N, 1>& v) {
  json a = json::array();
  for (int i = 0; i < N; ++i) a.push_back(v[i]);
  return a;
}
std::string base64(const std::vector<uint8_t>& bin) {
  std::string out(sodium_base64_ENCODED_LEN(bin.size(), sodium_base64_VARIANT_ORIGINAL), '\0');
  sodium_bin2base64(out.data(), out.size(), bin.data(), bin.size(), sodium_base64_VARIANT_ORIGINAL);
  out.pop_back();  // its terminating NUL
  return out;
}
// JSON text of a message: a string that is not UTF-8 (a body name, a reason as sent) keeps its
// place with U+FFFD where its bad bytes were; a non-finite number is null.
std::string text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

class Export {
 public:
  explicit Export(McapWriter& w) : w_(w) {
    const auto schema = [&](const json& s) {
      return w_.add_schema(s["title"].get<std::string>(), "jsonschema", text(s));
    };
    pose_schema_ = schema(pose_in_frame_schema());
    compressed_ = w_.add_channel(schema(compressed_image_schema()), "/camera", "json");
    raw_ = w_.add_channel(schema(raw_image_schema()), "/camera/raw", "json");
    measured_ = w_.add_channel(pose_schema_, "/target/measured", "json");
    filtered_ = w_.add_channel(pose_schema_, "/target/filtered", "json");
    predicted_ = w_.add_channel(pose_schema_, "/target/predicted", "json");
    target_state_ = w_.add_channel(schema(target_state_schema()), "/target_state", "json");
    telemetry_ = w_.add_channel(schema(telemetry_schema()), "/telemetry", "json");
    commands_ = w_.add_channel(schema(command_schema()), "/commands", "json");
    acks_ = w_.add_channel(schema(command_ack_schema()), "/command_acks", "json");
    events_ = w_.add_channel(schema(log_schema()), "/events", "json");
  }

  void add(const lg::Record& r) {
    if (const auto* h = std::get_if<lg::Header>(&r)) {
      header_ = *h;
    } else if (const auto* m = std::get_if<lg::MessageRecord>(&r)) {
      message(*m);
    } else if (const auto* mo = std::get_if<lg::MocapRecord>(&r)) {
      const uint64_t t = unix_ns(mo->time_ns);
      write(mocap_channel(mo->body), t,
            {{"timestamp", stamp(t)},
             {"frame_id", "world"},
             {"pose", pose(mo->p_world, mo->q_world_body)}});
    } else if (const auto* e = std::get_if<lg::EventRecord>(&r)) {
      const uint64_t t = unix_ns(e->time_ns);
      write(events_, t,
            {{"timestamp", stamp(t)},
             {"level", 2},
             {"message", e->text},
             {"name", header_.program},
             {"file", ""},
             {"line", 0}});
    }
  }

 private:
  // MCAP's times are unsigned: a time before 1970 (a header-less log's clock gone wrong) is 0.
  uint64_t unix_ns(int64_t t) const {
    const int64_t u = header_.unix_ns(t);
    return u > 0 ? static_cast<uint64_t>(u) : 0;
  }
  void write(uint16_t channel, uint64_t t, const json& j) { w_.write(channel, t, t, text(j)); }
  uint16_t mocap_channel(const std::string& body) {
    if (const auto it = bodies_.find(body); it != bodies_.end()) return it->second;
    return bodies_[body] = w_.add_channel(pose_schema_, "/mocap/" + names_.name_of(body), "json");
  }
  void message(const lg::MessageRecord& m) {
    const uint64_t t = unix_ns(m.time_ns);
    if (const auto* f = std::get_if<protocol::ImageFrame>(&m.message)) {
      if (f->format == protocol::PixelFormat::kJpeg) {
        write(compressed_, t,
              {{"timestamp", stamp(t)},
               {"frame_id", "camera"},
               {"data", base64(f->pixels)},
               {"format", "jpeg"}});
      } else {
        const bool uyvy = f->format == protocol::PixelFormat::kUyvy;
        write(raw_, t,
              {{"timestamp", stamp(t)},
               {"frame_id", "camera"},
               {"width", f->width},
               {"height", f->height},
               {"encoding", uyvy ? "uyvy" : "mono8"},
               {"step", (uyvy ? 2 : 1) * f->width},
               {"data", base64(f->pixels)}});
      }
    } else if (const auto* s = std::get_if<protocol::TargetState>(&m.message)) {
      if (s->detected) write(measured_, t, target_pose(t, s->measured));
      if (s->filter_valid) {
        write(filtered_, t, target_pose(t, s->filtered));
        write(predicted_, t, target_pose(t, s->predicted));
      }
      write(target_state_, t,
            {{"capture_time_ns", s->capture_time_ns},
             {"frame_seq", s->frame_seq},
             {"detected", s->detected},
             {"filter_valid", s->filter_valid},
             {"marker_used", marker_name(s->marker_used)},
             {"marker_id", s->marker_id},
             {"measured", array_of(s->measured)},
             {"filtered", array_of(s->filtered)},
             {"predicted", array_of(s->predicted)},
             {"prediction_steps", s->prediction_steps},
             {"prediction_horizon_s", s->prediction_horizon_s},
             {"covariance_diag", array_of(s->covariance_diag)},
             {"total_ns", s->total_ns}});
    } else if (const auto* te = std::get_if<protocol::Telemetry>(&m.message)) {
      write(telemetry_, t,
            {{"time_ns", te->time_ns},
             {"mission_phase", te->mission_phase},
             {"phase_name", te->phase_name},
             {"last_transition", te->last_transition},
             {"loop_rate_hz", te->loop_rate_hz},
             {"loop_jitter_p50_us", te->loop_jitter_p50_us},
             {"loop_jitter_p99_us", te->loop_jitter_p99_us},
             {"loop_jitter_max_us", te->loop_jitter_max_us},
             {"loop_overruns", te->loop_overruns},
             {"battery_v", te->battery_v},
             {"battery_fraction", te->battery_fraction},
             {"link_rtt_ms", te->link_rtt_ms}});
    } else if (const auto* c = std::get_if<protocol::Command>(&m.message)) {
      write(commands_, t,
            {{"command_id", c->command_id},
             {"kind", command_name(c->kind)},
             {"drone_id", c->drone_id}});
    } else if (const auto* a = std::get_if<protocol::CommandAck>(&m.message)) {
      write(acks_, t,
            {{"command_id", a->command_id},
             {"kind", command_name(a->kind)},
             {"accepted", a->accepted},
             {"reason", a->reason}});
    }
  }

  McapWriter& w_;
  uint16_t pose_schema_ = 0, compressed_ = 0, raw_ = 0, measured_ = 0, filtered_ = 0,
           predicted_ = 0;
  uint16_t target_state_ = 0, telemetry_ = 0, commands_ = 0, acks_ = 0, events_ = 0;
  std::map<std::string, uint16_t> bodies_;
  SafeNames names_;
  lg::Header header_;
};

}  // namespace

int run_log_export_mcap(const LogMcapOptions& o) {
  if (std::filesystem::exists(o.out) && !o.force) {
    spdlog::critical("log export: {} exists (--force replaces it)", o.out);
    return 2;
  }
  // Written beside it and renamed when whole: a log that cannot be read, or a full disk,
  // leaves the file that was there as it was.
  const std::string part = o.out + ".part";
  McapWriter writer;
  if (const auto error = writer.open(part, true, "", "alight ground_station"); !error.empty()) {
    spdlog::critical("log export: {}", error);
    return 1;
  }
  Export exporter(writer);
  const auto stats = each_record(o.file, [&](const lg::Record& r) { exporter.add(r); });
  const auto error = writer.close();
  std::error_code ec;
  if (stats && error.empty()) std::filesystem::rename(part, o.out, ec);
  if (!stats || !error.empty() || ec) {
    if (!error.empty()) spdlog::critical("log export: {}", error);
    if (ec) spdlog::critical("log export: {}: {}", o.out, ec.message());
    std::filesystem::remove(part, ec);
    return 1;
  }
  spdlog::info("log export: {} messages into {}", writer.messages(), o.out);
  return 0;
}

}  // namespace alight::ground_station
