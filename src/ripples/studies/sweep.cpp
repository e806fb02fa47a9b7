#include "ripples/studies/sweep.hpp"

#include <fcntl.h>
#include <sched.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include "ripples/config/toml_file.hpp"

#include "ripples/io/h5.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/run/run.hpp"

extern char** environ;

namespace ripples {

namespace {

namespace fs = std::filesystem;


// A value node as TOML text ("4.5", "\"rough\"", "[1, 2]").
std::string value_text(const toml::node& node) {
  toml::table t;
  node.visit([&](const auto& v) { t.insert_or_assign("v", v); });
  std::ostringstream s;
  s << t;
  std::string text = s.str();
  const auto eq = text.find("= ");
  return eq == std::string::npos ? text : text.substr(eq + 2);
}

// Dotted keys of the leaves of a table (nested tables flattened, quoted dotted keys kept).
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto&& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table())
      flatten(*sub, key, out);
    else
      out.emplace_back(key, &v);
  }
}

// Sets `key` (dotted) of `root` to the TOML value text.
void set_key(toml::table& root, const std::string& key, const std::string& text, const std::string& where) {
  const toml::table doc = parse_toml("v = " + text, where);
  const toml::node& value = *doc.get("v");
  toml::table* t = &root;
  std::size_t start = 0;
  for (std::size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1) {
    const std::string part = key.substr(start, dot - start);
    toml::node* sub = t->get(part);
    if (!sub) {
      t->insert(part, toml::table{});
      sub = t->get(part);
    }
    if (!sub->is_table()) config_fail("{}: {}: '{}' is not a table in the case", where, key, part);
    t = sub->as_table();
  }
  value.visit([&](const auto& v) { t->insert_or_assign(key.substr(start), v); });
}

std::string short_key(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

std::string run_name(std::size_t index, const std::vector<std::pair<std::string, std::string>>& values) {
  std::string name = fmt::format("{:03d}", index);
  for (const auto& [k, v] : values) {
    std::string clean;
    for (char c : v)
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+') clean += c;
    name += fmt::format("_{}={}", short_key(k), clean.substr(0, 24));  // (a chain of + makes g++ 12 warn, -Wrestrict)
  }
  return name;
}

SweepRun build_run(const toml::table& base, const std::string& origin, const std::string& base_dir,
                   std::vector<std::pair<std::string, std::string>> fixed,
                   std::vector<std::pair<std::string, std::string>> values, std::size_t index,
                   const std::string& out_dir) {
  SweepRun run;
  run.values = values;
  run.name = run_name(index, values);
  toml::table t = base;
  const std::string where = fmt::format("{} (run {})", origin, run.name);
  for (const auto& [k, v] : fixed) set_key(t, k, v, where);
  for (const auto& [k, v] : values) set_key(t, k, v, where);
  std::ostringstream text;
  text << t;
  try {
    run.config = parse_config(text.str(), where, base_dir);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("sweep run {}: {}", run.name, e.what()));
  }
  run.config.output.dir = (fs::path(out_dir) / run.name).string();
  return run;
}

}  // namespace

SweepPlan make_sweep(const std::string& base_case_text, const std::string& origin, const std::string& base_dir,
                     const std::vector<std::pair<std::string, std::string>>& fixed,
                     const std::vector<std::pair<std::string, std::vector<std::string>>>& grid,
                     const std::string& out_dir) {
  SweepPlan plan;
  plan.dir = out_dir;
  const toml::table base = parse_toml(base_case_text, origin);
  std::size_t total = 1;
  for (const auto& [k, vs] : grid) {
    if (vs.empty()) config_fail("sweep: {} lists no values", k);
    plan.keys.push_back(k);
    total *= vs.size();
  }
  if (total > 100000) config_fail("sweep: {} runs is too many (at most 100000)", total);
  for (std::size_t r = 0; r < (grid.empty() ? 0 : total); ++r) {
    std::vector<std::pair<std::string, std::string>> values;
    std::size_t rest = r;
    std::vector<std::size_t> idx(grid.size());
    for (std::size_t g = grid.size(); g-- > 0;) {
      idx[g] = rest % grid[g].second.size();
      rest /= grid[g].second.size();
    }
    for (std::size_t g = 0; g < grid.size(); ++g) values.emplace_back(grid[g].first, grid[g].second[idx[g]]);
    plan.runs.push_back(build_run(base, origin, base_dir, fixed, values, plan.runs.size(), out_dir));
  }
  return plan;
}

