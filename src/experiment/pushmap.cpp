#include "poise/experiment/pushmap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace poise::experiment {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Magnitudes and instants are compared with this slack (they come from text).
constexpr double kSame = 1e-9;

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.15g", value);
  return text;
}

json optional_json(const std::optional<double>& value) {
  return value ? json(*value) : json(nullptr);
}

std::optional<double> optional_number(const json& object, const char* key) {
  if (!object.contains(key) || object[key].is_null())
    return std::nullopt;
  return object[key].get<double>();
}

json grid_json(const PushGrid& grid) {
  return {{"magnitudes", grid.magnitudes},
          {"directions", grid.directions},
          {"instants", grid.instants},
          {"site", scenario::to_string(grid.site)},
          {"observe", grid.observe}};
}

PushGrid grid_from_json(const json& j) {
  PushGrid grid;
  grid.magnitudes = j.at("magnitudes").get<std::vector<double>>();
  grid.directions = j.at("directions").get<int>();
  grid.instants = j.at("instants").get<std::vector<double>>();
  grid.site = scenario::parse_site_name(j.at("site").get<std::string>());
  grid.observe = j.at("observe").get<double>();
  return grid;
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot read '" + path.string() + "'");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error("'" + path.string() + "': not valid JSON: " + e.what());
  }
}

void write_json(const fs::path& path, const json& content) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("cannot write '" + path.string() + "'");
  out << content.dump(2) << "\n";
  if (!out)
    throw std::runtime_error("failed writing '" + path.string() + "'");
}

}  // namespace

void PushGrid::validate(const std::string& what) const {
  if (magnitudes.empty())
    throw std::invalid_argument(what + ": magnitudes: expected at least one impulse in N*s");
  for (const double m : magnitudes) {
    if (!(m > 0.0) || !std::isfinite(m)) {
      throw std::invalid_argument(what + ": magnitudes: expected impulses > 0 in N*s, got " +
                                  number(m));
    }
  }
  if (directions < 1) {
    throw std::invalid_argument(what + ": directions: expected a count >= 1, got " +
                                std::to_string(directions));
  }
  if (instants.empty())
    throw std::invalid_argument(what + ": instants: expected at least one time in s");
  for (const double t : instants) {
    if (!(t >= 0.0) || !std::isfinite(t)) {
      throw std::invalid_argument(what + ": instants: expected times >= 0 in s, got " + number(t));
    }
  }
  if (!(observe > 0.0) || !std::isfinite(observe)) {
    throw std::invalid_argument(what + ": observe: expected a duration > 0 in s, got " +
                                number(observe));
  }
}

std::vector<double> cycle_instants(double start, double cycle, int count) {
  if (!(start >= 0.0) || !(cycle > 0.0) || count < 1 || !std::isfinite(start) ||
      !std::isfinite(cycle)) {
    throw std::invalid_argument(
        "push grid cycle: expected start >= 0 s, a cycle > 0 s and a count "
        ">= 1, got " +
        number(start) + ", " + number(cycle) + ", " + std::to_string(count));
  }
  std::vector<double> instants;
  for (int i = 0; i < count; ++i)
    instants.push_back(start + cycle * i / count);
  return instants;
}

PushGrid default_push_grid() {
  PushGrid grid;
  grid.magnitudes = {10.0, 15.0, 20.0, 25.0, 30.0};
  grid.directions = 8;
  grid.instants = cycle_instants(1.9, 1.6, 8);
  grid.site = scenario::SiteName::kTorso;
  grid.observe = 5.0;
  return grid;
}

std::vector<PushJob> make_jobs(const PushGrid& grid) {
  grid.validate();
  std::vector<PushJob> jobs;
  for (const double magnitude : grid.magnitudes) {
    for (int d = 0; d < grid.directions; ++d) {
      const double degrees = grid.direction_deg(d);
      const double radians = degrees * std::numbers::pi / 180.0;
      for (const double instant : grid.instants) {
        PushJob job;
        job.index = static_cast<int>(jobs.size());
        job.magnitude = magnitude;
        job.direction_deg = degrees;
        job.instant = instant;
        job.push.t = instant;
        // Exact zeros for the axis directions (cos 90 deg is 6e-17).
        const auto clean = [](double v) { return std::abs(v) < 1e-12 ? 0.0 : v; };
        job.push.impulse_world = Eigen::Vector3d(clean(magnitude * std::cos(radians)),
                                                 clean(magnitude * std::sin(radians)), 0.0);
        job.push.site = grid.site;
        char dir[32];
        std::snprintf(dir, sizeof(dir), "jobs/%04d", job.index);
        job.dir = dir;
        jobs.push_back(job);
      }
    }
  }
  return jobs;
}

