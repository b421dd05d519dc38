#include "cli/dataset/run_dataset_command.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include <csignal>
#include <signal.h>

#include "io/options/args.hpp"
#include "cli/dataset/child_process.hpp"
#include "cli/dataset/dataset_layout.hpp"
#include "cli/dataset/dataset_split.hpp"
#include "cli/dataset/gpu_allocation.hpp"
#include "cli/dataset/sequence_claim.hpp"
#include "cli/dataset/sequence_status.hpp"
#include "runtime/device_catalog.hpp"
#include "runtime/instance.hpp"

namespace longstream::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage =
    "usage: longstream run --dataset META_ROOT --output OUT_ROOT [--shard i/n] [--devices all|allocated|I,J,...] "
    "[--data-roots-file NAME] [--claim-stale-after SECONDS] [--quiet] [run options]";

constexpr const char* kHelp =
    "\n\nReconstruct every sequence of a dataset: the official layout (META_ROOT/data_roots.txt listing\n"
    "sequences, each with images/<camera>/), or a folder of sequence folders. Each sequence is one\n"
    "`longstream run --input <seq> --output OUT_ROOT/<seq>` child process (its log in\n"
    "OUT_ROOT/logs/<seq>.log), with every other option passed on unchanged (--model, --size, ...).\n"
    "A sequence whose OUT_ROOT/<seq>/summary.json exists (written last) is complete and skipped;\n"
    "a half-written one is redone. A failing sequence is reported and the others go on; the exit\n"
    "status is 0 only when every sequence of the shard is complete. Runs sharing OUT_ROOT (overlapping\n"
    "shards, a second job array) claim each sequence (OUT_ROOT/logs/<seq>.claim) and never run one twice.\n\n"
    "options:\n"
    "  --dataset META_ROOT\n      the dataset (required)\n"
    "  --output OUT_ROOT\n      one output folder per sequence below it (required)\n"
    "  --shard i/n\n      only the sequences at positions k with k % n == i of the list, 0 <= i < n\n"
    "      (one machine of n: a Slurm array task, a GNU parallel job; docs/datasets.md)\n"
    "  --devices all|allocated|I,J,...\n      one worker per listed Vulkan device (`longstream devices`), sequences handed\n"
    "      out as workers free up; an index may repeat (two workers on one device) (default: one worker);\n"
    "      allocated: the GPUs of CUDA_VISIBLE_DEVICES (what Slurm's --gres=gpu:N sets; docs/datasets.md)\n"
    "  --data-roots-file NAME\n      sequence list in META_ROOT (default: data_roots.txt)\n"
    "  --claim-stale-after SECONDS\n      a claim of another host not refreshed for this long is taken over\n"
    "      (default 600; refreshed every tenth of it; docs/datasets.md)\n"
    "  --quiet\n      only failures and the final line\n"
    "  --help\n      show this help\n";

struct Options {
  std::string dataset, output, data_roots_file;
  std::optional<Shard> shard;
  std::optional<std::string> devices;
  double claim_stale_after_s = 600;
  bool quiet = false;
  std::vector<std::string> passthrough;  // for every child `run`
};

