// splatrig view RIG [--motion M.json]... [--port P] [--host 127.0.0.1]: the browser player and
// pose editor (handoff/web_viewer.h) served from memory by a local HTTP server (cpp-httplib).
// Only the page's own files are served (an exact path lookup: nothing from the disk, no
// traversal), GET and HEAD only, small requests only; nothing is written.
// Eigen (through the rig headers) before httplib.h: httplib brings <resolv.h>, whose `_res`
// macro breaks Eigen's parameters of that name.
#include "splatrig/handoff/web_viewer.h"
#include "splatrig/rig/rig_dir.h"

#include <httplib.h>
#include <pthread.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "rig_common.h"

namespace splatrig::cli {

namespace {

struct ViewArgs {
  std::string rig, host = "127.0.0.1";
  std::vector<std::string> motions;
  int port = 8765;
  double exit_after_s = 0;
};

const char* content_type(const std::string& path) {
  auto ends = [&](const char* e) {
    const std::string s(e);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".json")) return "application/json";
  return "application/octet-stream";
}

int run_view(const ViewArgs& a) {
  if (a.port < 0 || a.port > 65535) return report(usage_error("--port must be 0..65535"));
  Result<rig::RigData> rig = rig::read_rig_dir(a.rig);
  if (!rig) return report(rig.status());
  Result<std::vector<handoff::NamedMotion>> motions = read_named_motions(a.motions);
  if (!motions) return report(motions.status());
  Result<std::vector<handoff::ViewerFile>> files = handoff::viewer_files(*rig, *motions);
  if (!files) return report(files.status());
  std::map<std::string, const handoff::ViewerFile*> by_path;
  std::size_t rig_bytes = 0;
  for (const handoff::ViewerFile& f : *files) {
    by_path["/" + f.path] = &f;
    if (f.rig_data) rig_bytes += f.bytes.size();
  }
  by_path["/"] = by_path.at("/index.html");

  // SIGINT / SIGTERM are taken by one thread that stops the server (the handlers run on
  // httplib's threads, which inherit the blocked mask).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  httplib::Server server;
  server.set_payload_max_length(64 * 1024);
  server.set_tcp_nodelay(true);  // keep-alive responses without Nagle's 40 ms stalls
  server.set_keep_alive_max_count(1000);
  server.set_read_timeout(10, 0);
  server.set_write_timeout(30, 0);
  auto serve = [&](const httplib::Request& req, httplib::Response& res) {
    const auto it = by_path.find(req.path);
    if (it == by_path.end()) {
      res.status = 404;
      res.set_content("not found\n", "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(it->second->bytes, content_type(it->second->path));
  };
  server.Get(".*", serve);
  auto refuse = [](const httplib::Request&, httplib::Response& res) {
    res.status = 405;
    res.set_header("Allow", "GET, HEAD");
    res.set_content("only GET and HEAD\n", "text/plain");
  };
  server.Post(".*", refuse);
  server.Put(".*", refuse);
  server.Delete(".*", refuse);
  server.Patch(".*", refuse);
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) res.set_content(std::to_string(res.status) + "\n", "text/plain");
  });

  int port = a.port;
  if (port == 0) {
    port = server.bind_to_any_port(a.host);
    if (port <= 0) return report(usage_error("cannot listen on " + a.host + " (any port)"));
  } else if (!server.bind_to_port(a.host, port)) {
    return report(usage_error("cannot listen on " + a.host + ":" + std::to_string(port) +
                              " (in use? try --port 0 for any free port)"));
  }
  std::thread stopper([&] {
    if (a.exit_after_s > 0) {
      const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::duration<double>(a.exit_after_s));
      const auto whole = std::chrono::duration_cast<std::chrono::seconds>(wait);
      timespec t{static_cast<time_t>(whole.count()), static_cast<long>((wait - whole).count())};
      sigtimedwait(&stop_signals, nullptr, &t);
    } else {
      int sig = 0;
      sigwait(&stop_signals, &sig);
    }
    server.stop();
  });
  const std::string host_shown = a.host == "0.0.0.0" ? "127.0.0.1" : a.host;
  std::printf("splatrig view: http://%s:%d/ (%zu Gaussians, %zu motion%s, %.1f MB of rig data, "
              "%.1f bytes per Gaussian); Ctrl-C stops\n",
              host_shown.c_str(), port, rig->avatar.size(), motions->size(),
              motions->size() == 1 ? "" : "s", static_cast<double>(rig_bytes) / 1e6,
              static_cast<double>(rig_bytes) /
                  static_cast<double>(std::max<std::size_t>(1, rig->avatar.size())));
  std::fflush(stdout);
  const bool served = server.listen_after_bind();
  pthread_kill(stopper.native_handle(), SIGTERM);  // wakes the stopper if it still waits
  stopper.join();
  if (!served) return report(write_error("the server stopped with an error"));
  return kExitOk;
}

}  // namespace

void add_view_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* sub = app.add_subcommand(
      "view",
      "Open a rig in the browser: serves a local page (three.js + Spark, posing on the GPU with "
      "Spark's dual-quaternion SplatSkinning and the rig's smooth weights) with a player for "
      "the --motion files (play, pause, speed, loop, scrubbing, skeleton overlay, orbit camera, "
      "background, frame rate) and a pose editor (pick a joint, rotate it about the rig axes, "
      "see the commands, save pose.json and key frames as motion.json). Prints the URL; "
      "Ctrl-C stops. Needs npm's three and @sparkjsdev/spark in the cache "
      "(scripts/fetch_npm_tools.sh). `export RIG --html DIR` writes the same page as a folder.");
  sub->add_option("RIG", args->rig, "Rig directory (written by bind or rig)")->required();
  sub->add_option("--motion", args->motions,
                  "Motion JSON (splatrig.motion/1) or pose JSON to play; repeatable");
  sub->add_option("--port", args->port, "TCP port (0: any free port, printed)")->capture_default_str();
  sub->add_option("--host", args->host,
                  "Address to listen on (default 127.0.0.1: this machine only; 0.0.0.0 shares "
                  "the page on the network)")
      ->capture_default_str();
  sub->add_option("--exit-after", args->exit_after_s,
                  "Stop after this many seconds (for scripts and tests; default: run until "
                  "Ctrl-C)");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_view(*args); }; });
}

}  // namespace splatrig::cli
