#include "views.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <sstream>

#include "format.h"

namespace dtgrasp::cli {

namespace {

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

/// `text` padded with spaces to `width` columns, on the left (right-aligned) or right.
std::string Pad(const std::string& text, std::size_t width, bool right) {
  const std::size_t w = DisplayWidth(text);
  if (w >= width) return text;
  const std::string fill(width - w, ' ');
  return right ? fill + text : text + fill;
}

/// The first `width` columns of `text`.
std::string Clip(const std::string& text, std::size_t width) {
  std::size_t columns = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80 && columns++ == width) return text.substr(0, i);
  }
  return text;
}

/// A table: each column as wide as its widest cell, at most max_width[c] (0: no limit;
/// longer cells are truncated), one space between columns, no trailing spaces.
struct Table {
  std::vector<std::string> header;
  std::vector<bool> right;
  std::vector<std::size_t> max_width;
  std::vector<std::vector<std::string>> rows;

  /// Limits columns `shrink` (truncated, at least 8 wide each) so that a line is at most
  /// `width` columns when the other columns allow it: the room the others leave goes to
  /// the narrowest first, each taking what it needs up to an even share of what is left.
  void Fit(std::vector<std::size_t> shrink, std::size_t width) {
    const auto natural = [&](std::size_t c) {
      std::size_t w = DisplayWidth(header[c]);
      for (const auto& row : rows) w = std::max(w, DisplayWidth(row[c]));
      return w;
    };
    std::size_t fixed = header.size() - 1;  // separators
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (std::find(shrink.begin(), shrink.end(), c) == shrink.end()) fixed += natural(c);
    }
    std::size_t room = width > fixed ? width - fixed : 0;
    std::sort(shrink.begin(), shrink.end(), [&](std::size_t a, std::size_t b) { return natural(a) < natural(b); });
    for (std::size_t i = 0; i < shrink.size(); ++i) {
      const std::size_t w = std::max<std::size_t>(8, std::min(natural(shrink[i]), room / (shrink.size() - i)));
      max_width[shrink[i]] = w;
      room = room > w ? room - w : 0;
    }
  }

  std::string Render() const {
    std::vector<std::vector<std::string>> cells;
    cells.push_back(header);
    for (const auto& row : rows) cells.push_back(row);
    std::vector<std::size_t> widths(header.size(), 0);
    for (auto& row : cells) {
      for (std::size_t c = 0; c < row.size(); ++c) {
        if (max_width[c] > 0 && DisplayWidth(row[c]) > max_width[c]) row[c] = Truncate(row[c], max_width[c]);
        widths[c] = std::max(widths[c], DisplayWidth(row[c]));
      }
    }
    std::string out;
    for (const auto& row : cells) {
      std::string line;
      for (std::size_t c = 0; c < row.size(); ++c) {
        if (c > 0) line += ' ';
        line += Pad(row[c], widths[c], right[c]);
      }
      while (!line.empty() && line.back() == ' ') line.pop_back();
      out += line + "\n";
    }
    return out;
  }
};

std::vector<std::string> JobRow(const messages::JobStatus& s) {
  const bool simulated = s.candidates_simulated > 0;
  return {s.job_id,
          std::string(messages::ToString(s.state)),
          s.level > 0 ? std::to_string(s.level) + "/" + std::to_string(s.level_count) : "-",
          s.candidates_generated > 0
              ? std::to_string(s.candidates_simulated) + "/" + std::to_string(s.candidates_generated)
              : "-",
          simulated ? Fixed(s.best_quality, 4) : "-",
          s.state == messages::JobState::kSimulating ? Fixed(s.rate, 0) : "-",
          FormatDuration(EtaSeconds(s))};
}

Table JobTableOf(const std::vector<messages::JobStatus>& jobs, std::size_t id_width) {
  Table t{{"JOB", "STAGE", "LEVEL", "DONE/TOTAL", "BEST ε", "SIM/S", "ETA"},
          {false, false, true, true, true, true, true},
          {id_width, 0, 0, 0, 0, 0, 0},
          {}};
  for (const auto& s : jobs) t.rows.push_back(JobRow(s));
  return t;
}

std::string Seen(std::int64_t now_us, std::int64_t stamp_us) {
  return FormatDuration(std::max<double>(0.0, static_cast<double>(now_us - stamp_us) / 1e6));
}

std::string UtcTime(std::int64_t us) {
  const std::time_t seconds = static_cast<std::time_t>(us / 1000000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%SZ", &utc);
  return stamp;
}

}  // namespace

