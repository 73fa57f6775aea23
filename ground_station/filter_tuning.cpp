#include "ground_station/filter_tuning.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <nlopt.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace alight::ground_station::tuning {
namespace {

namespace lg = protocol::log;
using estimation::FilterParams;
using estimation::MissedDetectionPolicy;

bool flies_on_prediction(const std::string& phase) {
  return phase.empty() || phase == "Align" || phase == "Descend" || phase == "Touchdown" || phase == "TargetLost" ||
         phase == "Search";
}

// Where each continuous dimension lives in FilterParams.
void set_dimension(FilterParams& p, const std::string& name, double v, const FilterParams& start) {
  if (name == "Q_p") {
    p.Q[0] = p.Q[1] = v;
  } else if (name == "Q_v") {
    p.Q[4] = p.Q[5] = v;
  } else if (name == "Q_psi") {
    p.Q[3] = v;
  } else if (name == "Q_omega") {
    p.Q[7] = v;
  } else if (name == "R_p") {
    p.R[0] = p.R[1] = p.R[2] = v;
  } else if (name == "R_psi") {
    p.R[3] = v;
  } else if (name == "P0") {
    p.P0 = start.P0 * v;  // a scale of the start's
  }
}

double start_value(const FilterParams& p, const std::string& name) {
  if (name == "Q_p") return p.Q[0];
  if (name == "Q_v") return p.Q[4];
  if (name == "Q_psi") return p.Q[3];
  if (name == "Q_omega") return p.Q[7];
  if (name == "R_p") return p.R[0];
  if (name == "R_psi") return p.R[3];
  return 1.0;  // P0: the start's own scale
}

std::string vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt::format("{}", v[i]);
  return s + "]";
}

}  // namespace

void SequenceBuilder::add(const lg::Record& r) {
  if (const auto* m = std::get_if<lg::MessageRecord>(&r)) {
    auto& seq = by_session_[m->session];
    if (m->direction == lg::Direction::kReceived) {
      if (const auto* f = std::get_if<protocol::ImageFrame>(&m->message)) {
        FrameSample s;
        s.capture_time_ns = f->capture_time_ns;
        s.truth_time_ns = last_target_ns_;
        s.judged = flies_on_prediction(phase_[m->session]);
        index_[{m->session, {f->capture_time_ns, f->frame_seq}}] = seq.frames.size();
        seq.frames.push_back(s);
      } else if (const auto* te = std::get_if<protocol::Telemetry>(&m->message)) {
        phase_[m->session] = te->phase_name;
      }
    } else if (const auto* t = std::get_if<protocol::TargetState>(&m->message)) {
      const auto it = index_.find({m->session, {t->capture_time_ns, t->frame_seq}});
      if (it != index_.end() && t->detected) seq.frames[it->second].measurement = t->measured;
    }
  } else if (const auto* mo = std::get_if<lg::MocapRecord>(&r); mo && mo->body == "target") {
    last_target_ns_ = static_cast<int64_t>(std::llround(mo->server_time_s * 1e9));
    truth_.add(*last_target_ns_, mo->p_world);
  }
}

std::vector<Sequence> SequenceBuilder::finish(const std::string& name) {
  truth_.sort();
  std::vector<Sequence> out;
  for (auto& [session, seq] : by_session_) {
    if (seq.frames.empty()) continue;
    // Judged from the first detection on, as the demo does.
    bool seen = false;
    for (auto& f : seq.frames) {
      seen = seen || f.measurement.has_value();
      f.judged = f.judged && seen;
    }
    seq.session = session;
    seq.name = name + " session " + std::to_string(session);
    seq.truth = &truth_;
    out.push_back(std::move(seq));
  }
  by_session_.clear();
  index_.clear();
  return out;
}

ErrorStats prediction_error(const FilterParams& p, const std::vector<Sequence>& seqs, const FrameFilter& select) {
  ErrorStats e;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sq = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < seqs.size(); ++k) {
    estimation::TargetFilter f(p);
    for (const auto& s : seqs[k].frames) {
      f.step(s.capture_time_ns, s.measurement);
      if (!s.judged || !s.truth_time_ns || !f.initialized() || !select(k, s.capture_time_ns)) continue;
      const auto ahead = *s.truth_time_ns + static_cast<int64_t>(std::llround(f.prediction_lead_s() * 1e9));
      const auto truth = seqs[k].truth->at(ahead);
      if (!truth) continue;
      const Eigen::Vector2d d = f.prediction().head<2>() - truth->head<2>();
      if (!d.allFinite()) continue;
      sum += d;
      sq += d.cwiseProduct(d);
      ++e.n;
    }
  }
  if (e.n == 0) return e;
  e.mean = sum / double(e.n);
  e.rms = (sq / double(e.n)).cwiseSqrt();
  e.rms_horizontal = std::sqrt(sq.sum() / double(e.n));
  return e;
}