SweepPlan load_sweep(const std::string& path, const std::string& out_dir) {
  const toml::table spec = parse_toml(read_text_file(path, "sweep file "), path);
  const fs::path parent = fs::path(path).parent_path();
  const std::string spec_dir = parent.empty() ? "." : parent.string();
  std::string base_text, base_origin = "the built-in case", base_dir = spec_dir;
  std::vector<std::pair<std::string, std::string>> fixed;
  std::vector<std::pair<std::string, std::vector<std::string>>> grid;
  std::vector<std::vector<std::pair<std::string, std::string>>> explicit_runs;
  std::size_t jobs = 0;
  for (auto&& [k, v] : spec) {
    const std::string key(k.str());
    if (key == "case") {
      const auto* s = v.as_string();
      if (!s) config_fail("{}: case: expected a string (a case file)", path);
      const fs::path p = fs::path(s->get()).is_absolute() ? fs::path(s->get()) : fs::path(spec_dir) / s->get();
      base_text = read_text_file(p, "case file ");
      base_origin = p.string();
      base_dir = p.parent_path().empty() ? "." : p.parent_path().string();
    } else if (key == "jobs") {
      const auto* i = v.as_integer();
      if (!i || i->get() < 1) config_fail("{}: jobs: expected an integer >= 1", path);
      jobs = static_cast<std::size_t>(i->get());
    } else if (key == "set" || key == "grid") {
      const toml::table* t = v.as_table();
      if (!t) config_fail("{}: [{}]: expected a table", path, key);
      std::vector<std::pair<std::string, const toml::node*>> leaves;
      flatten(*t, "", leaves);
      for (const auto& [lk, node] : leaves) {
        if (key == "set") {
          fixed.emplace_back(lk, value_text(*node));
          continue;
        }
        const toml::array* a = node->as_array();
        if (!a || a->empty()) config_fail("{}: grid.{}: expected a non-empty array of values", path, lk);
        std::vector<std::string> vs;
        for (const toml::node& e : *a) vs.push_back(value_text(e));
        grid.emplace_back(lk, vs);
      }
    } else if (key == "run") {
      const toml::array* a = v.as_array();
      if (!a || !a->is_array_of_tables()) config_fail("{}: run: expected [[run]] tables", path);
      for (const toml::node& e : *a) {
        std::vector<std::pair<std::string, const toml::node*>> leaves;
        flatten(*e.as_table(), "", leaves);
        std::vector<std::pair<std::string, std::string>> values;
        for (const auto& [lk, node] : leaves) values.emplace_back(lk, value_text(*node));
        explicit_runs.push_back(values);
      }
    } else {
      config_fail("{}: unknown key '{}' (allowed: case, jobs, set, grid, run)", path, key);
    }
  }
  if (grid.empty() && explicit_runs.empty()) config_fail("{}: no runs: give a [grid] of values or [[run]] tables", path);
  SweepPlan plan = make_sweep(base_text, base_origin, base_dir, fixed, grid, out_dir);
  plan.jobs = jobs;
  const toml::table base = parse_toml(base_text, base_origin);
  for (const auto& values : explicit_runs) {
    for (const auto& [k, v] : values)
      if (std::find(plan.keys.begin(), plan.keys.end(), k) == plan.keys.end()) plan.keys.push_back(k);
    plan.runs.push_back(build_run(base, base_origin, base_dir, fixed, values, plan.runs.size(), out_dir));
  }
  return plan;
}

