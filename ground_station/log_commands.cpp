#include "ground_station/log_commands.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "common/clock.hpp"
#include "common/csv_field.hpp"
#include "common/shipped_files.hpp"
#include "ground_station/filter_tuning.hpp"
#include "ground_station/frame_handler.hpp"
#include "ground_station/ground_setup.hpp"
#include "ground_station/safe_names.hpp"
#include "protocol/log/flight_log.hpp"

namespace alight::ground_station {
namespace lg = protocol::log;

std::optional<lg::ReadStats> each_record(const std::string& file,
                                         const std::function<void(const lg::Record&)>& each,
                                         bool warn) {
  lg::Reader reader;
  std::string error;
  if (!reader.open(file, error)) {
    spdlog::critical("{}", error);
    return std::nullopt;
  }
  lg::Record r;
  while (reader.next(r)) each(r);
  if (warn) {
    for (const auto& w : reader.stats().warnings) spdlog::warn("{}: {}", file, w);
  }
  return reader.stats();
}

namespace {

// What a first pass over a ground-station log keeps: its header, the sequences the filter sees
// and the target's truth, but no pixels.
struct Pass {
  std::optional<lg::Header> header;
  std::unique_ptr<tuning::MocapTruth> truth = std::make_unique<tuning::MocapTruth>();  // the sequences point at it
  std::vector<tuning::Sequence> seqs;
};

std::optional<Pass> first_pass(const std::string& file, const std::function<void(const lg::Record&)>& also = {}) {
  Pass p;
  tuning::SequenceBuilder builder(*p.truth);
  bool first = true;
  const auto stats = each_record(file, [&](const lg::Record& r) {
    if (const auto* h = std::get_if<lg::Header>(&r); h && first) p.header = *h;
    first = false;
    builder.add(r);
    if (also) also(r);
  });
  if (!stats) return std::nullopt;
  p.seqs = builder.finish(file);
  return p;
}

int64_t time_of(const lg::Record& r) {
  return std::visit(
      [](const auto& x) -> int64_t {
        if constexpr (std::is_same_v<std::decay_t<decltype(x)>, lg::Header>) {
          return x.clock_at_start_ns;
        } else {
          return x.time_ns;
        }
      },
      r);
}

const char* dir_name(lg::Direction d) { return d == lg::Direction::kSent ? "sent" : "received"; }

struct AxisErrors {
  std::vector<double> e[2];
  void add(const Eigen::Vector2d& d) {
    e[0].push_back(d.x());
    e[1].push_back(d.y());
  }
  size_t n() const { return e[0].size(); }
  static double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0 : s / double(v.size());
  }
  static double rms(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return v.empty() ? 0 : std::sqrt(s / double(v.size()));
  }
  static double p95(std::vector<double> v) {
    if (v.empty()) return 0;
    for (auto& x : v) x = std::abs(x);
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(0.95 * double(v.size())))];
  }
};

}  // namespace

int run_log_info(const LogInfoOptions& o) {
  std::map<std::string, uint64_t> counts;
  std::map<std::string, std::pair<int64_t, int64_t>> gap;  // stream -> (last time, largest gap)
  int64_t first = INT64_MAX, last = INT64_MIN;
  std::optional<lg::Header> header;
  const auto stats = each_record(o.file, [&](const lg::Record& r) {
    std::string stream;
    if (const auto* h = std::get_if<lg::Header>(&r)) {
      header = *h;
      return;
    } else if (const auto* m = std::get_if<lg::MessageRecord>(&r)) {
      stream = std::string(protocol::name_of(protocol::type_of(m->message))) + " " + dir_name(m->direction);
    } else if (const auto* mo = std::get_if<lg::MocapRecord>(&r)) {
      stream = "mocap " + mo->body;
    } else {
      stream = "event";
    }
    const int64_t t = time_of(r);
    first = std::min(first, t);
    last = std::max(last, t);
    ++counts[stream];
    auto& [prev, largest] = gap.try_emplace(stream, t, 0).first->second;
    largest = std::max(largest, t - prev);
    prev = t;
  });
  if (!stats) return 1;
  std::printf("file        %s\n", o.file.c_str());
  if (header) {
    const std::time_t unix_s = static_cast<std::time_t>(header->unix_at_start_ns / 1'000'000'000);
    char when[64];
    std::tm utc{};
    gmtime_r(&unix_s, &utc);
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &utc);
    std::printf("program     %s (log format %u, protocol %u), started %s, clock %s\n", header->program.c_str(),
                header->format_version, header->protocol_version, when, header->clock.c_str());
  }
  const double duration = first <= last ? (last - first) * 1e-9 : 0;
  std::printf("duration    %.3f s, %llu records (%llu damaged, %llu of unknown types, %llu bytes cut at the end)\n",
              duration, static_cast<unsigned long long>(stats->records), static_cast<unsigned long long>(stats->corrupt),
              static_cast<unsigned long long>(stats->unknown), static_cast<unsigned long long>(stats->truncated_bytes));
  std::printf("\n  %-28s %8s %10s %12s\n", "stream", "count", "rate /s", "largest gap");
  for (const auto& [stream, n] : counts) {
    std::printf("  %-28s %8llu %10.1f %10.3f s\n", stream.c_str(), static_cast<unsigned long long>(n),
                duration > 0 ? double(n) / duration : 0.0, gap[stream].second * 1e-9);
  }
  return 0;
}