std::string format_push_option(const scenario::Push& push) {
  const Eigen::Vector3d& i = push.impulse_world;
  return number(push.t) + ":" + number(i.x()) + "," + number(i.y()) + "," + number(i.z()) + ":" +
         scenario::to_string(push.site);
}

scenario::Push parse_push_option(std::string_view text) {
  const std::string expected =
      "expected T:X,Y,Z or T:X,Y,Z:SITE (time in s, impulse in N*s world frame, site torso, "
      "head, right_hand, left_hand, left_sole or right_sole), got '" +
      std::string(text) + "'";
  std::vector<std::string> fields;
  std::string current;
  for (const char c : text) {
    if (c == ':') {
      fields.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  fields.push_back(current);
  if (fields.size() < 2 || fields.size() > 3)
    throw std::invalid_argument("--push: " + expected);
  const auto to_number = [&](const std::string& field) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(field, &used);
    } catch (const std::exception&) {
      throw std::invalid_argument("--push: " + expected);
    }
    if (used != field.size() || !std::isfinite(value))
      throw std::invalid_argument("--push: " + expected);
    return value;
  };
  scenario::Push push;
  push.t = to_number(fields[0]);
  if (push.t < 0.0)
    throw std::invalid_argument("--push: time must be >= 0 s; " + expected);
  std::vector<std::string> parts;
  std::stringstream components(fields[1]);
  for (std::string part; std::getline(components, part, ',');)
    parts.push_back(part);
  if (parts.size() != 3 || fields[1].back() == ',')
    throw std::invalid_argument("--push: " + expected);
  for (int a = 0; a < 3; ++a)
    push.impulse_world[a] = to_number(parts[static_cast<std::size_t>(a)]);
  if (fields.size() == 3) {
    try {
      push.site = scenario::parse_site_name(fields[2]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--push: site: ") + e.what());
    }
  }
  return push;
}

void apply_job(const PushJob& job, double observe, scenario::Scenario& scenario) {
  scenario.pushes.push_back(job.push);
  std::stable_sort(scenario.pushes.begin(), scenario.pushes.end(),
                   [](const scenario::Push& a, const scenario::Push& b) { return a.t < b.t; });
  scenario.duration = job.instant + observe;
}

std::vector<std::string> run_arguments(const PushJob& job, double observe,
                                       const fs::path& scenario_file, const fs::path& map_dir,
                                       const std::optional<scenario::SimulationMode>& simulation) {
  std::vector<std::string> args = {"run",
                                   scenario_file.string(),
                                   "--out",
                                   (map_dir / job.dir).string(),
                                   "--summary-only",
                                   "--duration",
                                   number(job.instant + observe),
                                   "--push",
                                   format_push_option(job.push)};
  if (simulation) {
    args.emplace_back("--simulation");
    args.emplace_back(scenario::to_string(*simulation));
  }
  return args;
}

std::string shell_command(const std::string& program, const std::vector<std::string>& arguments) {
  const auto quote = [](const std::string& text) {
    const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) ||
             std::string_view("/._-:,=+").find(c) != std::string_view::npos;
    });
    if (plain)
      return text;
    std::string out = "'";
    for (const char c : text) {
      if (c == '\'')
        out.append("'\\''");
      else
        out.push_back(c);
    }
    out.push_back('\'');
    return out;
  };
  std::string line = quote(program);
  for (const std::string& a : arguments) {
    line.push_back(' ');
    line.append(quote(a));
  }
  return line;
}

namespace {

// The outcomes at `magnitude` (and, unless NaN, `direction_deg`) whose `flag` is set.
// `flag`: a bool member or a bool member function of PushOutcome.
int count(const std::vector<PushOutcome>& outcomes, double magnitude, double direction_deg,
          auto flag) {
  return static_cast<int>(std::count_if(outcomes.begin(), outcomes.end(), [&](const auto& o) {
    return std::abs(o.job.magnitude - magnitude) < kSame &&
           (std::isnan(direction_deg) || std::abs(o.job.direction_deg - direction_deg) < kSame) &&
           std::invoke(flag, o);
  }));
}

constexpr double kAnyDirection = std::numeric_limits<double>::quiet_NaN();

}  // namespace

int PushMap::survived(double magnitude) const {
  return count(outcomes, magnitude, kAnyDirection, &PushOutcome::survived);
}

bool PushOutcome::multi_step() const {
  return survived && recovery_steps && *recovery_steps >= kMultiStepRecovery;
}

int PushMap::multi_step(double magnitude) const {
  return count(outcomes, magnitude, kAnyDirection, &PushOutcome::multi_step);
}

int PushMap::finished(double magnitude) const {
  return count(outcomes, magnitude, kAnyDirection, &PushOutcome::finished);
}

int PushMap::survived(double magnitude, double direction_deg) const {
  return count(outcomes, magnitude, direction_deg, &PushOutcome::survived);
}

