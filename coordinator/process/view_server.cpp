#include "coordinator/process/view_server.h"

#include <httplib.h>
#include <sys/socket.h>
#include <time.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "coordinator/view/view_json.h"
#include "coordinator/view/view_page.h"

namespace swarm::view {
namespace {

// CLOCK_MONOTONIC, the clock the daemon stamps its samples with (shell::MonotonicNs).
std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string Event(const char* name, const std::string& data) {
  std::string e = "event: ";
  e += name;
  e += "\ndata: ";
  e += data;  // encoded JSON has no newline
  e += "\n\n";
  return e;
}

void Reply(httplib::Response& res, int status, const std::string& body, const char* type) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, type);
}

}  // namespace

LiveView::LiveView(ViewSetup setup, std::int64_t start_ns)
    : model_(std::move(setup)), start_ns_(start_ns) {}

ViewServer::ViewServer(LiveView& live, int port)
    : server_(std::make_unique<httplib::Server>()), live_(&live) {
  Routes();
  Bind(port);
  encoder_ = std::thread([this] { EncodeLoop(); });
}

ViewServer::ViewServer(RunReplay replay, int port)
    : server_(std::make_unique<httplib::Server>()), replay_(std::move(replay)) {
  ReplayRange range;
  range.frames = replay_->frames.size();
  if (!replay_->frames.empty()) {
    range.t_first = replay_->frames.front().t;
    range.t_last = replay_->frames.back().t;
  }
  replay_init_ = EncodeInit(replay_->setup, replay_->history, range);
  Routes();
  Bind(port);
}

ViewServer::~ViewServer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  server_->stop();
  if (listener_.joinable()) listener_.join();
  if (encoder_.joinable()) encoder_.join();
}

void ViewServer::Bind(int port) {
  if (port < 0 || port > 65535) {
    throw std::runtime_error("view: port " + std::to_string(port) + ": must be 0..65535");
  }
  // A page that goes away mid-write must not end the process (httplib writes with plain
  // send()); nothing else in the coordinator relies on SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  // httplib's default also sets SO_REUSEPORT, with which a second server would share a
  // port in use (and split its pages) instead of being refused.
  server_->set_socket_options([](int sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // Loopback only: the view is for the machine's own user.
  if (port == 0) {
    port_ = server_->bind_to_any_port("127.0.0.1");
    if (port_ <= 0) throw std::runtime_error("view: cannot bind a port on 127.0.0.1");
  } else {
    if (!server_->bind_to_port("127.0.0.1", port)) {
      throw std::runtime_error("view: cannot bind 127.0.0.1:" + std::to_string(port) + ": " +
                               std::strerror(errno));
    }
    port_ = port;
  }
  listener_ = std::thread([this] { server_->listen_after_bind(); });
}

std::string ViewServer::Url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/"; }

void ViewServer::Routes() {
  // Each open page holds one worker for its event stream: room for 32 (httplib's default
  // pool of about 8 would let a few stale tabs block the page itself).
  server_->new_task_queue = [] { return new httplib::ThreadPool(kHttpWorkers); };
  server_->set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        Reply(res, 500, "internal error\n", "text/plain");
      });
  auto page = [](const httplib::Request&, httplib::Response& res) {
    Reply(res, 200, std::string(ViewPageHtml()), "text/html; charset=utf-8");
  };
  server_->Get("/", page);
  server_->Get("/index.html", page);
  server_->Get("/api/mode", [this](const httplib::Request&, httplib::Response& res) {
    Reply(res, 200, replay_ ? "{\"mode\":\"replay\"}" : "{\"mode\":\"live\"}", "application/json");
  });
  if (replay_) {
    server_->Get("/api/replay/init", [this](const httplib::Request&, httplib::Response& res) {
      Reply(res, 200, replay_init_, "application/json");
    });
    server_->Get("/api/replay/frame", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string text = req.get_param_value("i");
      char* end = nullptr;
      errno = 0;
      const long long i = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || i < 0 ||
          static_cast<unsigned long long>(i) >= replay_->frames.size()) {
        return Reply(res, 400,
                     "i = '" + text + "': must be a frame index 0.." +
                         std::to_string(replay_->frames.size() - 1) + "\n",
                     "text/plain");
      }
      // A replay's pages seek: every frame carries its slots.
      Reply(res, 200, EncodeFrame(replay_->frames[static_cast<std::size_t>(i)], {}, true),
            "application/json");
    });
    return;
  }
  server_->Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    struct Stream {
      bool started = false;
      bool ended = false;
      std::uint64_t seq = 0;
    };
    auto stream = std::make_shared<Stream>();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++open_streams_;
    }
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, stream](std::size_t, httplib::DataSink& sink) {
          if (stream->ended) {
            sink.done();
            return true;
          }
          if (!stream->started) {
            // The frame number before the init: the next frame's rows then start at or
            // before the init's last row (the page drops rows it has).
            {
              std::lock_guard<std::mutex> lock(mutex_);
              stream->seq = frame_seq_;
            }
            stream->started = true;
            const std::string init = InitEvent();
            return sink.write(init.data(), init.size());
          }
          std::unique_lock<std::mutex> lock(mutex_);
          changed_.wait_for(lock, std::chrono::seconds(1),
                            [&] { return stopping_ || finished_ || frame_seq_ > stream->seq; });
          if (stopping_) return false;
          if (frame_seq_ > stream->seq) {
            const std::uint64_t missed = frame_seq_ - stream->seq;
            stream->seq = frame_seq_;
            if (missed == 1) {
              const auto event = frame_event_;
              lock.unlock();
              return sink.write(event->data(), event->size());
            }
            if (missed <= recent_events_.size()) {
              // This page fell behind: every frame it missed, in order.
              std::string events;
              for (std::size_t i = recent_events_.size() - missed; i < recent_events_.size(); ++i) {
                events += *recent_events_[i];
              }
              lock.unlock();
              return sink.write(events.data(), events.size());
            }
            // Further behind than the frames kept: start the page over (as a new one).
            lock.unlock();
            const std::string init = InitEvent();
            return sink.write(init.data(), init.size());
          }
          if (finished_) {
            lock.unlock();
            stream->ended = true;
            static const std::string kEnd = Event("end", "{}");
            return sink.write(kEnd.data(), kEnd.size());
          }
          lock.unlock();
          static const std::string kKeepAlive = ": keep-alive\n\n";
          return sink.write(kKeepAlive.data(), kKeepAlive.size());
        },
        [this](bool) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            --open_streams_;
          }
          changed_.notify_all();
        });
  });
}

