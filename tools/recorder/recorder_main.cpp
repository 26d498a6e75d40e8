// ilogmr-recorder: records demonstrations from the LCM state stream into the store, and lists,
// exports, imports and deletes stored demonstrations.
#include <lcm/lcm-cpp.hpp>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <mutex>

#include "cli/app.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/clock.hpp"
#include "protocol/udpm_port.hpp"
#include "recorder/recorder.hpp"
#include "recorder/task_recorder.hpp"
#include "store/demo_csv.hpp"
#include "store/demo_store.hpp"
#include "store/points_csv.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

using ilogmr::wall_utime;

std::string utc(std::int64_t utime) {
  const std::time_t t = static_cast<std::time_t>(utime / 1'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

std::mutex g_print_mu;
void println(const std::string& line) {
  std::lock_guard<std::mutex> lock(g_print_mu);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

int cmd_record(const std::string& url, const std::string& path, ilogmr::recorder::RecorderOptions ro, int exit_after) {
  ilogmr::store::DemoStore store(path);
  if (const std::string why = ilogmr::udpm_port_problem(url); !why.empty()) {
    std::fprintf(stderr, "recorder: %s\n", why.c_str());
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "recorder: cannot open LCM on %s (multicast route missing? see tools/lib/multicast-route)\n",
                 url.c_str());
    return 2;
  }
  ro.log = println;
  std::atomic<int> committed{0};
  ilogmr::recorder::Recorder rec(lcm, store, ro);
  rec.set_on_commit([&](const ilogmr::recorder::CommitReport&) { ++committed; });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  println("recorder: recording into " + path + " (" + std::to_string(store.list().size()) +
          " demonstration(s) stored) from " + url + "; Ctrl-C to stop");
  while (!g_stop && (exit_after <= 0 || committed < exit_after)) {
    lcm.handleTimeout(100);
    rec.poll();  // a demonstration whose END is overdue is dropped even when no state comes
  }
  if (rec.collecting()) println("recorder: a demonstration in progress was discarded");
  rec.flush();
  const auto s = rec.stats();
  std::fprintf(stderr,
               "recorder: %lld committed (%lld samples published), %lld cancelled, %lld without END (timed out), "
               "refused %lld too long / %lld too "
               "short / %lld scene reset, %lld "
               "store failures; %lld states; rejected %lld undecodable, %lld non-finite, %lld bad size, %lld out of "
               "order, %lld implausible\n",
               static_cast<long long>(s.committed), static_cast<long long>(s.samples_published),
               static_cast<long long>(s.cancelled), static_cast<long long>(s.timed_out),
               static_cast<long long>(s.refused_too_long), static_cast<long long>(s.refused_too_short),
               static_cast<long long>(s.refused_scene_change), static_cast<long long>(s.store_failures),
               static_cast<long long>(s.states), static_cast<long long>(s.rejected_decode),
               static_cast<long long>(s.rejected_nonfinite), static_cast<long long>(s.rejected_size),
               static_cast<long long>(s.rejected_out_of_order), static_cast<long long>(s.rejected_implausible));
  return 0;
}

int cmd_list(const std::string& path) {
  ilogmr::store::DemoStore store(path, /*read_only=*/true);
  const auto infos = store.list();
  std::printf("%6s %8s %9s  %-19s  %-7s %s\n", "id", "samples", "duration", "created (UTC)", "status", "source");
  int bad = 0;
  for (const auto& d : infos) {
    std::string status = "ok";
    double dur = 0.0;
    try {
      const auto s = store.load(d.id);
      dur = static_cast<double>(s.back().utime - s.front().utime) * 1e-6;
    } catch (const ilogmr::store::StoreError& e) {
      status = e.what();
      ++bad;
    }
    std::printf("%6lld %8lld %7.2f s  %-19s  %-7s %s\n", static_cast<long long>(d.id),
                static_cast<long long>(d.num_samples), dur, utc(d.created_utime).c_str(),
                status == "ok" ? "ok" : "CORRUPT", d.source.c_str());
    if (status != "ok") std::printf("         %s\n", status.c_str());
  }
  std::printf("%zu demonstration(s) in %s%s\n", infos.size(), path.c_str(),
              bad > 0 ? (", " + std::to_string(bad) + " failing verification").c_str() : "");
  return bad > 0 ? 1 : 0;
}

int cmd_export(const std::string& path, const std::string& csv, const std::vector<std::int64_t>& ids) {
  ilogmr::store::DemoStore store(path, /*read_only=*/true);
  std::vector<ilogmr::store::CsvDemo> demos;
  if (ids.empty()) {
    for (const auto& [info, samples] : store.load_all()) {
      demos.push_back(ilogmr::store::csv_demo_from_samples(std::to_string(info.id), samples));
    }
  } else {
    for (std::int64_t id : ids)
      demos.push_back(ilogmr::store::csv_demo_from_samples(std::to_string(id), store.load(id)));
  }
  std::size_t rows = 0;
  for (const auto& d : demos) rows += d.t.size();
  if (csv == "-") {
    ilogmr::store::write_demo_csv(std::cout, demos);
    std::cout.flush();
  } else {
    std::ofstream out(csv);
    if (!out) {
      std::fprintf(stderr, "recorder: %s: cannot open for writing\n", csv.c_str());
      return 2;
    }
    ilogmr::store::write_demo_csv(out, demos);
    out.close();
    if (!out) {
      std::fprintf(stderr, "recorder: %s: write error\n", csv.c_str());
      return 2;
    }
    std::printf("recorder: exported %zu demonstration(s), %zu rows, to %s\n", demos.size(), rows, csv.c_str());
  }
  return 0;
}

// LCM on url for announcing imported demonstrations, or nullptr (with a warning) when it cannot open.
std::unique_ptr<lcm::LCM> open_for_publishing(const std::string& url) {
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (lcm->good()) return lcm;
  std::fprintf(stderr, "recorder: warning: cannot open LCM on %s; imported without publishing\n", url.c_str());
  return nullptr;
}

// All or nothing: every demonstration of the file is checked (the CSV's syntax, then the bounds the
// recorder applies to live states) before one transaction commits them all.
int cmd_import(const std::string& url, const std::string& path, const std::string& csv, bool publish, double rate) {
  const auto demos = ilogmr::store::read_demo_csv(csv);
  const ilogmr::store::Plausibility bounds;
  std::vector<ilogmr::store::PendingDemo> pending;
  for (const auto& d : demos) {
    ilogmr::store::check_plausible(d, bounds, csv);
    pending.push_back({ilogmr::store::demo_samples(d), "csv:" + csv + ":" + d.label});
  }
  ilogmr::store::DemoStore store(path);
  const std::vector<std::int64_t> ids = store.commit_all(pending);
  std::unique_ptr<lcm::LCM> lcm = publish ? open_for_publishing(url) : nullptr;
  const std::int64_t instance_id = ilogmr::recorder::draw_instance_id();  // announced with each commit
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (lcm) ilogmr::recorder::publish_samples(*lcm, ids[i], pending[i].samples, rate, instance_id);
    char line[256];
    std::snprintf(line, sizeof line, "recorder: demonstration %lld committed: %zu samples from %s demo '%s'%s",
                  static_cast<long long>(ids[i]), pending[i].samples.size(), csv.c_str(), demos[i].label.c_str(),
                  lcm ? "; samples published on ILOGMR_SAMPLE" : "");
    println(line);
  }
  return 0;
}

// Live recording of task_state_t demonstrations (--task-space without a subcommand, or record).
int cmd_record_space(const std::string& url, const std::string& path, const ilogmr::recorder::RecorderOptions& ro,
                     int exit_after, const ilogmr::task::TaskSpace& space) {
  ilogmr::store::DemoStore store(path, /*read_only=*/false, space);
  if (const std::string why = ilogmr::udpm_port_problem(url); !why.empty()) {
    std::fprintf(stderr, "recorder: %s\n", why.c_str());
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "recorder: cannot open LCM on %s\n", url.c_str());
    return 2;
  }
  ilogmr::recorder::TaskRecorderOptions to;
  to.max_samples = ro.max_samples;
  to.source = ro.source;
  to.publish = ro.publish;
  to.publish_rate_hz = ro.publish_rate_hz;
  to.log = println;
  ilogmr::recorder::TaskRecorder rec(lcm, store, space, to);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  println("recorder: recording task_state_t (" + ilogmr::task::signature(space) + ") into " + path + " from " + url +
          "; Ctrl-C to stop");
  while (!g_stop && (exit_after <= 0 || rec.stats().committed < exit_after)) lcm.handleTimeout(100);
  const auto& s = rec.stats();
  std::fprintf(
      stderr,
      "recorder: %lld committed (%lld samples published), %lld cancelled, %lld refused; %lld states, %lld rejected\n",
      static_cast<long long>(s.committed), static_cast<long long>(s.samples_published),
      static_cast<long long>(s.cancelled), static_cast<long long>(s.refused), static_cast<long long>(s.states),
      static_cast<long long>(s.rejected_state));
  return 0;
}