int PushMap::finished(double magnitude, double direction_deg) const {
  return count(outcomes, magnitude, direction_deg, &PushOutcome::finished);
}

PushOutcome outcome_from_summary(const PushJob& job, double observe, const json& summary) {
  PushOutcome o;
  o.job = job;
  o.finished = true;
  const bool fell = summary.at("fell").get<bool>();
  const std::optional<double> fall_time = optional_number(summary, "fall_time");
  o.survived = !fell || (fall_time && *fall_time > job.instant + observe);
  if (fell && fall_time)
    o.fall_after = *fall_time - job.instant;
  o.fall_reason = summary.value("fall_reason", "");
  o.steps = summary.value("steps", 0);
  // Our push: the one at the job's instant with the job's impulse.
  for (const json& p : summary.value("pushes", json::array())) {
    if (std::abs(p.at("t").get<double>() - job.instant) > kSame)
      continue;
    const std::vector<double> impulse = p.at("impulse").get<std::vector<double>>();
    if (impulse.size() != 3 ||
        (Eigen::Vector3d(impulse[0], impulse[1], impulse[2]) - job.push.impulse_world).norm() >
            1e-6) {
      continue;
    }
    o.hand_error_at_push = optional_number(p, "hand_error_at_push");
    const std::optional<double> back = optional_number(p, "hand_back_time");
    const std::optional<double> applied = optional_number(p, "applied_t");
    if (back && applied)
      o.hand_back_after = *back - *applied;
    const std::optional<double> recovered = optional_number(p, "recovered_time");
    const std::optional<double> steps = optional_number(p, "recovery_steps");
    if (recovered && steps && applied) {
      o.recovered_after = *recovered - *applied;
      o.recovery_steps = static_cast<int>(*steps);
    }
  }
  return o;
}

void write_manifest(const fs::path& map_dir, const PushMap& map) {
  std::error_code error;
  fs::create_directories(map_dir, error);
  if (error) {
    throw std::runtime_error("cannot create the push map folder '" + map_dir.string() +
                             "': " + error.message());
  }
  json jobs = json::array();
  for (const PushOutcome& o : map.outcomes) {
    jobs.push_back({{"index", o.job.index},
                    {"magnitude", o.job.magnitude},
                    {"direction_deg", o.job.direction_deg},
                    {"instant", o.job.instant},
                    {"push", format_push_option(o.job.push)},
                    {"dir", o.job.dir}});
  }
  write_json(
      map_dir / "jobs.json",
      {{"scenario", map.scenario},
       {"scenario_file", map.scenario_file.string()},
       {"simulation", map.simulation ? json(scenario::to_string(*map.simulation)) : json(nullptr)},
       {"grid", grid_json(map.grid)},
       {"jobs", jobs}});
}

PushMap collect(const fs::path& map_dir) {
  const fs::path manifest_path = map_dir / "jobs.json";
  if (!fs::exists(manifest_path)) {
    throw std::runtime_error("'" + manifest_path.string() +
                             "' not found: expected a folder written by `poise pushmap` or "
                             "`poise pushmap --emit-jobs`");
  }
  const json manifest = read_json(manifest_path);
  PushMap map;
  try {
    map.scenario = manifest.at("scenario").get<std::string>();
    map.scenario_file = manifest.at("scenario_file").get<std::string>();
    if (!manifest.at("simulation").is_null()) {
      map.simulation =
          scenario::parse_simulation_mode(manifest.at("simulation").get<std::string>());
    }
    map.grid = grid_from_json(manifest.at("grid"));
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + manifest_path.string() + "': " + e.what());
  }
  const std::vector<PushJob> jobs = make_jobs(map.grid);
  if (manifest.at("jobs").size() != jobs.size()) {
    throw std::runtime_error("'" + manifest_path.string() +
                             "': " + std::to_string(manifest.at("jobs").size()) +
                             " jobs listed, the grid has " + std::to_string(jobs.size()));
  }
  for (const PushJob& job : jobs) {
    const fs::path summary = map_dir / job.dir / "summary.json";
    PushOutcome outcome;
    outcome.job = job;
    if (fs::exists(summary)) {
      try {
        outcome = outcome_from_summary(job, map.grid.observe, read_json(summary));
      } catch (const std::exception&) {
        outcome = PushOutcome{};  // unreadable: counted as not finished
        outcome.job = job;
      }
    }
    map.outcomes.push_back(outcome);
  }
  return map;
}