std::string ViewServer::InitEvent() {
  const std::int64_t now = NowNs();
  const std::string init = live_->Read([&](const ViewModel& m) {
    const ViewFrame f = m.Frame(now, 0.0);
    return EncodeInit(m.setup(), m.HistorySince(0), std::nullopt, FormationOf{f.epoch, f.slots});
  });
  return Event("init", init);
}

void ViewServer::EncodeOnce() {
  const std::int64_t now = NowNs();
  ViewFrame frame;
  std::vector<HistoryRow> rows;
  std::uint64_t rows_end = 0;
  live_->Read([&](const ViewModel& m) {
    frame = m.Frame(now, static_cast<double>(now - live_->start_ns()) * 1e-9);
    rows = m.HistorySince(encoded_rows_);
    rows_end = m.HistoryEnd();
    return 0;
  });
  // Slots go out when the epoch changes (and in every page's init): 500 slots would
  // otherwise be a third of each frame.
  const bool with_slots =
      !encoded_epoch_ || *encoded_epoch_ != frame.epoch || encoded_formation_ != frame.formation;
  encoded_epoch_ = frame.epoch;
  encoded_formation_ = frame.formation;
  auto event =
      std::make_shared<const std::string>(Event("frame", EncodeFrame(frame, rows, with_slots)));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    encoded_rows_ = rows_end;
    stats_.frames++;
    stats_.last_bytes = event->size();
    stats_.total_bytes += event->size();
    recent_events_.push_back(event);
    if (recent_events_.size() > kCatchUpFrames) recent_events_.pop_front();
    frame_event_ = std::move(event);
    ++frame_seq_;
  }
  changed_.notify_all();
}

void ViewServer::EncodeLoop() {
  const auto period = std::chrono::microseconds(1'000'000 / kEncodeHz);
  auto next = std::chrono::steady_clock::now();
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_ || !encoding_) return;
    }
    EncodeOnce();
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;  // behind (a stalled machine): no burst to catch up
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_until(lock, next, [&] { return stopping_ || !encoding_; });
  }
}

void ViewServer::Finish(int wait_ms) {
  if (!live_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!encoding_) return;
    encoding_ = false;
  }
  changed_.notify_all();
  if (encoder_.joinable()) encoder_.join();
  EncodeOnce();  // the run's last state, sent before the end
  std::unique_lock<std::mutex> lock(mutex_);
  finished_ = true;
  changed_.notify_all();
  changed_.wait_for(lock, std::chrono::milliseconds(wait_ms),
                    [&] { return open_streams_ == 0 || stopping_; });
}

ViewServerStats ViewServer::Stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ViewServerStats stats = stats_;
  stats.open_streams = open_streams_;
  return stats;
}

}  // namespace swarm::view
