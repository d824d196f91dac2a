#pragma once
// SIGINT/SIGTERM as a stop request a DDS loop can wait on: every process's way to end
// cleanly (delete its participant, write what it must) when it is told to.

#include <memory>

#include "idl/dds.h"

namespace swarm::dds {

/// Turns SIGINT/SIGTERM into a stop request a DDS loop can wait on, safely: the signal
/// handler only sets an atomic flag and write()s one byte to a pipe (both
/// async-signal-safe); a helper thread reads the pipe and triggers the registered guard
/// conditions. One instance per process (std::logic_error otherwise). Usage:
///
///   swarm::dds::SignalWatcher signals;
///   swarm::dds::Participant participant(domain);
///   swarm::dds::GuardCondition stop(participant);
///   signals.WakeOnSignal(stop);
///   waitset.Attach(stop);
///   while (!signals.StopRequested()) { waitset.Wait(DDS_MSECS(100)); ... }
///
/// Without a guard, waiting with a short timeout and polling StopRequested() also works.
class SignalWatcher {
 public:
  SignalWatcher();
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

  bool StopRequested() const noexcept;
  /// The signal received (0 if none yet).
  int Signal() const noexcept;
  /// Triggers `guard` when a signal arrives (at once if one already has). Only the handle
  /// is kept, so the guard may be destroyed first: triggering a deleted handle is ignored.
  void WakeOnSignal(const GuardCondition& guard);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarm::dds