std::size_t DisplayWidth(std::string_view text) {
  return static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string Truncate(std::string_view text, std::size_t width) {
  const std::string s(text);
  if (DisplayWidth(s) <= width) return s;
  if (width < 3) width = 3;
  // Keep more of the head (host, pid) than of the tail (the random suffix).
  const std::size_t keep = width - 1, tail = keep / 3, head = keep - tail;
  std::size_t cut = s.size();
  for (std::size_t columns = 0; cut > 0 && columns < tail;) {
    --cut;
    if ((static_cast<unsigned char>(s[cut]) & 0xC0) != 0x80) ++columns;
  }
  return Clip(s, head) + "…" + s.substr(cut);
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-";
  const auto s = static_cast<long long>(std::llround(seconds));
  char buffer[32];
  if (s < 60) {
    std::snprintf(buffer, sizeof buffer, "%llds", s);
  } else if (s < 3600) {
    std::snprintf(buffer, sizeof buffer, "%lldm%02llds", s / 60, s % 60);
  } else if (s < 86400) {
    std::snprintf(buffer, sizeof buffer, "%lldh%02lldm", s / 3600, s % 3600 / 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lldd%02lldh", s / 86400, s % 86400 / 3600);
  }
  return buffer;
}

double EtaSeconds(const messages::JobStatus& s) {
  if (s.state != messages::JobState::kSimulating || !(s.rate > 0) ||
      s.candidates_generated < s.candidates_simulated) {
    return -1.0;
  }
  return static_cast<double>(s.candidates_generated - s.candidates_simulated) / s.rate;
}

std::string ProgressLine(const messages::JobStatus& s) {
  std::string out(messages::ToString(s.state));
  if (s.state != messages::JobState::kSimulating || s.level == 0) return out;
  if (s.refine_tasks > 0) {
    return out + ", refining the best grasps: " + std::to_string(s.refined) + "/" + std::to_string(s.refine_tasks) +
           " refined in " + std::to_string(s.refinement_simulations) + " simulations, best ε " +
           Fixed(s.best_quality, 3) + ", " + Fixed(s.rate, 0) + " sim/s";
  }
  std::size_t done = s.candidates_simulated, total = s.candidates_generated;
  if (!s.levels.empty() && s.levels.back().level == s.level) {
    done = s.levels.back().simulated;
    total = s.levels.back().generated;
  }
  return out + " level " + std::to_string(s.level) + " (" + std::to_string(s.round) + "/" +
         std::to_string(s.level_count) + "): " + std::to_string(done) + "/" + std::to_string(total) +
         " candidates, best ε " + Fixed(s.best_quality, 3) + ", " + Fixed(s.rate, 0) + " sim/s";
}

std::string JsonString(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string JobTable(const std::vector<messages::JobStatus>& jobs, std::size_t id_width) {
  return JobTableOf(jobs, id_width).Render();
}

std::string JobDetail(const messages::JobStatus& s) {
  std::string out = JobTable({s}, 0);
  for (const auto& l : s.levels) {
    out += "  level " + std::to_string(l.level) + ": " + std::to_string(l.simulated) + "/" +
           std::to_string(l.generated) + " simulated, " + std::to_string(l.stable) + " stable, best ε " +
           Fixed(l.best_epsilon, 4) + "\n";
  }
  if (!s.message.empty()) out += s.message + "\n";
  return out;
}

std::string JobJson(const messages::JobStatus& s) {
  std::ostringstream j;
  j << "{\"job_id\":" << JsonString(s.job_id) << ",\"state\":" << JsonString(messages::ToString(s.state))
    << ",\"level\":" << s.level << ",\"round\":" << s.round << ",\"level_count\":" << s.level_count
    << ",\"candidates_generated\":" << s.candidates_generated
    << ",\"candidates_simulated\":" << s.candidates_simulated << ",\"grasps_stable\":" << s.grasps_stable
    << ",\"best_quality\":" << JsonNumber(s.best_quality) << ",\"rate\":" << JsonNumber(s.rate) << ",\"eta_s\":";
  const double eta = EtaSeconds(s);
  j << (eta >= 0 ? JsonNumber(eta) : "null") << ",\"levels\":[";
  for (std::size_t i = 0; i < s.levels.size(); ++i) {
    const auto& l = s.levels[i];
    j << (i > 0 ? "," : "") << "{\"level\":" << l.level << ",\"generated\":" << l.generated
      << ",\"simulated\":" << l.simulated << ",\"stable\":" << l.stable
      << ",\"best_epsilon\":" << JsonNumber(l.best_epsilon) << "}";
  }
  j << "],\"message\":" << JsonString(s.message) << ",\"stamp_us\":" << s.stamp_us << "}";
  return j.str();
}

std::string JobsJson(const std::vector<messages::JobStatus>& jobs) {
  std::string out = "[";
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (i > 0) out += ',';
    out += JobJson(jobs[i]);
  }
  return out + "]";
}

namespace {

std::string PoseJson(const Eigen::Isometry3d& X) {
  std::string out = "{\"rotation\":[";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (r + c > 0) out += ',';
      out += JsonNumber(X.linear()(r, c));
    }
  }
  out += "],\"translation\":[";
  for (int i = 0; i < 3; ++i) {
    if (i > 0) out += ',';
    out += JsonNumber(X.translation()[i]);
  }
  return out + "]}";
}

std::string VectorJson(const Eigen::Vector3d& v) {
  std::string out = "[";
  out += JsonNumber(v.x());
  out += ',';
  out += JsonNumber(v.y());
  out += ',';
  out += JsonNumber(v.z());
  return out + "]";
}

}  // namespace