namespace {

bool finished(const SweepPlan& plan, const SweepRun& r) {
  return fs::exists(fs::path(plan.dir) / r.name / "summary.toml");
}

// A point to run and how it starts: from its checkpoint when `ripples resume` would continue it
// as this point's run (check_resume), else afresh.
struct PointStart {
  const SweepRun* run = nullptr;
  ResumeCheck from;
};

PointStart point_start(const SweepRun& r) { return {&r, check_resume(r.config)}; }

// The start of the point's log.txt, which its process appends to: a resumed point keeps the log of
// its earlier part; a point started over says first why its checkpoint was not resumed.
void begin_log(const std::string& dir, const ResumeCheck& from) {
  const fs::path log = fs::path(dir) / "log.txt";
  std::ofstream f(log, from.usable ? std::ios::app : std::ios::trunc);
  if (from.usable)
    f << fmt::format("[sweep] resumed from t = {:.6g} (step {}): {}/checkpoint.h5\n", from.time, from.step, dir);
  else if (from.found)
    f << fmt::format("[sweep] {}/checkpoint.h5 cannot be resumed ({}): the run starts over\n", dir, from.why);
  if (!f) throw IoError(fmt::format("sweep: cannot write {}", log.string()));
}

// `<exe> run DIR/case.toml -o DIR`, or `<exe> resume DIR`, its output appended to DIR/log.txt.
pid_t spawn_run(const std::string& exe, const std::string& dir, int threads, bool resume) {
  const std::string case_file = (fs::path(dir) / "case.toml").string();
  const std::string log = (fs::path(dir) / "log.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("OMP_NUM_THREADS=", 0) != 0) env_store.emplace_back(*e);
  env_store.push_back(fmt::format("OMP_NUM_THREADS={}", threads));
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> args = resume ? std::vector<std::string>{exe, "resume", dir}
                                         : std::vector<std::string>{exe, "run", case_file, "-o", dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw IoError(fmt::format("sweep: cannot start {}: {}", exe, std::strerror(rc)));
  return pid;
}

}  // namespace

namespace {
// The cores this process may run on (its CPU affinity: `taskset -c 1 ripples sweep ...` gives 1),
// which the runs it starts inherit; the machine's if that cannot be read.
std::size_t usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return static_cast<std::size_t>(CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}
}  // namespace

namespace {
// The case file the run's process reads.
void write_case(const SweepPlan& plan, const SweepRun& r) {
  fs::create_directories(fs::path(plan.dir) / r.name);
  std::ofstream f(fs::path(plan.dir) / r.name / "case.toml");
  f << to_toml(r.config);
  if (!f) throw IoError(fmt::format("sweep: cannot write {}/{}/case.toml", plan.dir, r.name));
}

// Runs `todo` (their case files written), `jobs` at once with `threads` each, counted into out.
void run_runs(const SweepPlan& plan, const std::vector<PointStart>& todo, std::size_t jobs, int threads,
              const std::string& executable, SweepOutcome& out) {
  std::map<pid_t, const SweepRun*> running;
  std::size_t next = 0, done = 0;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && running.size() < jobs) {
      const auto& [r, from] = todo[next++];
      const std::string dir = (fs::path(plan.dir) / r->name).string();
      begin_log(dir, from);
      running[spawn_run(executable, dir, threads, from.usable)] = r;
      if (from.usable) {
        out.resumed_from[r->name] = from.time;
        fmt::print(stderr, "[sweep] resumed {} from t = {:.6g} (step {})\n", r->name, from.time, from.step);
      } else if (from.found) {
        fmt::print(stderr, "[sweep] started {} over: its checkpoint cannot be resumed (see {}/log.txt)\n", r->name, dir);
      } else {
        fmt::print(stderr, "[sweep] started {}\n", r->name);
      }
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const SweepRun* r = it->second;
    running.erase(it);
    ++done;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == 0 && finished(plan, *r)) {
      ++out.ran;
      fmt::print(stderr, "[sweep] finished {} ({} of {})\n", r->name, done, todo.size());
    } else {
      ++out.failed;
      out.failures.push_back(fmt::format("{}: exit code {}, see {}/{}/log.txt", r->name, code, plan.dir, r->name));
      fmt::print(stderr, "[sweep] FAILED {}: exit code {} (log: {}/{}/log.txt)\n", r->name, code, plan.dir, r->name);
    }
  }
}

// OMP_NUM_THREADS when it is a count (an array task's, from its --cpus-per-task), else the cores.
int point_threads() {
  const char* env = std::getenv("OMP_NUM_THREADS");
  char* end = nullptr;
  const long n = env ? std::strtol(env, &end, 10) : 0;
  if (env && end != env && *end == 0 && n >= 1 && n <= 4096) return static_cast<int>(n);
  return static_cast<int>(usable_cores());
}
}  // namespace