std::vector<Dimension> parse_space(const std::string& spec) {
  static const std::vector<std::string> kContinuous = {"Q_p", "Q_v", "Q_psi", "Q_omega", "R_p", "R_psi", "P0"};
  std::vector<Dimension> out;
  std::stringstream ss(spec);
  std::string part;
  while (std::getline(ss, part, ',')) {
    if (part.empty()) continue;
    const auto eq = part.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("'" + part + "': expected NAME=LO:HI or missed=A|B");
    Dimension d;
    d.name = part.substr(0, eq);
    const std::string range = part.substr(eq + 1);
    if (d.name == "missed") {
      std::stringstream cs(range);
      std::string c;
      while (std::getline(cs, c, '|')) {
        if (c != "hold_last" && c != "predict_only") throw std::invalid_argument("missed: '" + c + "' is not hold_last or predict_only");
        d.choices.push_back(c);
      }
      if (d.choices.empty()) throw std::invalid_argument("missed: no choices");
      out.push_back(d);
      continue;
    }
    const auto colon = range.find(':');
    if (colon == std::string::npos) throw std::invalid_argument("'" + part + "': expected " + d.name + "=LO:HI");
    try {
      size_t used = 0;
      d.lo = std::stod(range.substr(0, colon), &used);
      d.hi = std::stod(range.substr(colon + 1), &used);
    } catch (const std::exception&) {
      throw std::invalid_argument("'" + part + "': LO and HI must be numbers");
    }
    const bool integer = d.name == "N";
    if (!integer && std::find(kContinuous.begin(), kContinuous.end(), d.name) == kContinuous.end()) {
      throw std::invalid_argument("'" + d.name + "': not a tunable (Q_p, Q_v, Q_psi, Q_omega, R_p, R_psi, P0, N, missed)");
    }
    if (!(d.lo <= d.hi) || (!integer && d.lo <= 0) || (integer && (d.lo < 1 || d.hi > 600 || d.lo != std::floor(d.lo) ||
                                                                    d.hi != std::floor(d.hi)))) {
      throw std::invalid_argument("'" + part + "': " +
                                  (integer ? std::string("N needs whole numbers 1 <= LO <= HI <= 600")
                                           : std::string("needs 0 < LO <= HI (the search is in log space)")));
    }
    out.push_back(d);
  }
  if (out.empty()) throw std::invalid_argument("an empty search space");
  return out;
}