std::string GraspSetJson(const messages::GraspSet& set) {
  const planner::PlanStats& s = set.stats;
  std::ostringstream j;
  j << "{\"job_id\":" << JsonString(set.job_id) << ",\"state\":" << JsonString(messages::ToString(set.state))
    << ",\"message\":" << JsonString(set.message) << ",\"stats\":{\"generated\":" << s.generated
    << ",\"simulated\":" << s.simulated << ",\"start_in_collision\":" << s.start_in_collision
    << ",\"missed\":" << s.missed << ",\"not_force_closure\":" << s.not_force_closure
    << ",\"quality_failed\":" << s.quality_failed << ",\"force_closure\":" << s.force_closure
    << ",\"stable\":" << s.stable << ",\"quality_fallbacks\":" << s.quality_fallbacks
    << ",\"flat_nodes\":" << s.flat_nodes << ",\"start_blocked\":" << s.start_blocked
    << ",\"approach_blocked\":" << s.approach_blocked << ",\"final_blocked\":" << s.final_blocked << ",\"distinct\":" << s.distinct
    << ",\"distinct_stable\":" << s.distinct_stable << ",\"best_epsilon\":" << JsonNumber(s.best_epsilon)
    << ",\"greedy_stopped\":" << (s.greedy_stopped ? "true" : "false")
    << ",\"budget_reached\":" << (s.budget_reached ? "true" : "false") << "},\"mesh_hash\":"
    << JsonString(set.mesh_hash) << ",\"archive_path\":" << JsonString(set.archive_path)
    << ",\"stamp_us\":" << set.stamp_us << ",\"grasps\":[";
  for (std::size_t i = 0; i < set.grasps.size(); ++i) {
    const planner::Grasp& g = set.grasps[i];
    j << (i > 0 ? "," : "") << "{\"rank\":" << g.rank << ",\"candidate\":" << JsonString(g.id.ToString())
      << ",\"level\":" << g.level << ",\"node\":" << g.node << ",\"epsilon\":" << JsonNumber(g.epsilon)
      << ",\"volume\":" << (g.volume ? JsonNumber(*g.volume) : "null") << ",\"stable\":"
      << (g.stable ? "true" : "false") << ",\"cluster_size\":" << g.cluster_size
      << ",\"X_OH_start\":" << PoseJson(g.candidate.X_OH) << ",\"X_OH\":" << PoseJson(g.result.X_OH)
      << ",\"joint_values\":[";
    for (std::size_t k = 0; k < g.result.joint_values.size(); ++k) {
      j << (k > 0 ? "," : "") << JsonNumber(g.result.joint_values[k]);
    }
    j << "],\"contacts\":[";
    for (std::size_t k = 0; k < g.result.contacts.size(); ++k) {
      const sim::Contact& c = g.result.contacts[k];
      j << (k > 0 ? "," : "") << "{\"p_OC\":" << VectorJson(c.p_OC) << ",\"nhat_OC\":" << VectorJson(c.nhat_OC)
        << ",\"link\":" << JsonString(c.link_name) << "}";
    }
    j << "]}";
  }
  j << "]}";
  return j.str();
}

std::string_view ToString(messages::WorkerState state) {
  switch (state) {
    case messages::WorkerState::kStarting: return "starting";
    case messages::WorkerState::kIdle: return "idle";
    case messages::WorkerState::kBusy: return "busy";
    case messages::WorkerState::kStopping: return "stopping";
  }
  return "?";
}

std::string WorkerTable(const std::vector<messages::WorkerStatus>& workers, std::int64_t now_us) {
  Table t{{"WORKER", "HOST", "PID", "STATE", "JOB", "BUSY/SLOTS", "EVAL/S", "DONE", "SEEN"},
          {false, false, true, false, false, true, true, true, true},
          std::vector<std::size_t>(9, 0),
          {}};
  for (const auto& w : workers) {
    t.rows.push_back({w.worker_id, w.host, std::to_string(w.pid), std::string(ToString(w.state)),
                      w.job_id.empty() ? "-" : w.job_id, std::to_string(w.busy) + "/" + std::to_string(w.slots),
                      Fixed(w.rate, 1), std::to_string(w.candidates_done), Seen(now_us, w.stamp_us)});
  }
  return t.Render();
}