SweepOutcome run_sweep(const SweepPlan& plan, const std::string& executable) {
  SweepOutcome out;
  const std::size_t cores = usable_cores();
  const std::size_t jobs = plan.jobs > 0 ? plan.jobs : cores;
  const int threads = static_cast<int>(std::max<std::size_t>(1, cores / jobs));
  std::vector<PointStart> todo;
  std::size_t resumable = 0;
  for (const SweepRun& r : plan.runs) {
    if (finished(plan, r)) {
      ++out.skipped;
      continue;
    }
    write_case(plan, r);
    todo.push_back(point_start(r));
    resumable += todo.back().from.usable ? 1 : 0;
  }
  fmt::print(stderr, "[sweep] {} runs: {} finished already, {} to run{}, {} at once ({} thread{} each)\n",
             plan.runs.size(), out.skipped, todo.size(),
             resumable > 0 ? fmt::format(" ({} from {} checkpoint)", resumable, resumable > 1 ? "their" : "its") : "",
             jobs, threads, threads > 1 ? "s" : "");
  run_runs(plan, todo, jobs, threads, executable, out);
  write_sweep_summary(plan, read_sweep_results(plan));
  return out;
}

SweepOutcome run_sweep_point(const SweepPlan& plan, std::size_t index, const std::string& executable) {
  if (index >= plan.runs.size())
    config_fail("--point {}: the study has {} points (0 to {})", index, plan.runs.size(), plan.runs.size() - 1);
  const SweepRun& r = plan.runs[index];
  SweepOutcome out;
  if (finished(plan, r)) {
    ++out.skipped;
    return out;
  }
  const int threads = point_threads();
  write_case(plan, r);
  fmt::print(stderr, "[sweep] point {} of {} to run ({} thread{})\n", index, plan.runs.size(), threads,
             threads > 1 ? "s" : "");
  run_runs(plan, {point_start(r)}, 1, threads, executable, out);
  return out;
}