json to_json(const PushMap& map) {
  json cells = json::array();
  for (const PushOutcome& o : map.outcomes) {
    cells.push_back({{"magnitude", o.job.magnitude},
                     {"direction_deg", o.job.direction_deg},
                     {"instant", o.job.instant},
                     {"impulse",
                      {o.job.push.impulse_world.x(), o.job.push.impulse_world.y(),
                       o.job.push.impulse_world.z()}},
                     {"finished", o.finished},
                     {"survived", o.survived},
                     {"fall_after", optional_json(o.fall_after)},
                     {"fall_reason", o.fall_reason},
                     {"hand_error_at_push", optional_json(o.hand_error_at_push)},
                     {"hand_back_after", optional_json(o.hand_back_after)},
                     {"steps", o.steps},
                     {"recovery_steps", o.recovery_steps ? json(*o.recovery_steps) : json(nullptr)},
                     {"recovered_after", optional_json(o.recovered_after)},
                     {"multi_step", o.multi_step()},
                     {"dir", o.job.dir}});
  }
  json totals = json::array();
  json by_direction = json::array();
  const int instants = static_cast<int>(map.grid.instants.size());
  for (const double m : map.grid.magnitudes) {
    totals.push_back({{"magnitude", m},
                      {"survived", map.survived(m)},
                      {"finished", map.finished(m)},
                      {"multi_step", map.multi_step(m)},
                      {"jobs", map.grid.directions * instants}});
    for (int d = 0; d < map.grid.directions; ++d) {
      const double degrees = map.grid.direction_deg(d);
      by_direction.push_back({{"magnitude", m},
                              {"direction_deg", degrees},
                              {"survived", map.survived(m, degrees)},
                              {"finished", map.finished(m, degrees)},
                              {"jobs", instants}});
    }
  }
  return {
      {"scenario", map.scenario},
      {"scenario_file", map.scenario_file.string()},
      {"simulation", map.simulation ? json(scenario::to_string(*map.simulation)) : json(nullptr)},
      {"grid", grid_json(map.grid)},
      {"totals", totals},
      {"multi_step_recovery", kMultiStepRecovery},
      {"by_direction", by_direction},
      {"cells", cells}};
}

void write_map(const fs::path& map_dir, const PushMap& map) {
  write_json(map_dir / "map.json", to_json(map));
}

std::string format_tables(const PushMap& map) {
  std::ostringstream out;
  const int per_magnitude = map.grid.directions * static_cast<int>(map.grid.instants.size());
  out << "push map of " << map.scenario << " ("
      << (map.simulation ? scenario::to_string(*map.simulation) : "scenario's simulation")
      << "), site " << scenario::to_string(map.grid.site) << ", survives = no fall within "
      << number(map.grid.observe) << " s\n\n";
  out << "| impulse | survives | of which with >= " << kMultiStepRecovery
      << " recovery steps |\n|---|---|---|\n";
  for (const double m : map.grid.magnitudes) {
    out << "| " << number(m) << " N*s | " << map.survived(m) << "/" << per_magnitude;
    const int finished = map.finished(m);
    if (finished < per_magnitude)
      out << " (" << per_magnitude - finished << " not finished)";
    out << " | " << map.multi_step(m) << " |\n";
  }
  char cell[32];
  for (const double m : map.grid.magnitudes) {
    out << "\n"
        << number(m)
        << " N*s: fall time after the push (s), ok = no fall, okN = no fall after N recovery "
           "steps\n";
    out << "direction \\ t |";
    for (const double t : map.grid.instants) {
      std::snprintf(cell, sizeof(cell), " %5.2f", t);
      out << cell;
    }
    out << " | survives\n";
    for (int d = 0; d < map.grid.directions; ++d) {
      const double degrees = map.grid.direction_deg(d);
      std::snprintf(cell, sizeof(cell), "%9.1f deg  |", degrees);
      out << cell;
      for (const double t : map.grid.instants) {
        const auto found =
            std::find_if(map.outcomes.begin(), map.outcomes.end(), [&](const PushOutcome& o) {
              return std::abs(o.job.magnitude - m) < kSame &&
                     std::abs(o.job.direction_deg - degrees) < kSame &&
                     std::abs(o.job.instant - t) < kSame;
            });
        if (found == map.outcomes.end() || !found->finished) {
          out << "     -";
        } else if (found->multi_step()) {
          std::snprintf(cell, sizeof(cell), " %5s",
                        ("ok" + std::to_string(*found->recovery_steps)).c_str());
          out << cell;
        } else if (found->survived) {
          out << "    ok";
        } else {
          std::snprintf(cell, sizeof(cell), " %5.2f", found->fall_after.value_or(0.0));
          out << cell;
        }
      }
      out << " | " << map.survived(m, degrees) << "/" << map.grid.instants.size();
      const int finished = map.finished(m, degrees);
      if (finished < static_cast<int>(map.grid.instants.size()))
        out << " (" << map.grid.instants.size() - finished << " not finished)";
      out << "\n";
    }
  }
  return out.str();
}

}  // namespace poise::experiment
