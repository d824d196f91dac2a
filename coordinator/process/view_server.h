#pragma once
// The view's HTTP server (cpp-httplib) on 127.0.0.1 only: the page at /, and either a live
// run's frames as server-sent events (/events) or a recorded run's frames by index
// (/api/replay/...). docs/processes.md, "The view".
//
// Live, the daemon's thread only updates the model under LiveView's mutex (one lock per
// batch of samples); the server's encoder thread takes a frame from it kEncodeHz times a
// second, encodes it once and hands the same bytes to every open page.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "coordinator/view/run_replay.h"
#include "coordinator/view/view_model.h"

namespace httplib {
class Server;
}

namespace swarm::view {

/// The live model and its lock: what the daemon writes to and the server reads.
class LiveView {
 public:
  explicit LiveView(ViewSetup setup, std::int64_t start_ns);
  /// Runs f(model) under the lock.
  template <typename F>
  void Update(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    f(model_);
  }
  template <typename F>
  auto Read(F&& f) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return f(model_);
  }
  std::int64_t start_ns() const { return start_ns_; }

 private:
  mutable std::mutex mutex_;
  ViewModel model_;
  std::int64_t start_ns_;
};

/// What the encoder has done, for benchmarks and tests.
struct ViewServerStats {
  std::uint64_t frames = 0;       ///< frames encoded
  std::size_t last_bytes = 0;     ///< size of the newest frame event
  std::uint64_t total_bytes = 0;  ///< of every frame event encoded
  int open_streams = 0;           ///< pages connected to /events now
};

class ViewServer {
 public:
  static constexpr int kEncodeHz = 20;
  static constexpr std::size_t kHttpWorkers = 32;  ///< concurrent requests and pages

  /// Live: serves `live` (which must outlive the server). `port` 0: any free port.
  /// Throws std::runtime_error when the port cannot be bound.
  ViewServer(LiveView& live, int port);
  /// Replay: serves a loaded run folder.
  ViewServer(RunReplay replay, int port);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const { return port_; }
  /// http://127.0.0.1:PORT/
  std::string Url() const;
  /// Live: the run has ended. Encodes a last frame, tells every open page (the `end`
  /// event, so it does not retry a server about to go) and waits up to `wait_ms` for them.
  void Finish(int wait_ms = 1000);
  ViewServerStats Stats() const;

 private:
  void Bind(int port);
  void Routes();
  void EncodeLoop();
  void EncodeOnce();
  std::string InitEvent();

  std::unique_ptr<httplib::Server> server_;
  LiveView* live_ = nullptr;
  std::optional<RunReplay> replay_;
  std::string replay_init_;
  int port_ = 0;
  std::thread listener_;
  std::thread encoder_;

  // The newest frame event, shared by every page's stream.
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::shared_ptr<const std::string> frame_event_;
  std::uint64_t frame_seq_ = 0;
  /// The newest frame events (the last is frame_event_): a page that fell behind gets
  /// the ones it missed, since each carries only its own history rows and a change of
  /// slots; one further behind than this starts over from an init.
  static constexpr std::size_t kCatchUpFrames = 64;
  std::deque<std::shared_ptr<const std::string>> recent_events_;
  std::uint64_t encoded_rows_ = 0;  ///< history rows already sent in a frame
  // The epoch and formation of the newest encoded frame (encoder thread only).
  std::optional<std::uint32_t> encoded_epoch_;
  std::string encoded_formation_;
  bool encoding_ = true;   ///< the encoder thread runs (until Finish)
  bool finished_ = false;  ///< the last frame is out: streams end
  bool stopping_ = false;
  int open_streams_ = 0;
  ViewServerStats stats_;
};

}  // namespace swarm::view