// --task-space: the store is a schema-2 store of that space, its CSV one column per point coordinate.
int cmd_list_space(const std::string& path, const ilogmr::task::TaskSpace& space) {
  const ilogmr::store::DemoStore store(path, /*read_only=*/true, space);
  const auto all = store.load_all_points();  // verifies every demonstration (throws naming the bad one)
  std::printf("%6s %8s %9s  %s\n", "id", "samples", "duration", "source");
  for (const auto& [info, samples] : all) {
    std::printf("%6lld %8lld %7.2f s  %s\n", static_cast<long long>(info.id), static_cast<long long>(info.num_samples),
                static_cast<double>(samples.back().utime - samples.front().utime) * 1e-6, info.source.c_str());
  }
  std::printf("%zu demonstration(s) in %s (task space: %s)\n", all.size(), path.c_str(),
              ilogmr::task::signature(space).c_str());
  return 0;
}

int cmd_export_space(const std::string& path, const std::string& csv, const ilogmr::task::TaskSpace& space) {
  const ilogmr::store::DemoStore store(path, /*read_only=*/true, space);
  std::vector<std::pair<std::string, std::vector<ilogmr::store::PointSample>>> demos;
  for (auto& [info, samples] : store.load_all_points()) demos.emplace_back(std::to_string(info.id), std::move(samples));
  std::ofstream out(csv);
  if (!out) {
    std::fprintf(stderr, "recorder: %s: cannot open for writing\n", csv.c_str());
    return 2;
  }
  ilogmr::store::write_points_csv(out, space, demos);
  out.close();
  if (!out) {
    std::fprintf(stderr, "recorder: %s: write error\n", csv.c_str());
    return 2;
  }
  std::printf("recorder: exported %zu demonstration(s) to %s\n", demos.size(), csv.c_str());
  return 0;
}