StepResult run_study_step(const SweepPlan& plan, const StudyStep& step, const std::string& name,
                          const std::string& executable, bool spin_up) {
  switch (step.kind) {
    case StudyStep::Kind::all:
      return {report_sweep(run_sweep(plan, executable), plan.dir), true};
    case StudyStep::Kind::point: {
      const SweepOutcome o = run_sweep_point(plan, step.point, executable);
      const std::string run = (fs::path(plan.dir) / plan.runs[step.point].name).string();
      if (o.skipped > 0) fmt::print("{} --point {}: {} is finished already; nothing run\n", name, step.point, run);
      const auto from = o.resumed_from.find(plan.runs[step.point].name);
      if (o.ran > 0)
        fmt::print("{} --point {}: finished {}{}\n", name, step.point, run,
                   from == o.resumed_from.end() ? "" : fmt::format(" (resumed from t = {:.6g})", from->second));
      for (const auto& f : o.failures) fmt::print(stderr, "ripples: run failed: {}\n", f);
      return {o.failed > 0 ? 3 : 0, false};
    }
    case StudyStep::Kind::gather: {
      if (!fs::is_directory(plan.dir)) config_fail("{} --gather: {} is not a folder of runs", name, plan.dir);
      const std::vector<SweepRow> rows = read_sweep_results(plan);
      write_sweep_summary(plan, rows);
      std::size_t done = 0;
      for (const SweepRow& row : rows) {
        done += row.finished ? 1 : 0;
        if (!row.finished)
          fmt::print(stderr, "ripples: not finished: {}/{} (no summary.toml)\n", plan.dir, row.run->name);
      }
      fmt::print("{} --gather: {} of the {} runs finished; summary in {}/summary.csv and summary.h5\n", name, done,
                 rows.size(), plan.dir);
      return {done < rows.size() ? 3 : 0, true};
    }
    case StudyStep::Kind::slurm: {
      SlurmStudy s{name, plan.dir, plan.runs.size(), step.command, step.workdir, spin_up};
      return {write_slurm_scripts(s, step.slurm), false};
    }
    case StudyStep::Kind::spin_up:
      break;
  }
  throw std::logic_error("run_study_step: a spin-up step is the threshold study's own");
}

TransportSummary read_summary_toml(const std::string& path) {
  const toml::table t = parse_toml(read_text_file(path, "summary "), path);
  TransportSummary s;
  auto num = [&](const char* k) {
    const toml::node* n = t.get(k);
    if (!n) return std::nan("");
    if (const auto* f = n->as_floating_point()) return f->get();
    if (const auto* i = n->as_integer()) return static_cast<double>(i->get());
    return std::nan("");
  };
  auto pair = [&](const char* k, real& v, real& e) {
    v = e = std::nan("");
    if (const toml::array* a = t.get_as<toml::array>(k); a && a->size() == 2) {
      v = (*a)[0].value<double>().value_or(std::nan(""));
      e = (*a)[1].value<double>().value_or(std::nan(""));
    }
  };
  s.steady = t.get_as<bool>("steady") && t.get_as<bool>("steady")->get();
  s.steady_start = num("steady_start");
  s.drifting = t.get_as<bool>("drifting") && t.get_as<bool>("drifting")->get();
  pair("q_s_drift", s.q_s_drift, s.q_s_drift_error);
  s.blocks = static_cast<std::size_t>(std::max(0.0, num("blocks")));
  pair("q_s", s.q_s, s.q_s_error);
  if (!(s.q_s == s.q_s)) s.q_s = num("q_s");
  s.q_s_blocked_error = num("q_s_blocked_error");
  pair("erosion_rate", s.erosion_rate, s.erosion_rate_error);
  s.z_bed = num("z_bed");
  s.level_bed = num("level_bed");
  s.level_upper = num("level_upper");
  pair("reptation_rate", s.reptation_rate, s.reptation_rate_error);
  pair("saltation_rate", s.saltation_rate, s.saltation_rate_error);
  pair("reptation_share", s.reptation_share, s.reptation_share_error);
  return s;
}

std::vector<SweepRow> read_sweep_results(const SweepPlan& plan) {
  std::vector<SweepRow> rows;
  for (const SweepRun& r : plan.runs) {
    SweepRow row;
    row.run = &r;
    row.finished = finished(plan, r);
    if (row.finished) row.summary = read_summary_toml((fs::path(plan.dir) / r.name / "summary.toml").string());
    rows.push_back(row);
  }
  return rows;
}