std::string WorkerJson(const messages::WorkerStatus& w, std::int64_t now_us) {
  std::ostringstream j;
  j << "{\"worker_id\":" << JsonString(w.worker_id) << ",\"host\":" << JsonString(w.host) << ",\"pid\":" << w.pid
    << ",\"state\":" << JsonString(ToString(w.state)) << ",\"job_id\":" << JsonString(w.job_id)
    << ",\"busy\":" << w.busy << ",\"slots\":" << w.slots << ",\"threads\":" << w.threads
    << ",\"batches_done\":" << w.batches_done << ",\"candidates_done\":" << w.candidates_done
    << ",\"rate\":" << JsonNumber(w.rate) << ",\"started_us\":" << w.started_us << ",\"stamp_us\":" << w.stamp_us
    << ",\"seen_s\":" << JsonNumber(std::max<double>(0.0, static_cast<double>(now_us - w.stamp_us) / 1e6)) << "}";
  return j.str();
}

std::string WorkersJson(const std::vector<messages::WorkerStatus>& workers, std::int64_t now_us) {
  std::string out = "[";
  for (std::size_t i = 0; i < workers.size(); ++i) {
    if (i > 0) out += ',';
    out += WorkerJson(workers[i], now_us);
  }
  return out + "]";
}

std::string RenderMonitor(const MonitorSnapshot& snapshot, std::size_t width, std::size_t max_finished) {
  width = std::max<std::size_t>(width, 60);
  std::vector<messages::JobStatus> running, finished;
  for (const auto& s : snapshot.jobs) (messages::Final(s.state) ? finished : running).push_back(s);
  const auto by_id = [](const messages::JobStatus& a, const messages::JobStatus& b) { return a.job_id < b.job_id; };
  std::sort(running.begin(), running.end(), by_id);
  std::sort(finished.begin(), finished.end(), [](const messages::JobStatus& a, const messages::JobStatus& b) {
    return a.stamp_us != b.stamp_us ? a.stamp_us > b.stamp_us : a.job_id < b.job_id;
  });
  const std::size_t hidden = finished.size() > max_finished ? finished.size() - max_finished : 0;
  finished.resize(finished.size() - hidden);

  std::string out = "dtgrasp monitor  " + UtcTime(snapshot.now_us) + "  " + std::to_string(running.size()) +
                    " running, " + std::to_string(snapshot.jobs.size() - running.size()) + " finished, " +
                    std::to_string(snapshot.workers.size()) +
                    (snapshot.workers.size() == 1 ? " worker" : " workers") + "\n";
  if (!snapshot.services_seen) out += "no dtgrasp service seen: is the pipeline running (dtgrasp up)?\n";
  out += "\n";
  // The ids take the room the other columns leave.
  std::vector<messages::JobStatus> shown = running;
  shown.insert(shown.end(), finished.begin(), finished.end());
  if (shown.empty()) {
    out += "no jobs\n";
  } else {
    Table jobs = JobTableOf(shown, 0);
    jobs.Fit({0}, width);
    out += jobs.Render();
    if (hidden > 0) out += std::string("(") + std::to_string(hidden) + " older finished jobs not shown; dtgrasp status)\n";
  }
  out += "\n";
  if (snapshot.workers.empty()) {
    out += "no workers\n";
  } else {
    Table t{{"WORKER", "STATE", "JOB", "LOAD", "EVAL/S", "SEEN"},
            {false, false, false, true, true, true},
            std::vector<std::size_t>(6, 0),
            {}};
    std::vector<messages::WorkerStatus> workers = snapshot.workers;
    std::sort(workers.begin(), workers.end(),
              [](const messages::WorkerStatus& a, const messages::WorkerStatus& b) { return a.worker_id < b.worker_id; });
    for (const auto& w : workers) {
      t.rows.push_back({w.worker_id, std::string(ToString(w.state)), w.job_id.empty() ? "-" : w.job_id,
                        std::to_string(w.busy) + "/" + std::to_string(w.slots), Fixed(w.rate, 1),
                        Seen(snapshot.now_us, w.stamp_us)});
    }
    t.Fit({0, 2}, width);
    out += t.Render();
  }
  // Whatever a column held, no line is wider than the terminal.
  std::string clipped;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) clipped += Clip(line, width) + "\n";
  return clipped;
}

std::string MonitorJson(const MonitorSnapshot& snapshot) {
  return "{\"now_us\":" + std::to_string(snapshot.now_us) +
         ",\"services_seen\":" + (snapshot.services_seen ? "true" : "false") + ",\"jobs\":" + JobsJson(snapshot.jobs) +
         ",\"workers\":" + WorkersJson(snapshot.workers, snapshot.now_us) + "}";
}

}  // namespace dtgrasp::cli