int run_log_export(const LogExportOptions& o) {
  std::error_code ec;
  std::filesystem::create_directories(o.csv_dir, ec);
  if (ec) {
    spdlog::critical("{}: {}", o.csv_dir, ec.message());
    return 1;
  }
  // Every row starts with its time three ways: seconds from the log's start, Unix time (both
  // through the header's pair of clocks; a log without its header keeps its clock's numbers) and
  // the recording process's own clock, which the other columns' stamps are on.
  lg::Header header;
  std::map<std::string, std::ofstream> files;
  const auto out = [&](const std::string& name, const char* header_line,
                       int64_t time_ns) -> std::ofstream& {
    auto [it, fresh] = files.try_emplace(name);
    if (fresh) {
      it->second.open(std::filesystem::path(o.csv_dir) / (name + ".csv"));
      it->second << "t_s,unix_time_ns,time_ns," << header_line << "\n";
      it->second.precision(9);
    }
    const int64_t since_start = time_ns - header.clock_at_start_ns;
    it->second << fmt::format(
        "{}{}.{:09d},{},{},", since_start < 0 ? "-" : "", std::abs(since_start) / 1'000'000'000,
        std::abs(since_start) % 1'000'000'000, header.unix_ns(time_ns), time_ns);
    return it->second;
  };
  SafeNames bodies;
  const auto stats = each_record(o.file, [&](const lg::Record& r) {
    if (const auto* h = std::get_if<lg::Header>(&r)) {
      header = *h;
    } else if (const auto* m = std::get_if<lg::MessageRecord>(&r)) {
      const std::string pre =
          std::string(dir_name(m->direction)) + "," + std::to_string(m->session);
      const int64_t t = m->time_ns;
      if (const auto* f = std::get_if<protocol::ImageFrame>(&m->message)) {
        out("images",
            "direction,session,capture_time_ns,frame_seq,width_px,height_px,format,bytes,pose_"
            "valid,x_m,y_m,z_m,qw,qx,qy,qz,"
            "vx_mps,vy_mps,vz_mps,altitude_valid,altitude_m",
            t)
            << pre << "," << f->capture_time_ns << "," << f->frame_seq << "," << f->width << ","
            << f->height << "," << int(f->format) << "," << f->pixels.size() << "," << f->pose_valid
            << "," << f->p_world_body.x() << "," << f->p_world_body.y() << ","
            << f->p_world_body.z() << "," << f->q_world_body.w() << "," << f->q_world_body.x()
            << "," << f->q_world_body.y() << "," << f->q_world_body.z() << ","
            << f->v_world_body.x() << "," << f->v_world_body.y() << "," << f->v_world_body.z()
            << "," << f->altitude_valid << "," << f->altitude_m << "\n";
      } else if (const auto* ts = std::get_if<protocol::TargetState>(&m->message)) {
        auto& s = out("target_states",
                      "direction,session,capture_time_ns,frame_seq,detected,filter_valid,marker_"
                      "used,marker_id,"
                      "meas_x_m,meas_y_m,meas_z_m,meas_psi_rad,"
                      "filt_x_m,filt_y_m,filt_z_m,filt_psi_rad,filt_vx_mps,filt_vy_mps,filt_vz_mps,"
                      "filt_omega_radps,"
                      "pred_x_m,pred_y_m,pred_z_m,pred_psi_rad,pred_vx_mps,pred_vy_mps,pred_vz_mps,"
                      "pred_omega_radps,N,"
                      "horizon_s,var_x_m2,var_y_m2,var_z_m2,var_psi_rad2,var_vx_m2ps2,var_vy_m2ps2,"
                      "var_vz_m2ps2,"
                      "var_omega_rad2ps2,decode_ns,detect_ns,pose_ns,filter_ns,total_ns",
                      t);
        s << pre << "," << ts->capture_time_ns << "," << ts->frame_seq << "," << ts->detected << ","
          << ts->filter_valid << "," << int(ts->marker_used) << "," << ts->marker_id;
        for (int i = 0; i < 4; ++i) s << "," << ts->measured[i];
        for (int i = 0; i < 8; ++i) s << "," << ts->filtered[i];
        for (int i = 0; i < 8; ++i) s << "," << ts->predicted[i];
        s << "," << int(ts->prediction_steps) << "," << ts->prediction_horizon_s;
        for (int i = 0; i < 8; ++i) s << "," << ts->covariance_diag[i];
        s << "," << ts->decode_ns << "," << ts->detect_ns << "," << ts->pose_ns << ","
          << ts->filter_ns << "," << ts->total_ns << "\n";
      } else if (const auto* te = std::get_if<protocol::Telemetry>(&m->message)) {
        out("telemetry",
            "direction,session,drone_time_ns,phase,phase_name,last_transition,loop_rate_hz,"
            "jitter_p50_us,jitter_p99_us,jitter_max_us,overruns,battery_v,battery_fraction,rtt_ms",
            t)
            << pre << "," << te->time_ns << "," << int(te->mission_phase) << ","
            << common::csv_field(te->phase_name) << "," << common::csv_field(te->last_transition)
            << "," << te->loop_rate_hz << "," << te->loop_jitter_p50_us << ","
            << te->loop_jitter_p99_us << "," << te->loop_jitter_max_us << "," << te->loop_overruns
            << "," << te->battery_v << "," << te->battery_fraction << "," << te->link_rtt_ms
            << "\n";
      } else if (const auto* c = std::get_if<protocol::Command>(&m->message)) {
        out("commands", "direction,session,command_id,kind,drone_id,accepted,reason", t)
            << pre << "," << c->command_id << "," << int(c->kind) << ","
            << common::csv_field(c->drone_id) << ",,\n";
      } else if (const auto* a = std::get_if<protocol::CommandAck>(&m->message)) {
        out("commands", "direction,session,command_id,kind,drone_id,accepted,reason", t)
            << pre << "," << a->command_id << "," << int(a->kind) << ",," << a->accepted << ","
            << common::csv_field(a->reason) << "\n";
      } else if (const auto* h = std::get_if<protocol::Hello>(&m->message)) {
        out("hellos", "direction,session,role,drone_id,camera_model_id,software", t)
            << pre << "," << int(h->role) << "," << common::csv_field(h->drone_id) << ","
            << common::csv_field(h->camera_model_id) << "," << common::csv_field(h->software)
            << "\n";
      } else if (const auto* hb = std::get_if<protocol::Heartbeat>(&m->message)) {
        out("heartbeats", "direction,session,send_time_ns,echo_time_ns,echo_hold_ns", t)
            << pre << "," << hb->send_time_ns << "," << hb->echo_time_ns << "," << hb->echo_hold_ns
            << "\n";
      }
    } else if (const auto* mo = std::get_if<lg::MocapRecord>(&r)) {
      // One file a body, so that each column is one body's.
      out("mocap_" + bodies.name_of(mo->body),
          "body,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,velocity_valid,server_time_s",
          mo->time_ns)
          << common::csv_field(mo->body) << "," << mo->p_world.x() << "," << mo->p_world.y() << ","
          << mo->p_world.z() << "," << mo->q_world_body.w() << "," << mo->q_world_body.x() << ","
          << mo->q_world_body.y() << "," << mo->q_world_body.z() << "," << mo->v_world.x() << ","
          << mo->v_world.y() << "," << mo->v_world.z() << "," << mo->velocity_valid
          << ","
          // Unix seconds from the mocap server: to the nanosecond, not to 9 significant digits.
          << fmt::format("{:.9f}", mo->server_time_s) << "\n";
    } else if (const auto* e = std::get_if<lg::EventRecord>(&r)) {
      out("events", "text", e->time_ns) << common::csv_field(e->text) << "\n";
    }
  });
  if (!stats) return 1;
  for (auto& [name, f] : files) {
    f.close();
    if (!f) {
      spdlog::critical("{}: cannot write {}.csv", o.csv_dir, name);
      return 1;
    }
    std::printf("%s/%s.csv\n", o.csv_dir.c_str(), name.c_str());
  }
  return 0;
}

int run_log_plot(const LogPlotOptions& o) {
  std::string out = o.out_dir;
  if (out.empty()) {
    out = o.file;
    if (out.size() > 5 && out.ends_with(".alog")) out.resize(out.size() - 5);
    out += "-plots";
  }
  const std::string csv = (std::filesystem::path(out) / "csv").string();
  if (const int rc = run_log_export({o.file, csv}); rc != 0) return rc;
  // The figures are matplotlib's, drawn by the shipped tools/plot_log.py with Debian's
  // interpreter (the python3 first on PATH may not see Debian's matplotlib).
  const std::string script = common::shipped_dir("tools") + "/plot_log.py";
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + csv + "' '" + out + "'";
  if (o.file.find('\'') != std::string::npos || out.find('\'') != std::string::npos) {
    spdlog::critical("log plot: a path with a quote in it is not supported");
    return 2;
  }
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    spdlog::critical("log plot: {} failed (exit status {})", script, rc);
    return 1;
  }
  return 0;
}