TuningResult tune(const FilterParams& start, const std::vector<Sequence>& seqs, const TuningOptions& o) {
  // What is held out: whole sequences when there are several, else the end of the one.
  std::vector<bool> held_seq(seqs.size(), false);
  int64_t split_ns = INT64_MAX;
  TuningResult result;
  if (seqs.size() >= 2) {
    const size_t k = std::max<size_t>(1, static_cast<size_t>(std::lround(o.holdout * double(seqs.size()))));
    for (size_t i = seqs.size() - std::min(k, seqs.size() - 1); i < seqs.size(); ++i) held_seq[i] = true;
    result.held_out = std::to_string(std::count(held_seq.begin(), held_seq.end(), true)) + " of " +
                      std::to_string(seqs.size()) + " sequences";
  } else if (!seqs.empty()) {
    std::vector<int64_t> judged;
    for (const auto& f : seqs[0].frames) {
      if (f.judged) judged.push_back(f.capture_time_ns);
    }
    if (!judged.empty()) split_ns = judged[static_cast<size_t>((1.0 - o.holdout) * double(judged.size() - 1))];
    result.held_out = "the last " + std::to_string(static_cast<int>(std::lround(o.holdout * 100))) +
                      " % of the judged frames";
  }
  const FrameFilter train = [&](size_t k, int64_t t) { return !held_seq[k] && t < split_ns; };
  const FrameFilter held = [&](size_t k, int64_t t) { return held_seq[k] || t >= split_ns; };

  std::vector<const Dimension*> continuous;
  std::vector<int> ns{start.N};
  std::vector<MissedDetectionPolicy> policies{start.missed};
  for (const auto& d : o.space) {
    if (d.name == "N") {
      ns.clear();
      for (int n = static_cast<int>(d.lo); n <= static_cast<int>(d.hi); ++n) ns.push_back(n);
    } else if (d.name == "missed") {
      policies.clear();
      for (const auto& c : d.choices) {
        policies.push_back(c == "hold_last" ? MissedDetectionPolicy::kHoldLast : MissedDetectionPolicy::kPredictOnly);
      }
    } else {
      continuous.push_back(&d);
    }
  }
  struct Combo {
    int N;
    MissedDetectionPolicy missed;
  };
  std::vector<Combo> combos;
  for (const int n : ns) {
    for (const auto m : policies) combos.push_back({n, m});
  }

  std::mutex mu;
  double best_score = INFINITY;
  FilterParams best = start;
  std::atomic<size_t> evaluations{0};
  std::atomic<size_t> next{0};
  const auto params_at = [&](const Combo& c, const std::vector<double>& x) {
    FilterParams p = start;
    p.N = c.N;
    p.missed = c.missed;
    for (size_t i = 0; i < continuous.size(); ++i) set_dimension(p, continuous[i]->name, std::pow(10.0, x[i]), start);
    return p;
  };
  const auto worker = [&] {
    for (size_t i = next++; i < combos.size(); i = next++) {
      const Combo c = combos[i];
      std::vector<double> x(continuous.size()), lo(continuous.size()), hi(continuous.size());
      for (size_t d = 0; d < continuous.size(); ++d) {
        lo[d] = std::log10(continuous[d]->lo);
        hi[d] = std::log10(continuous[d]->hi);
        x[d] = std::clamp(std::log10(start_value(start, continuous[d]->name)), lo[d], hi[d]);
      }
      const auto objective = [&](const std::vector<double>& at) {
        ++evaluations;
        const auto e = prediction_error(params_at(c, at), seqs, train);
        return e.n == 0 ? 1e9 : e.rms_horizontal;
      };
      double score = objective(x);
      if (!continuous.empty()) {
        nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(continuous.size()));
        opt.set_lower_bounds(lo);
        opt.set_upper_bounds(hi);
        opt.set_maxeval(o.max_evals);
        opt.set_xtol_abs(1e-3);  // a thousandth of a decade
        using Fn = decltype(objective);
        opt.set_min_objective(
            [](const std::vector<double>& at, std::vector<double>&, void* data) { return (*static_cast<const Fn*>(data))(at); },
            const_cast<void*>(static_cast<const void*>(&objective)));
        try {
          opt.optimize(x, score);
        } catch (const std::exception&) {
          score = objective(x);  // a stop on round-off still leaves x at the best point seen
        }
      }
      std::lock_guard lock(mu);
      if (score < best_score) {
        best_score = score;
        best = params_at(c, x);
      }
    }
  };
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(combos.size())); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  result.best = best;
  result.evaluations = evaluations;
  result.train_before = prediction_error(start, seqs, train);
  result.held_before = prediction_error(start, seqs, held);
  result.train_after = prediction_error(best, seqs, train);
  result.held_after = prediction_error(best, seqs, held);
  return result;
}

std::string preset_yaml(const FilterParams& p, const std::string& comment) {
  std::string s;
  std::stringstream cs(comment);
  std::string line;
  while (std::getline(cs, line)) {
    // The comment names files, whose names may hold any byte: YAML ends a line at a carriage
    // return too, and what followed it would be read as keys.
    for (char& c : line) {
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t') c = '?';
    }
    s += "# " + line + "\n";
  }
  s += "kf:\n";
  s += fmt::format("  model: {}\n", p.model == estimation::MotionModel::kCoordinatedTurn
                                        ? "coordinated_turn"
                                        : "constant_velocity");
  s += "  x0: " + vec(p.x0) + "\n";
  s += "  P0: " + vec(p.P0) + "\n";
  s += "  Q: " + vec(p.Q) + "\n";
  s += "  R: " + vec(p.R) + "\n";
  s += fmt::format("  N: {}\n", p.N);
  s += fmt::format("  nominal_dt_s: {}\n", p.nominal_dt_s);
  s += fmt::format("  horizon_s: {}\n", p.horizon_s);
  s += fmt::format("  missed_detection: {}\n", p.missed == MissedDetectionPolicy::kHoldLast ? "hold_last" : "predict_only");
  s += fmt::format("  init: {}\n", p.init == estimation::FilterInit::kPreset ? "preset" : "first_measurement");
  s += fmt::format("  gating: {}\n", p.gating ? "true" : "false");
  s += fmt::format("  gate_nis: {}\n", p.gate_nis);
  s += fmt::format("  reset_after_s: {}\n", p.reset_after_s);
  s += fmt::format("  dt_min_s: {}\n", p.dt_min_s);
  s += fmt::format("  dt_max_s: {}\n", p.dt_max_s);
  return s;
}

}  // namespace alight::ground_station::tuning