Options parse(int argc, char** argv) {
  Options o;
  auto value = [&](int& i, const std::string& name) -> std::string {
    if (i + 1 >= argc) throw io::UsageError(name + " needs a value", kUsage);
    return argv[++i];
  };
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    std::string inline_value;
    bool has_inline = false;
    if (a.rfind("--", 0) == 0 && a.find('=') != std::string::npos) {
      inline_value = a.substr(a.find('=') + 1);
      a = a.substr(0, a.find('='));
      has_inline = true;
    }
    auto take = [&](const std::string& name) { return has_inline ? inline_value : value(i, name); };
    if (a == "--help" || a == "-h") throw io::HelpRequested(std::string(kUsage) + kHelp);
    if (a == "--dataset") {
      o.dataset = take(a);
    } else if (a == "--output") {
      o.output = take(a);
    } else if (a == "--data-roots-file") {
      o.data_roots_file = take(a);
    } else if (a == "--shard") {
      try {
        o.shard = parse_shard(take(a));
      } catch (const std::invalid_argument& e) {
        throw io::UsageError(e.what(), kUsage);
      }
    } else if (a == "--devices") {
      o.devices = take(a);
    } else if (a == "--claim-stale-after") {
      const std::string v = take(a);
      char* end = nullptr;
      o.claim_stale_after_s = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(o.claim_stale_after_s >= 1))
        throw io::UsageError("--claim-stale-after takes a number of seconds >= 1, not '" + v + "'", kUsage);
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--input") {
      throw io::UsageError("--input and --dataset exclude each other (the dataset names the inputs)", kUsage);
    } else if (a == "--mcap") {
      throw io::UsageError("--mcap names one file, not one per sequence: record each sequence afterwards with "
                           "`longstream export OUT_ROOT/<seq> --mcap FILE`", kUsage);
    } else if (a == "--overwrite") {
      throw io::UsageError("--dataset resumes: complete sequences are kept, half-written ones redone; to redo one, "
                       "delete OUT_ROOT/<seq>/summary.json", kUsage);
    } else {
      o.passthrough.push_back(argv[i]);
    }
  }
  if (o.dataset.empty()) throw io::UsageError("missing required option --dataset", kUsage);
  if (o.output.empty()) throw io::UsageError("missing required option --output", kUsage);
  if (o.devices)
    for (const auto& p : o.passthrough)
      if (p == "--device" || p.rfind("--device=", 0) == 0)
        throw io::UsageError("give --devices (one worker per device) or --device, not both", kUsage);
  return o;
}

std::vector<vk::DeviceCaps> vulkan_devices() {
  vk::Instance instance;
  return vk::DeviceCatalog(instance).devices();
}

// --devices: a list of indices, "all", or "allocated" (the scheduler's GPUs for this job).
std::vector<int> device_slots(const std::string& text, bool quiet) {
  const auto devices = vulkan_devices();
  if (text != "allocated") return parse_device_list(text, devices.size());
  const GpuAllocation a = allocated_devices([](const char* name) { return std::getenv(name); }, devices);
  if (!quiet) {
    std::string list;
    for (int d : a.devices) list += (list.empty() ? "" : ", ") + std::to_string(d) + " (" + devices[size_t(d)].name + ")";
    std::fprintf(stderr, "run --dataset: the allocated GPUs (%s=%s) are Vulkan device%s %s\n", a.variable.c_str(),
                 a.value.c_str(), a.devices.size() == 1 ? "" : "s", list.c_str());
  }
  return a.devices;
}