int run_replay(const ReplayOptions& o) {
  // First pass: the configuration, the live answers by session and frame (to compare with),
  // the frames' places on the truth's timeline as the tuner sees them. Second pass: the frames
  // themselves, one at a time.
  std::map<uint32_t, std::map<std::pair<int64_t, uint32_t>, protocol::TargetState>> live;
  const auto pass = first_pass(o.file, [&](const lg::Record& r) {
    if (const auto* m = std::get_if<lg::MessageRecord>(&r); m && m->direction == lg::Direction::kSent) {
      if (const auto* t = std::get_if<protocol::TargetState>(&m->message)) live[m->session][{t->capture_time_ns, t->frame_seq}] = *t;
    }
  });
  if (!pass) return 1;
  if (!pass->header) {
    spdlog::critical("{}: no header record: the configuration of the run is unknown", o.file);
    return 2;
  }
  const auto setup = setup_from_snapshot(pass->header->config, o.kf_file, o.overrides);
  const auto& seqs = pass->seqs;
  const auto& truth = *pass->truth;
  size_t total = 0;
  for (const auto& s : seqs) total += s.frames.size();
  if (total == 0) {
    spdlog::critical("{}: no camera frames received in this log: nothing to replay", o.file);
    return 1;
  }

  common::SteadyClock clock;  // only the per-stage timings use it, and they are not compared
  // vision: the measurement minus the truth at capture, over every detection; prediction:
  // ours, the prediction minus the truth at the time it predicts; paper: the paper's measure
  // (its section V-B), the truth minus the prediction at the same time, from the first
  // detection on.
  AxisErrors vision, estimate, prediction, paper;
  uint64_t detected = 0, identical = 0, compared = 0, switches = 0;
  const auto same_state = [](protocol::TargetState a, const protocol::TargetState& b) {
    a.decode_ns = b.decode_ns;
    a.detect_ns = b.detect_ns;
    a.pose_ns = b.pose_ns;
    a.filter_ns = b.filter_ns;
    a.total_ns = b.total_ns;
    return a == b;
  };
  struct Replaying {
    const tuning::Sequence& seq;
    std::unique_ptr<FrameHandler> handler;  // it holds a decoder that cannot move
    protocol::MarkerUsed last_marker = protocol::MarkerUsed::kNone;
    size_t next = 0;  // the sample of the next frame
    bool seen = false;  // the target has been detected
  };
  std::map<uint32_t, Replaying> sessions;
  for (const auto& seq : seqs) {
    sessions.try_emplace(seq.session, seq,
                         std::make_unique<FrameHandler>(clock, setup.camera, setup.layout, setup.extrinsics, setup.filter));
  }
  size_t done = 0;
  const auto replayed = each_record(
      o.file,
      [&](const lg::Record& r) {
        const auto* m = std::get_if<lg::MessageRecord>(&r);
        if (!m || m->direction != lg::Direction::kReceived) return;
        const auto* frame = std::get_if<protocol::ImageFrame>(&m->message);
        const auto it = sessions.find(m->session);
        if (!frame || it == sessions.end() || it->second.next >= it->second.seq.frames.size()) return;
        auto& [seq, handler, last_marker, next, seen] = it->second;
        const auto& s = seq.frames[next++];
        const auto a = handler->handle(*frame);
        detected += a.detected;
        seen = seen || a.detected;
        if (const auto tr = s.truth_time_ns ? truth.at(*s.truth_time_ns) : std::nullopt) {
          if (a.detected) vision.add((a.measured.head<2>() - tr->head<2>()).eval());
          if (seen && a.filter_valid) paper.add((tr->head<2>() - a.predicted.head<2>()).eval());
        }
        if (a.detected) {
          if (last_marker != protocol::MarkerUsed::kNone && last_marker != a.marker_used) ++switches;
          last_marker = a.marker_used;
        }
        const auto& answers = live[seq.session];
        if (const auto at = answers.find({a.capture_time_ns, a.frame_seq}); at != answers.end()) {
          ++compared;
          identical += same_state(a, at->second);
        }
        if (s.truth_time_ns && s.judged && a.filter_valid) {
          if (const auto tr = truth.at(*s.truth_time_ns)) estimate.add((a.filtered.head<2>() - tr->head<2>()).eval());
          const auto ahead = *s.truth_time_ns + static_cast<int64_t>(std::llround(a.prediction_horizon_s * 1e9));
          if (const auto tr = truth.at(ahead)) prediction.add((a.predicted.head<2>() - tr->head<2>()).eval());
        }
        if (++done % 200 == 0 || done == total) std::fprintf(stderr, "\rreplay: %zu/%zu frames", done, total);
      },
      false);
  if (!replayed) return 1;
  std::fprintf(stderr, "\n");
  std::printf("replayed    %zu frames of %zu session(s) with %s\n", total, seqs.size(), setup.kf_file.c_str());
  std::printf("detected    %.1f %% of frames, %llu marker switches\n", 100.0 * double(detected) / double(total),
              static_cast<unsigned long long>(switches));
  std::printf("live        %llu of %llu recorded answers identical to the replay's (timings aside)\n",
              static_cast<unsigned long long>(identical), static_cast<unsigned long long>(compared));
  if (estimate.n() == 0) {
    std::printf("truth       no mocap of the target in the log: no error figures\n");
  }
  for (const auto& [name, e] : {std::pair<const char*, const AxisErrors*>{"vision", &vision},
                                {"estimate", &estimate},
                                {"prediction", &prediction},
                                {"paper", &paper}}) {
    if (e->n() == 0) continue;
    std::printf("%-11s x mean %+.4f rms %.4f p95 %.4f m | y mean %+.4f rms %.4f p95 %.4f m (%zu samples)\n", name,
                AxisErrors::mean(e->e[0]), AxisErrors::rms(e->e[0]), AxisErrors::p95(e->e[0]), AxisErrors::mean(e->e[1]),
                AxisErrors::rms(e->e[1]), AxisErrors::p95(e->e[1]), e->n());
  }
  if (!o.json.empty()) {
    nlohmann::ordered_json j = {{"frames", total},
                                {"detected", detected},
                                {"marker_switches", switches},
                                {"compared", compared},
                                {"identical", identical}};
    for (const auto& [name, e] : {std::pair<const char*, const AxisErrors*>{"vision", &vision},
                                  {"estimate", &estimate},
                                  {"prediction", &prediction},
                                  {"paper", &paper}}) {
      j[name] = {{"samples", e->n()},
                 {"mean", {AxisErrors::mean(e->e[0]), AxisErrors::mean(e->e[1])}},
                 {"rms", {AxisErrors::rms(e->e[0]), AxisErrors::rms(e->e[1])}},
                 {"p95", {AxisErrors::p95(e->e[0]), AxisErrors::p95(e->e[1])}}};
    }
    std::ofstream js(o.json);
    js << j.dump(2) << "\n";
    if (!js) {
      spdlog::critical("{}: cannot write", o.json);
      return 1;
    }
  }
  return 0;
}