void write_sweep_summary(const SweepPlan& plan, const std::vector<SweepRow>& rows) {
  const std::vector<std::string> cols = {"steady", "steady_start", "blocks", "q_s", "q_s_error", "erosion_rate",
                                         "erosion_rate_error", "z_bed", "reptation_share", "reptation_share_error",
                                         "reptation_rate", "saltation_rate"};
  auto values = [](const TransportSummary& s) {
    return std::vector<real>{s.steady ? 1.0 : 0.0, s.steady_start, static_cast<real>(s.blocks), s.q_s, s.q_s_error,
                             s.erosion_rate, s.erosion_rate_error, s.z_bed, s.reptation_share,
                             s.reptation_share_error, s.reptation_rate, s.saltation_rate};
  };
  std::ostringstream csv;
  csv << "run,finished";
  for (const auto& k : plan.keys) csv << "," << k;
  for (const auto& c : cols) csv << "," << c;
  csv << "\n";
  const real nan = std::nan("");
  std::vector<std::vector<real>> table(cols.size());
  std::vector<std::vector<std::string>> params(plan.keys.size());
  for (const SweepRow& row : rows) {
    csv << row.run->name << "," << (row.finished ? 1 : 0);
    for (std::size_t k = 0; k < plan.keys.size(); ++k) {
      std::string v;
      for (const auto& [key, text] : row.run->values)
        if (key == plan.keys[k]) v = text;
      params[k].push_back(v);
      csv << "," << (v.find(',') != std::string::npos ? "\"" + v + "\"" : v);
    }
    const std::vector<real> vals = row.finished ? values(row.summary) : std::vector<real>(cols.size(), nan);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      csv << "," << fmt::format("{:.10g}", vals[c]);
      table[c].push_back(vals[c]);
    }
    csv << "\n";
  }
  {
    std::ofstream f(fs::path(plan.dir) / "summary.csv");
    f << csv.str();
    if (!f) throw IoError(fmt::format("sweep: cannot write {}/summary.csv", plan.dir));
  }
  // The same table in HDF5: /runs (names), /parameters/<key> (value text and, if numeric, values),
  // /results/<column>.
  const std::string h5path = (fs::path(plan.dir) / "summary.h5").string();
  h5::File f = h5::File::create(h5path);
  std::string names;
  for (const SweepRow& row : rows) names += row.run->name + "\n";
  h5::write_string(f, "/runs", names);
  h5::create_group(f, "/parameters");
  for (std::size_t k = 0; k < plan.keys.size(); ++k) {
    std::vector<real> num;
    bool numeric = true;
    for (const auto& v : params[k]) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      numeric = numeric && !v.empty() && end && *end == 0;
      num.push_back(x);
    }
    std::string text;
    for (const auto& v : params[k]) text += v + "\n";
    h5::write_string(f, "/parameters/" + plan.keys[k] + "_text", text);
    if (numeric) h5::write_vector<real>(f, "/parameters/" + plan.keys[k], num);
  }
  h5::create_group(f, "/results");
  for (std::size_t c = 0; c < cols.size(); ++c) h5::write_vector<real>(f, "/results/" + cols[c], table[c]);
  f.close();
}

int report_sweep(const SweepOutcome& o, const std::string& dir) {
  fmt::print("sweep: {} run, {} already finished, {} failed; summary in {}/summary.csv and summary.h5\n", o.ran,
             o.skipped, o.failed, dir);
  for (const auto& f : o.failures) fmt::print(stderr, "ripples: run failed: {}\n", f);
  return o.failed > 0 ? 3 : 0;
}

std::string read_case(const std::string& case_file, std::string& origin, std::string& base_dir) {
  origin = "the built-in case";
  base_dir = ".";
  if (case_file.empty()) return "";
  origin = case_file;
  const auto parent = std::filesystem::path(case_file).parent_path();
  base_dir = parent.empty() ? "." : parent.string();
  return read_text_file(case_file, "case file ");
}

// The wavelength that emerged in a run from a flat bed (`--flat-bed DIR`): the mode of largest mean

}  // namespace ripples