int cmd_import_space(const std::string& url, const std::string& path, const std::string& csv, bool publish, double rate,
                     const ilogmr::task::TaskSpace& space) {
  const auto demos = ilogmr::store::read_points_csv(csv, space);
  std::vector<ilogmr::store::PendingPointDemo> pending;
  for (const auto& d : demos)
    pending.push_back({ilogmr::store::points_samples(d, space, csv), "csv:" + csv + ":" + d.label});
  ilogmr::store::DemoStore store(path, /*read_only=*/false, space);
  const std::vector<std::int64_t> ids = store.commit_points(pending);
  std::unique_ptr<lcm::LCM> lcm = publish ? open_for_publishing(url) : nullptr;
  const std::int64_t instance_id = ilogmr::recorder::draw_instance_id();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (lcm) ilogmr::recorder::publish_point_samples(*lcm, ids[i], space, pending[i].samples, rate, instance_id);
    std::printf("recorder: demonstration %lld committed: %zu samples from %s demo '%s'%s\n",
                static_cast<long long>(ids[i]), pending[i].samples.size(), csv.c_str(), demos[i].label.c_str(),
                lcm ? "; samples published on ILOGMR_TASK_SAMPLE" : "");
  }
  return 0;
}

int cmd_delete(const std::string& url, const std::string& path, const std::vector<std::int64_t>& ids, bool publish,
               const ilogmr::task::TaskSpace& space) {
  ilogmr::store::DemoStore store(path, /*read_only=*/false, space);
  std::unique_ptr<lcm::LCM> lcm;
  if (publish) {
    lcm = std::make_unique<lcm::LCM>(url);
    if (!lcm->good()) lcm.reset();
  }
  int missing = 0;
  const std::int64_t instance_id = ilogmr::recorder::draw_instance_id();
  for (std::int64_t id : ids) {
    if (!store.remove(id)) {
      std::fprintf(stderr, "recorder: no demonstration %lld in %s\n", static_cast<long long>(id), path.c_str());
      ++missing;
      continue;
    }
    bool announced = false;
    if (lcm) {
      ilogmr::demo_event_t e{};
      e.utime = wall_utime();
      e.type = ilogmr::demo_event_t::DELETED;
      e.demo_id = id;
      e.source_id = instance_id;
      announced = lcm->publish(ilogmr::channels::kDemoEvent, &e) == 0;
    }
    std::printf("recorder: demonstration %lld deleted from %s%s\n", static_cast<long long>(id), path.c_str(),
                announced ? "; DELETED published on ILOGMR_DEMO_EVENT" : "");
    if (publish && !announced) {
      std::fprintf(stderr, "recorder: warning: could not publish DELETED on %s: a running controller still holds it\n",
                   url.c_str());
    }
  }
  return missing > 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilogmr-recorder: records demonstrations (the states between BEGIN and END on ILOGMR_DEMO_EVENT) into\n"
      "a durable store and publishes their samples on ILOGMR_SAMPLE; lists, exports, imports and deletes them.\n"
      "Without a subcommand it records."};
  app.fallthrough();
  app.require_subcommand(0, 1);
  std::string url = ilogmr::channels::kDefaultUrl;
  std::string path = "ilogmr.db";
  app.add_option("--url", url, "LCM URL")->capture_default_str();
  app.add_option("--store", path, "Demonstration store (SQLite file)")->capture_default_str();
  std::string task_space_path;
  app.add_option(
         "--task-space", task_space_path,
         "Task space file (src/protocol/task_spaces/): record task_state_t demonstrations, list, export, import "
         "and delete demonstrations of that space "
         "(CSV columns demo,t,<point>_x,<point>_y[,<point>_z]...,vel_*; src/store/points_csv.hpp)")
      ->check(CLI::ExistingFile);

  ilogmr::recorder::RecorderOptions ro;
  int exit_after = 0;
  bool no_publish = false;
  auto* record = app.add_subcommand("record", "Record demonstrations from LCM (the default)");
  record->add_option("--max-samples", ro.max_samples, "Refuse demonstrations longer than this [samples]")
      ->capture_default_str()
      ->check(CLI::Range(2, 10'000'000));
  record->add_option("--source", ro.source, "Source recorded with each demonstration")->capture_default_str();
  record->add_option("--publish-rate", ro.publish_rate_hz, "Sample messages per second after a commit (0: unpaced)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  record->add_flag("--no-publish", no_publish, "Do not publish committed samples");
  record
      ->add_option("--demo-timeout-s", ro.demo_timeout_s,
                   "Drop a demonstration whose END has not come this long after its BEGIN [s] (0: never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  record
      ->add_option("--exit-after", exit_after,
                   "Exit after committing this many demonstrations (0: run until SIGINT/SIGTERM)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);

  app.add_subcommand("list", "List stored demonstrations and verify each (exit 1 if any fails)");

  std::string csv;
  std::vector<std::int64_t> ids;
  auto* exp = app.add_subcommand(
      "export", "Export demonstrations as CSV (demo,t,hand_x,hand_y,object_x,object_y,start_x,start_y,vel_x,vel_y)");
  exp->add_option("--csv", csv, "Output file ('-' for stdout)")->required();
  exp->add_option("--id", ids, "Only these demonstrations (repeatable)");

  std::string import_csv;
  bool import_no_publish = false;
  double import_rate = 10'000.0;
  auto* imp = app.add_subcommand(
      "import",
      "Commit the demonstrations of a CSV file (demo,t,hand_x,hand_y,object_x,object_y) and publish their samples");
  imp->add_option("--csv", import_csv, "Input file")->required()->check(CLI::ExistingFile);
  imp->add_flag("--no-publish", import_no_publish, "Do not publish the samples");
  imp->add_option("--publish-rate", import_rate, "Sample messages per second (0: unpaced)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);

  std::vector<std::int64_t> del_ids;
  bool del_no_publish = false;
  auto* del =
      app.add_subcommand("delete", "Delete demonstrations and publish DELETED so a running controller forgets them");
  del->add_option("id", del_ids, "Demonstration id(s)")->required();
  del->add_flag("--no-publish", del_no_publish, "Do not publish DELETED");

  ilogmr::cli::add_version_flag(app, "ilogmr-recorder");
  ILOGMR_CLI_PARSE(app, argc, argv);
  try {
    if (!task_space_path.empty()) {
      const ilogmr::task::TaskSpace space = ilogmr::task::load_task_space(task_space_path);
      if (app.got_subcommand("list")) return cmd_list_space(path, space);
      if (app.got_subcommand("export")) return cmd_export_space(path, csv, space);
      if (app.got_subcommand("import"))
        return cmd_import_space(url, path, import_csv, !import_no_publish, import_rate, space);
      if (app.got_subcommand("delete")) return cmd_delete(url, path, del_ids, !del_no_publish, space);
      ro.publish = !no_publish;
      return cmd_record_space(url, path, ro, exit_after, space);
    }
    if (app.got_subcommand("list")) return cmd_list(path);
    if (app.got_subcommand("export")) return cmd_export(path, csv, ids);
    if (app.got_subcommand("import")) return cmd_import(url, path, import_csv, !import_no_publish, import_rate);
    if (app.got_subcommand("delete"))
      return cmd_delete(url, path, del_ids, !del_no_publish, ilogmr::task::arm_task_space());
    ro.publish = !no_publish;
    return cmd_record(url, path, ro, exit_after);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "recorder: %s\n", e.what());
    return 2;
  }
}
