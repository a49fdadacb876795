#include "clearbag/trials/sweep.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/progress.hpp"

namespace clearbag::trials {

namespace fs = std::filesystem;

void SweepConfig::validate() const {
  auto bad = [](const std::string& what) { throw ConfigError("sweep: " + what); };
  if (planners.empty()) bad("planners is empty");
  if (tips.empty()) bad("tips is empty");
  if (bags.empty()) bad("bags is empty");
  for (const auto& t : tips)
    if (t != "rubber" && t != "tape") bad("tips: unknown tip '" + t + "' (expected rubber or tape)");
  for (const auto& b : bags)
    if (b != "flat" && b != "crumpled") bad("bag: unknown state '" + b + "' (expected flat or crumpled)");
  if (fidelity != "pinch" && fidelity != "full") bad("fidelity must be pinch or full, got '" + fidelity + "'");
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

std::vector<TrialOutcome> read_trials(const std::string& path) {
  std::vector<TrialOutcome> out;
  std::ifstream in(path);
  if (!in) return out;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(lines[i]);
    } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
      if (i + 1 == lines.size()) break;  // an interrupted append: rerun that trial
      throw InputError(path + ": line " + std::to_string(i + 1) + " is not JSON: " + e.what());
    }
    try {
      out.push_back(outcome_from_json(j));
    } catch (const InputError& e) {
      throw InputError(path + ": line " + std::to_string(i + 1) + ": " + e.what());
    }
  }
  return out;
}

std::vector<TrialOutcome> run_sweep(const SweepConfig& config, const TrialFunction& trial) {
  const std::vector<TrialSpec> specs = expand_matrix(config);
  fs::create_directories(config.out_dir);
  const std::string jsonl = (fs::path(config.out_dir) / "trials.jsonl").string();

  std::vector<TrialOutcome> done = read_trials(jsonl);
  std::set<std::string> finished;
  for (const auto& o : done) finished.insert(o.spec.key());
  std::vector<TrialSpec> todo;
  for (const auto& s : specs)
    if (!finished.count(s.key())) todo.push_back(s);
  // Run seed-major: every cell gets seed s before any gets s + 1, so a sweep stopped early (or
  // cut by a deadline) still compares all cells on the same seeds, and each seed's settled bag
  // is used by every cell while it is fresh in the cache. Reports keep the matrix's order.
  std::stable_sort(todo.begin(), todo.end(),
                   [](const TrialSpec& a, const TrialSpec& b) { return a.seed < b.seed; });

  // Rewrite the file without a possibly truncated last line before appending.
  {
    std::ofstream rewrite(jsonl, std::ios::trunc);
    for (const auto& o : done) rewrite << to_json(o).dump() << "\n";
  }
  std::ofstream out(jsonl, std::ios::app);
  if (!out) throw InputError(jsonl + ": cannot open for appending");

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
          o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
      std::lock_guard<std::mutex> lock(mutex);
      out << to_json(o).dump() << "\n";
      out.flush();  // each finished trial survives an interruption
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

std::vector<TrialOutcome> merge_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir) {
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
    return std::tie(a.spec.planner, a.spec.tips, a.spec.bag, a.spec.seed) <
           std::tie(b.spec.planner, b.spec.tips, b.spec.bag, b.spec.seed);
  });
  fs::create_directories(out_dir);
  std::ofstream out((fs::path(out_dir) / "trials.jsonl").string(), std::ios::trunc);
  for (const auto& o : all) out << to_json(o).dump() << "\n";
  out.close();
  write_reports(out_dir, all);
  return all;
}

}  // namespace clearbag::trials