// SIGINT / SIGTERM (Ctrl-C, a scheduler's cancel) go on to the workers: they stop, are
// reported as failed (their outputs stay half-written, so a rerun redoes them), and no
// further sequence starts.
constexpr size_t kMaxWorkers = 256;
volatile pid_t g_workers[kMaxWorkers];
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void forward_stop_signal(int sig) {
  g_stop_signal = sig;
  for (size_t i = 0; i < kMaxWorkers; ++i)
    if (g_workers[i] > 0) ::kill(g_workers[i], sig);
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = forward_stop_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int run_dataset(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::vector<int> slots{-1};  // -1: the child picks its device (--device or the default)
  if (o.devices) {
    try {
      slots = device_slots(*o.devices, o.quiet);
    } catch (const std::invalid_argument& e) {
      throw io::UsageError(e.what(), kUsage);
    }
  }
  const auto all = list_dataset_sequences(o.dataset, o.data_roots_file);
  std::set<std::string> names;
  for (const auto& s : all)
    if (s.name == "logs")
      throw DatasetError(o.dataset + ": a sequence named 'logs' would share OUT_ROOT/logs/ with the run logs");
  for (const auto& s : all)
    if (!names.insert(s.name).second)
      throw DatasetError(o.dataset + ": two sequences are named '" + s.name + "' (their outputs would collide)");
  const auto positions = shard_positions(all.size(), o.shard.value_or(Shard{}));

  const fs::path out_root(o.output), logs = out_root / "logs";
  fs::create_directories(logs);
  std::deque<size_t> pending;
  size_t skipped = 0;
  for (size_t k : positions) {
    if (run_output_complete((out_root / all[k].name).string())) {
      ++skipped;
      if (!o.quiet) std::fprintf(stderr, "%s: complete, skipped\n", all[k].name.c_str());
    } else {
      pending.push_back(k);
    }
  }
  const size_t total = positions.size();
  if (!o.quiet)
    std::fprintf(stderr, "run --dataset: %zu sequences%s, %zu to run, %zu worker%s\n", total,
                 o.shard ? (" (shard " + std::to_string(o.shard->index) + "/" + std::to_string(o.shard->count) +
                            " of " + std::to_string(all.size()) + ")")
                               .c_str()
                         : "",
                 pending.size(), slots.size(), slots.size() == 1 ? "" : "s");

  const std::string exe = self_executable();
  if (slots.size() > kMaxWorkers) throw io::UsageError("--devices: at most 256 workers", kUsage);
  install_stop_handlers();
  struct Running {
    size_t seq;
    size_t slot;
    std::chrono::steady_clock::time_point start;
    std::unique_ptr<SequenceClaim> claim;  // released when the worker has ended
  };
  std::map<pid_t, Running> running;
  std::vector<bool> busy(slots.size(), false);
  std::vector<std::string> failed;
  std::deque<size_t> deferred;   // claimed by another run: tried again while this one goes on
  std::set<size_t> told_held;    // whose holder was printed
  size_t done = 0, elsewhere = 0;  // run here; found complete (another run's work) when due
  bool usage_error = false;
  const auto start = std::chrono::steady_clock::now();
  auto last_heartbeat = start;
  const double heartbeat_s = std::max(1.0, o.claim_stale_after_s / 10);

  struct Claimed {
    size_t seq;
    std::unique_ptr<SequenceClaim> claim;
  };
  // The next sequence a free worker may run, with its claim: from the list first, then the
  // ones another run held (each tried once per round, `retries` of them left).
  auto take_next = [&](size_t& retries) -> std::optional<Claimed> {
    while (!pending.empty() || retries > 0) {
      size_t k;
      if (!pending.empty()) {
        k = pending.front();
        pending.pop_front();
      } else {
        k = deferred.front();
        deferred.pop_front();
        --retries;
      }
      const std::string name = all[k].name, dir = (out_root / name).string();
      try {
        ClaimAttempt a;
        if (!run_output_complete(dir)) a = try_claim(claim_path(o.output, name), o.claim_stale_after_s);
        // Complete now, or once claimed (its holder may have finished just before): another run's work.
        if (run_output_complete(dir)) {
          ++elsewhere;
          if (!o.quiet) std::fprintf(stderr, "%s: completed by another run, skipped\n", name.c_str());
          continue;
        }
        if (!a.claim) {
          deferred.push_back(k);
          if (told_held.insert(k).second && !o.quiet)
            std::fprintf(stderr, "%s: claimed by %s; left to it (taken if it fails or its claim goes stale)\n",
                         name.c_str(), a.holder.describe().c_str());
          continue;
        }
        if (!a.took_over.empty())
          std::fprintf(stderr, "%s: took over the stale claim of %s (%s)\n", name.c_str(), a.holder.describe().c_str(),
                       a.took_over.c_str());
        return Claimed{k, std::move(a.claim)};
      } catch (const std::runtime_error& e) {
        failed.push_back(name);
        std::fprintf(stderr, "%s: FAILED: %s\n", name.c_str(), e.what());
      }
    }
    return std::nullopt;
  };

  while (!pending.empty() || !running.empty() || !deferred.empty()) {
    size_t retries = deferred.size();
    for (size_t slot = 0; slot < slots.size() && !usage_error && !g_stop_signal; ++slot) {
      if (busy[slot]) continue;
      std::optional<Claimed> next = take_next(retries);
      if (!next) break;
      const size_t k = next->seq;
      const DatasetSequence& seq = all[k];
      const fs::path out = out_root / seq.name;
      std::vector<std::string> args{exe, "run", "--input", seq.root, "--output", out.string()};
      args.insert(args.end(), o.passthrough.begin(), o.passthrough.end());
      if (slots[slot] >= 0) args.insert(args.end(), {"--device", std::to_string(slots[slot])});
      std::error_code ec;
      if (fs::exists(out, ec) && !fs::is_empty(out, ec)) args.push_back("--overwrite");  // half-written: redo
      const std::string log = (logs / (seq.name + ".log")).string();
      try {
        const pid_t pid = spawn_logged(args, log);
        running[pid] = Running{k, slot, std::chrono::steady_clock::now(), std::move(next->claim)};
        g_workers[slot] = pid;
        if (g_stop_signal) ::kill(pid, g_stop_signal);  // the signal came while it started
        busy[slot] = true;
        if (!o.quiet)
          std::fprintf(stderr, "%s: started%s (log %s)\n", seq.name.c_str(),
                       slots[slot] >= 0 ? (" on device " + std::to_string(slots[slot])).c_str() : "", log.c_str());
      } catch (const std::runtime_error& e) {
        failed.push_back(seq.name);
        std::fprintf(stderr, "%s: FAILED: %s\n", seq.name.c_str(), e.what());
      }
    }
    if (running.empty() && (usage_error || g_stop_signal || (pending.empty() && deferred.empty()))) break;
    // With nothing running this is the pause before the held sequences are tried again.
    const ChildExit ex = wait_any_child_for(1.0);
    if (seconds_since(last_heartbeat) >= heartbeat_s) {
      for (const auto& entry : running) entry.second.claim->refresh();
      last_heartbeat = std::chrono::steady_clock::now();
    }
    const auto it = running.find(ex.pid);
    if (it == running.end()) continue;  // none ended, or not a worker of ours
    const Running r = std::move(it->second);
    running.erase(it);
    busy[r.slot] = false;
    g_workers[r.slot] = 0;
    const DatasetSequence& seq = all[r.seq];
    const std::string log = (logs / (seq.name + ".log")).string();
    const double secs = seconds_since(r.start);
    if (ex.code == 0 && run_output_complete((out_root / seq.name).string())) {
      ++done;
      if (!o.quiet)
        std::fprintf(stderr, "%s: done in %.1f s [%zu/%zu complete, %zu failed, %.0f s elapsed, ~%.0f s left]\n",
                     seq.name.c_str(), secs, done + skipped + elsewhere, total, failed.size(), seconds_since(start),
                     // Wall time per finished sequence so far (all workers together) x what is left.
                     seconds_since(start) / double(done) * double(pending.size() + deferred.size() + running.size()));
    } else {
      failed.push_back(seq.name);
      const std::string why = ex.signalled ? "killed by signal " + std::to_string(ex.code - 128)
                                           : "exit " + std::to_string(ex.code);
      std::fprintf(stderr, "%s: FAILED (%s): %s (log %s)\n", seq.name.c_str(), why.c_str(), last_line(log).c_str(),
                   log.c_str());
      // A usage error fails every sequence alike: stop handing out more.
      if (!ex.signalled && ex.code == 2 && !usage_error) {
        usage_error = true;
        std::fprintf(stderr, "run --dataset: the run options were refused; not starting the %zu remaining "
                     "sequences\n", pending.size() + deferred.size());
      }
    }
  }
  const size_t not_started = usage_error || g_stop_signal ? pending.size() + deferred.size() : 0;
  if (g_stop_signal) std::fprintf(stderr, "run --dataset: stopped by signal %d\n", int(g_stop_signal));
  std::fprintf(stderr, "run --dataset: %zu of %zu sequences complete (%zu run now, %zu already complete%s), %zu failed%s\n",
               done + skipped + elsewhere, total, done, skipped,
               elsewhere ? (", " + std::to_string(elsewhere) + " by another run").c_str() : "", failed.size(),
               not_started ? (", " + std::to_string(not_started) + " not started").c_str() : "");
  for (const auto& f : failed) std::fprintf(stderr, "  failed: %s (log %s)\n", f.c_str(), (logs / (f + ".log")).c_str());
  return failed.empty() && not_started == 0 ? 0 : 1;
}

}  // namespace longstream::cli
