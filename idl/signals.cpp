#include "idl/signals.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <iterator>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace swarm::dds {

namespace {
// Shared with the signal handler, hence globals; lock-free atomics are async-signal-safe.
std::atomic<int> g_signal_pipe_write{-1};
std::atomic<int> g_signal_received{0};
std::atomic<bool> g_watcher_exists{false};
constexpr char kSignalByte = 's';
constexpr char kQuitByte = 'q';

static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

void SwarmSignalHandler(int signo) {
  const int saved_errno = errno;
  g_signal_received.store(signo);
  const int fd = g_signal_pipe_write.load();
  if (fd >= 0) {
    // Non-blocking: if the pipe is full the watcher has a wake-up pending anyway.
    const ssize_t ignored = ::write(fd, &kSignalByte, 1);
    static_cast<void>(ignored);
  }
  errno = saved_errno;
}

constexpr int kWatchedSignals[] = {SIGINT, SIGTERM};
}  // namespace

struct SignalWatcher::Impl {
  int pipe_read = -1;
  int pipe_write = -1;
  struct sigaction previous[std::size(kWatchedSignals)] = {};
  std::mutex mutex;
  std::vector<dds_entity_t> guards;  // guarded by mutex
  std::thread thread;

  void TriggerGuards() {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const dds_entity_t guard : guards) {
      // A guard deleted meanwhile returns an error; nothing to wake then.
      static_cast<void>(dds_set_guardcondition(guard, true));
    }
  }

  void Run() {
    while (true) {
      char byte = 0;
      const ssize_t n = ::read(pipe_read, &byte, 1);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0 || byte == kQuitByte) return;
      TriggerGuards();
    }
  }
};

SignalWatcher::SignalWatcher() : impl_(std::make_unique<Impl>()) {
  if (g_watcher_exists.exchange(true)) {
    throw std::logic_error("SignalWatcher: only one instance per process");
  }
  int fds[2] = {-1, -1};
  if (::pipe(fds) != 0) {
    g_watcher_exists.store(false);
    throw std::runtime_error("SignalWatcher: pipe() failed");
  }
  impl_->pipe_read = fds[0];
  impl_->pipe_write = fds[1];
  ::fcntl(fds[0], F_SETFD, FD_CLOEXEC);
  ::fcntl(fds[1], F_SETFD, FD_CLOEXEC);
  ::fcntl(fds[1], F_SETFL, ::fcntl(fds[1], F_GETFL) | O_NONBLOCK);
  g_signal_received.store(0);
  g_signal_pipe_write.store(fds[1]);
  impl_->thread = std::thread([impl = impl_.get()] { impl->Run(); });

  struct sigaction action {};
  action.sa_handler = &SwarmSignalHandler;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (std::size_t i = 0; i < std::size(kWatchedSignals); ++i) {
    if (::sigaction(kWatchedSignals[i], &action, &impl_->previous[i]) != 0) {
      // Undo what was installed; the destructor does not run for a throwing constructor.
      for (std::size_t j = 0; j < i; ++j)
        ::sigaction(kWatchedSignals[j], &impl_->previous[j], nullptr);
      g_signal_pipe_write.store(-1);
      const ssize_t ignored = ::write(fds[1], &kQuitByte, 1);
      static_cast<void>(ignored);
      impl_->thread.join();
      ::close(fds[0]);
      ::close(fds[1]);
      g_watcher_exists.store(false);
      throw std::runtime_error("SignalWatcher: sigaction() failed");
    }
  }
}

SignalWatcher::~SignalWatcher() {
  for (std::size_t i = 0; i < std::size(kWatchedSignals); ++i) {
    ::sigaction(kWatchedSignals[i], &impl_->previous[i], nullptr);
  }
  g_signal_pipe_write.store(-1);
  // Blocking write of the quit byte: the watcher drains the pipe, so this cannot stall.
  const int flags = ::fcntl(impl_->pipe_write, F_GETFL);
  ::fcntl(impl_->pipe_write, F_SETFL, flags & ~O_NONBLOCK);
  const ssize_t ignored = ::write(impl_->pipe_write, &kQuitByte, 1);
  static_cast<void>(ignored);
  impl_->thread.join();
  ::close(impl_->pipe_read);
  ::close(impl_->pipe_write);
  g_watcher_exists.store(false);
}

bool SignalWatcher::StopRequested() const noexcept { return g_signal_received.load() != 0; }

int SignalWatcher::Signal() const noexcept { return g_signal_received.load(); }

void SignalWatcher::WakeOnSignal(const GuardCondition& guard) {
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->guards.push_back(guard.Handle());
  }
  if (StopRequested()) impl_->TriggerGuards();
}

}  // namespace swarm::dds
