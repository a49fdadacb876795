#include "clearbag/trials/sweep.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "clearbag/core/durable_file.hpp"
#include "clearbag/core/errors.hpp"
#include "clearbag/core/progress.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;

void SweepConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("sweep: " + what); };
  if (planners.empty()) bad("planners is empty");
  if (tips.empty()) bad("tips is empty");
  if (bags.empty()) bad("bags is empty");
  if (trials_per_cell < 1) bad("-n must be >= 1, got " + std::to_string(trials_per_cell));
  if (jobs < 1) bad("jobs must be >= 1, got " + std::to_string(jobs));
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    bad("shard must be i/n with 0 <= i < n, got " + std::to_string(shard_index) + "/" +
        std::to_string(shard_count));
  if (out_dir.empty()) bad("out_dir is empty");
}

std::vector<TrialSpec> expand_matrix(const SweepConfig& c) {
  c.validate();
  std::vector<TrialSpec> specs;
  std::size_t index = 0;
  for (const auto& p : c.planners)
    for (const auto& t : c.tips)
      for (const auto& b : c.bags)
        for (int i = 0; i < c.trials_per_cell; ++i, ++index) {
          if (static_cast<int>(index % c.shard_count) != c.shard_index) continue;
          specs.push_back({p, t, b, c.first_seed + static_cast<std::uint64_t>(i), c.fidelity});
        }
  return specs;
}

TrialLog parse_trials(std::string_view text, const std::string& name) {
  TrialLog log;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) {
      // A last line without its '\n': an append the process did not finish. Never a record,
      // even where it happens to parse: a record counts once its whole line is written.
      log.torn_tail_bytes = text.size() - pos;
      break;
    }
    ++line_no;
    const std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (line.empty()) {
      log.valid_bytes = pos;
      continue;
    }
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
      throw InputError(name + ": line " + std::to_string(line_no) + " is not JSON: " + e.what());
    }
    try {
      log.outcomes.push_back(outcome_from_json(j));
    } catch (const std::exception& e) {
      throw InputError(name + ": line " + std::to_string(line_no) + ": " + e.what());
    }
    log.valid_bytes = pos;
  }
  return log;
}

TrialLog read_trial_log(const std::string& path) {
  if (!fs::exists(path)) return {};
  return parse_trials(read_whole_file(path), path);
}

std::vector<TrialOutcome> read_trials(const std::string& path) {
  return read_trial_log(path).outcomes;
}

std::vector<TrialOutcome> run_sweep(const SweepConfig& config, const TrialFunction& trial) {
  const std::vector<TrialSpec> specs = expand_matrix(config);
  fs::create_directories(config.out_dir);
  const std::string jsonl = (fs::path(config.out_dir) / "trials.jsonl").string();

  TrialLog log = read_trial_log(jsonl);
  // Cut a torn last line away (one truncate: a kill here leaves the file as it was or cut).
  if (log.torn_tail_bytes > 0) fs::resize_file(jsonl, log.valid_bytes);
  std::vector<TrialOutcome> done;
  std::set<std::string> finished;
  for (auto& o : log.outcomes)  // a key twice (two runs sharing a folder): the first counts
    if (finished.insert(o.spec.key()).second) done.push_back(std::move(o));
  std::vector<TrialSpec> todo;
  for (const auto& s : specs)
    if (!finished.count(s.key())) todo.push_back(s);
  // Run seed-major: every cell gets seed s before any gets s + 1, so a sweep stopped early (or
  // cut by a deadline) still compares all cells on the same seeds, and each seed's settled bag
  // is used by every cell while it is fresh in the cache. Reports keep the matrix's order.
  std::stable_sort(todo.begin(), todo.end(),
                   [](const TrialSpec& a, const TrialSpec& b) { return a.seed < b.seed; });

  LineAppender out(jsonl);

  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::size_t finished_now = 0;
  ProgressBar bar(todo.size(), "sweep");
  std::vector<TrialOutcome> fresh;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      TrialOutcome o;
      try {
        const auto t0 = std::chrono::steady_clock::now();
        o = trial(todo[i]);
        o.spec = todo[i];
        if (o.wall_time_s == 0.0)
          o.wall_time_s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } catch (...) {
        // Stop the sweep (finished trials stay in trials.jsonl for a resume), naming the trial.
        std::exception_ptr named = std::current_exception();
        const std::string which = "trial " + todo[i].key() + ": ";
        try {
          throw;
        } catch (const InputError& e) {
          named = std::make_exception_ptr(InputError(which + e.what()));
        } catch (const std::exception& e) {
          named = std::make_exception_ptr(std::runtime_error(which + e.what()));
        } catch (...) {
        }
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = named;
        next = todo.size();
        return;
      }
      if (kill_point("trial")) kill_self();  // the trial's work done, its record not yet written
      std::lock_guard<std::mutex> lock(mutex);
      try {
        out.append(
            to_json(o).dump());  // one write + fdatasync: each finished trial survives a kill
      } catch (...) {
        if (!error) error = std::current_exception();
        next = todo.size();
        return;
      }
      fresh.push_back(o);
      ++finished_now;
      if (config.progress) bar.update(finished_now, todo[i].key());
    }
  };
  std::vector<std::thread> threads;
  const int n_threads = std::max(1, std::min<int>(config.jobs, static_cast<int>(todo.size())));
  for (int t = 0; t < n_threads; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (config.progress && !todo.empty()) bar.finish();
  if (error) std::rethrow_exception(error);

  // Report in the matrix's order, whatever order the workers finished in.
  std::vector<TrialOutcome> all;
  std::map<std::string, TrialOutcome> by_key;
  for (auto& o : done) by_key[o.spec.key()] = o;
  for (auto& o : fresh) by_key[o.spec.key()] = o;
  for (const auto& s : specs) {
    auto it = by_key.find(s.key());
    if (it != by_key.end()) all.push_back(it->second);
  }
  write_reports(config.out_dir, all);
  return all;
}

std::vector<TrialOutcome> merge_sweeps(const std::vector<std::string>& dirs,
                                       const std::string& out_dir) {
  if (dirs.empty()) throw InputError("merge: no sweep folders given");
  std::vector<TrialOutcome> all;
  std::set<std::string> seen;
  for (const auto& d : dirs) {
    const std::string jsonl = (fs::path(d) / "trials.jsonl").string();
    if (!fs::exists(jsonl)) throw InputError(jsonl + ": not found (not a sweep folder?)");
    for (auto& o : read_trials(jsonl))
      if (seen.insert(o.spec.key()).second) all.push_back(std::move(o));
  }
  // Canonical order: by planner, tips, bag, seed, so merged shards equal an unsharded run.
  std::stable_sort(all.begin(), all.end(), [](const TrialOutcome& a, const TrialOutcome& b) {
    return spec_order(a.spec) < spec_order(b.spec);
  });
  fs::create_directories(out_dir);
  std::string text;
  for (const auto& o : all) text += to_json(o).dump() + "\n";
  write_file_atomically((fs::path(out_dir) / "trials.jsonl").string(), text);
  write_reports(out_dir, all);
  return all;
}

}  // namespace clearbag::trials