int run_tune(const TuneOptions& o) {
  tuning::TuningOptions opt;
  try {
    opt.space = tuning::parse_space(o.space.empty() ? tuning::kDefaultSpace : o.space);
  } catch (const std::invalid_argument& e) {
    spdlog::critical("--space: {}", e.what());
    return 2;
  }
  opt.holdout = o.holdout;
  opt.max_evals = o.max_evals;
  opt.jobs = o.jobs;
  std::vector<Pass> logs;
  std::vector<tuning::Sequence> seqs;
  for (const auto& f : o.files) {
    auto pass = first_pass(f);
    if (!pass) return 1;
    seqs.insert(seqs.end(), std::make_move_iterator(pass->seqs.begin()), std::make_move_iterator(pass->seqs.end()));
    logs.push_back(std::move(*pass));
  }
  estimation::FilterParams start;
  std::string start_name = o.kf_file;
  if (!o.kf_file.empty()) {
    auto kf = common::Config::from_file(common::config_path(o.kf_file));
    start = kf.get(estimation::filter_param_table());
    kf.check_all_used();
  } else {
    const auto& header = logs.front().header;
    if (!header) {
      spdlog::critical("{}: no header record, so no recorded preset to start from: give --kf", o.files.front());
      return 2;
    }
    const auto setup = setup_from_snapshot(header->config, "", {});
    start = setup.filter;
    start_name = setup.kf_file;
  }
  const auto all = [](size_t, int64_t) { return true; };
  if (tuning::prediction_error(start, seqs, all).n == 0) {
    spdlog::critical("nothing to judge: the logs need camera frames, the live answers, the target's mocap and the "
                     "drone's telemetry (a ground_station --record log of a flight with mocap)");
    return 1;
  }
  // The working directory's, not config/'s: an installed copy's config/ is the system's, and
  // --kf reads a preset from the working directory first.
  const std::string out = o.out.empty() ? "kf_tuned.yaml" : o.out;
  if (std::filesystem::exists(out) && !o.force) {
    spdlog::critical("{} exists: give --force to replace it, or --out another file", out);
    return 2;
  }
  std::fprintf(stderr, "tune: %zu sequence(s), start %s, holding out %s...\n", seqs.size(), start_name.c_str(),
               o.holdout > 0 ? "part" : "nothing");
  const auto r = tuning::tune(start, seqs, opt);
  const auto row = [](const char* name, const tuning::ErrorStats& train, const tuning::ErrorStats& held) {
    std::printf("  %-8s  %8.4f m  (x %+.4f, y %+.4f; %5zu)   %8.4f m  (x %+.4f, y %+.4f; %5zu)\n", name,
                train.rms_horizontal, train.mean.x(), train.mean.y(), train.n, held.rms_horizontal, held.mean.x(),
                held.mean.y(), held.n);
  };
  std::printf("prediction error RMS (mean x, y; samples), %zu evaluations; held out: %s\n", r.evaluations,
              r.held_out.c_str());
  std::printf("  %-8s  %-34s   %s\n", "", "training", "held out");
  row("start", r.train_before, r.held_before);
  row("tuned", r.train_after, r.held_after);
  const auto& b = r.best;
  std::printf("tuned: Q_p %.3g, Q_v %.3g, Q_psi %.3g, Q_omega %.3g, R_p %.3g, R_psi %.3g, P0 x%.3g, N %d, missed %s\n",
              b.Q[0], b.Q[4], b.Q[3], b.Q[7], b.R[0], b.R[3], start.P0[0] > 0 ? b.P0[0] / start.P0[0] : 1.0, b.N,
              b.missed == estimation::MissedDetectionPolicy::kHoldLast ? "hold_last" : "predict_only");
  char comment[512];
  std::snprintf(comment, sizeof comment,
                "Tuned by ground_station tune from %s on %zu sequence(s); held out %s.\n"
                "Prediction error RMS: training %.4f -> %.4f m, held out %.4f -> %.4f m.",
                start_name.c_str(), seqs.size(), r.held_out.c_str(), r.train_before.rms_horizontal,
                r.train_after.rms_horizontal, r.held_before.rms_horizontal, r.held_after.rms_horizontal);
  std::ofstream f(out);
  f << tuning::preset_yaml(b, comment);
  f.close();
  if (!f) {
    spdlog::critical("{}: cannot write", out);
    return 1;
  }
  std::printf("wrote %s (use it with --kf %s)\n", out.c_str(), out.c_str());
  if (!o.json.empty()) {
    const auto e = [](const tuning::ErrorStats& s) {
      return nlohmann::ordered_json{
          {"rms", s.rms_horizontal}, {"mean", {s.mean.x(), s.mean.y()}}, {"samples", s.n}};
    };
    const nlohmann::ordered_json j = {
        {"evaluations", r.evaluations},    {"train_before", e(r.train_before)},
        {"train_after", e(r.train_after)}, {"held_before", e(r.held_before)},
        {"held_after", e(r.held_after)},   {"out", out}};
    std::ofstream js(o.json);
    js << j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  }
  return 0;
}

}  // namespace alight::ground_station
