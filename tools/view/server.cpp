#include "tools/view/server.h"

#include <httplib.h>
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "tools/lib/config_json.h"

namespace lxg::view {
namespace {

using nlohmann::json;

std::atomic<bool> g_stopping{false};

void reply_json(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void refuse(httplib::Response& res, const std::string& why) {
  std::fprintf(stderr, "lxguard view: %s\n", why.c_str());
  reply_json(res, json{{"ok", false}, {"error", why}}, 400);
}

const char* content_type(const std::string& name) {
  if (name.ends_with(".html")) return "text/html; charset=utf-8";
  // Not text/javascript: the library would brotli-compress each script on every request (seconds
  // for three.js), which is pointless over loopback. Browsers take this as JavaScript too.
  if (name.ends_with(".js")) return "application/x-javascript; charset=utf-8";
  if (name.ends_with(".css")) return "text/css; charset=utf-8";
  return "application/octet-stream";
}

// A config from the page's text, validated exactly as `lxguard config --check` validates a file.
bool page_config(const std::string& text, Config* out, std::string* error) {
  if (!tools::parse_config_json(text, out, error)) {
    *error = "config: " + *error;
    return false;
  }
  return true;
}

// Writes the effective config to `path` and reads it back as `lxguard config --check` would.
bool save_config(const Config& c, const std::string& path, std::string* written, std::string* error) {
  if (path.empty()) {
    *error = "save: give the path to write the config to";
    return false;
  }
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(path, ec);
  const std::string shown = ec ? path : abs.string();
  {
    std::ofstream out(path, std::ios::trunc);
    out << tools::config_to_json(c) << '\n';
    out.close();
    if (!out) {
      *error = shown + ": cannot write";
      return false;
    }
  }
  Config back;
  if (!tools::load_config_file(path, &back, error)) return false;
  *written = shown;
  return true;
}

void control(Player& player, const httplib::Request& req, httplib::Response& res) {
  json body = json::parse(req.body, nullptr, false);
  if (body.is_discarded() || !body.is_object() || !body.contains("action") || !body["action"].is_string())
    return refuse(res, "control: expected {\"action\": \"play\"|\"pause\"|\"step\"|\"seek\"|\"calibrate\", ...}");
  const std::string action = body["action"];
  std::string why;
  if (action == "play") {
    const double speed = body.contains("speed") && body["speed"].is_number() ? body["speed"].get<double>() : 1.0;
    why = player.play(speed);
  } else if (action == "pause") {
    why = player.pause();
  } else if (action == "step") {
    why = player.step();
  } else if (action == "seek") {
    if (!body.contains("frame") || !body["frame"].is_number_integer()) return refuse(res, "seek: expected an integer frame");
    why = player.seek(body["frame"].get<std::int64_t>());
  } else if (action == "calibrate") {
    if (!body.contains("sweeps") || !body["sweeps"].is_number_unsigned() || body["sweeps"].get<std::uint64_t>() < 1 ||
        body["sweeps"].get<std::uint64_t>() > 16)
      return refuse(res, "calibrate: sweeps: expected an integer in 1..16");
    why = player.calibrate(static_cast<std::uint32_t>(body["sweeps"].get<std::uint64_t>()));
  } else {
    return refuse(res, "control: unknown action '" + action + "'");
  }
  if (!why.empty()) return refuse(res, action + ": " + why);
  reply_json(res, json{{"ok", true}});
}

void routes(httplib::Server& svr, Player& player, const std::string& web_dir) {
  // The page's files: plain names from the web folder only (no path reaches outside it).
  auto file = [web_dir](const std::string& name, httplib::Response& res) {
    std::ifstream in(web_dir + "/" + name, std::ios::binary);
    if (!in) {
      res.status = 404;
      res.set_content(name + ": not in " + web_dir + " (make builds it)", "text/plain");
      return;
    }
    res.set_content(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()),
                    content_type(name));
    res.set_header("Cache-Control", "no-cache");
  };
  svr.Get("/", [file](const httplib::Request&, httplib::Response& res) { file("index.html", res); });
  svr.Get(R"(/([A-Za-z0-9_-][A-Za-z0-9_.-]*\.(js|css|html)))",
          [file](const httplib::Request& req, httplib::Response& res) { file(req.matches[1], res); });

  svr.Get("/api/status", [&player](const httplib::Request&, httplib::Response& res) {
    res.set_content(player.status_json(), "application/json");
  });
  // One event per published frame (and state change): the status, whose report is run's line.
  svr.Get("/api/events", [&player](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-cache");
    auto last = std::make_shared<std::uint64_t>(0);
    res.set_chunked_content_provider("text/event-stream", [&player, last](std::size_t, httplib::DataSink& sink) {
      if (g_stopping) return false;
      const std::uint64_t seq = player.wait_newer(*last, 1000);
      std::string msg;
      if (seq > *last) {
        *last = seq;
        msg = "data: " + player.status_json() + "\n\n";
      } else {
        msg = ": idle\n\n";  // lets a closed page be noticed
      }
      return sink.write(msg.data(), msg.size());
    });
  });
  // The shown frame's points: float32 little-endian x, y, z (m), class (player.h), 4 per point.
  svr.Get("/api/points", [&player](const httplib::Request&, httplib::Response& res) {
    const Snapshot s = player.snapshot();
    res.set_header("X-Frame", std::to_string(s.frame));
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::string(reinterpret_cast<const char*>(s.points.data()), s.points.size() * sizeof(float)),
                    "application/octet-stream");
  });
  svr.Get(R"(/api/stage/([0-9a-z-]+)\.png)", [&player](const httplib::Request& req, httplib::Response& res) {
    const Snapshot s = player.snapshot();
    if (s.stages)
      for (const tools::StageImage& img : s.stages->images)
        if (img.name == req.matches[1]) {
          const std::vector<std::uint8_t> png = tools::stage_png(img);
          res.set_header("Cache-Control", "no-store");
          res.set_header("X-Frame", std::to_string(s.frame));
          res.set_content(std::string(png.begin(), png.end()), "image/png");
          return;
        }
    res.status = 404;
    res.set_content("no stage image '" + std::string(req.matches[1]) + "' for this frame", "text/plain");
  });
  svr.Get("/api/config", [&player](const httplib::Request&, httplib::Response& res) {
    res.set_content(tools::config_to_json(player.config()), "application/json");
  });
  svr.Post("/api/config", [&player](const httplib::Request& req, httplib::Response& res) {
    Config c;
    std::string error;
    if (!page_config(req.body, &c, &error)) return refuse(res, error);
    player.apply_config(c);
    reply_json(res, json{{"ok", true}, {"config", json::parse(tools::config_to_json(c))}});
  });
  // Save: {"path": "...", "config": {...}}; the config is validated, written, read back, applied.
  svr.Post("/api/save", [&player](const httplib::Request& req, httplib::Response& res) {
    json body = json::parse(req.body, nullptr, false);
    if (body.is_discarded() || !body.is_object() || !body.contains("path") || !body["path"].is_string() ||
        !body.contains("config"))
      return refuse(res, "save: expected {\"path\": \"site.json\", \"config\": {...}}");
    Config c;
    std::string error, written;
    if (!page_config(body["config"].dump(), &c, &error)) return refuse(res, error);
    if (!save_config(c, body["path"].get<std::string>(), &written, &error)) return refuse(res, "save: " + error);
    player.apply_config(c);
    std::fprintf(stderr, "lxguard view: wrote %s\n", written.c_str());
    reply_json(res, json{{"ok", true}, {"path", written}, {"config", json::parse(tools::config_to_json(c))}});
  });
  svr.Post("/api/control", [&player](const httplib::Request& req, httplib::Response& res) { control(player, req, res); });
}

// Only this machine's own page may talk to the server: save writes files, and a web page from
// elsewhere open in the same browser could otherwise post to 127.0.0.1 (cross-site requests) or
// reach it under another host name (DNS rebinding). So: the Host must be this address, a request
// that carries an Origin must come from it, and commands must be JSON (which a cross-site form
// cannot send without a preflight this server never grants).
void guard_origin(httplib::Server& svr, const int* port) {
  svr.set_pre_routing_handler([port](const httplib::Request& req, httplib::Response& res) {
    const std::string p = std::to_string(*port);
    const std::string host = req.get_header_value("Host");
    const bool host_ok = host == "127.0.0.1:" + p || host == "localhost:" + p;
    const std::string origin = req.get_header_value("Origin");
    const bool origin_ok = origin.empty() || origin == "http://127.0.0.1:" + p || origin == "http://localhost:" + p;
    const bool json_ok = req.method != "POST" || req.get_header_value("Content-Type").starts_with("application/json");
    if (host_ok && origin_ok && json_ok) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content("lxguard view answers its own page on 127.0.0.1:" + p + " only", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
}

}  // namespace

int serve(Player& player, const ServerOptions& options) {
  if (!std::filesystem::exists(options.web_dir + "/index.html")) {
    std::fprintf(stderr, "lxguard view: %s/index.html: missing (the page is built by make; or give --web DIR)\n",
                 options.web_dir.c_str());
    return 2;
  }
  // SIGINT/SIGTERM go to one thread, which stops the server and the player cleanly.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  httplib::Server svr;
  // The event stream holds a worker for as long as the page is open, and browsers keep idle
  // connections alive: enough workers that a page's parallel requests never wait for one.
  svr.new_task_queue = [] { return new httplib::ThreadPool(32); };
  svr.set_keep_alive_timeout(2);
  // SO_REUSEADDR only: the library's default adds SO_REUSEPORT, with which a second view on the
  // same port would bind "successfully" and share the first one's connections.
  svr.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const char*>(&yes), sizeof yes);
  });
  routes(svr, player, options.web_dir);
  int port = options.port;
  guard_origin(svr, &port);
  errno = 0;
  if (port == 0) {
    port = svr.bind_to_any_port("127.0.0.1");
    if (port <= 0) port = -1;
  } else if (!svr.bind_to_port("127.0.0.1", port)) {
    port = -1;
  }
  if (port < 0) {
    std::fprintf(stderr, "lxguard view: 127.0.0.1:%d: cannot listen: %s\n", options.port,
                 errno ? std::strerror(errno) : "port in use or not allowed");
    return 2;
  }
  std::printf("lxguard view: http://127.0.0.1:%d/\n", port);
  std::fflush(stdout);
  std::thread player_thread([&player] { player.run(); });
  std::thread signal_thread([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    g_stopping = true;
    player.stop();
    svr.stop();
  });
  svr.listen_after_bind();
  g_stopping = true;
  player.stop();
  player_thread.join();
  pthread_kill(signal_thread.native_handle(), SIGTERM);  // wakes sigwait if the server stopped by itself
  signal_thread.join();
  return 0;
}

}  // namespace lxg::view
