#include "idl/dds.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <mutex>
#include <new>
#include <thread>
#include <utility>

#ifndef SWARM_CYCLONEDDS_XML
#error "SWARM_CYCLONEDDS_XML must be defined (see idl/CMakeLists.txt)"
#endif

namespace swarm::dds {

// ---------------------------------------------------------------------------------------
// Errors

std::string_view RetcodeName(dds_return_t rc) noexcept {
  switch (rc < 0 ? rc : -rc) {
    case DDS_RETCODE_OK:
      return "DDS_RETCODE_OK";
    case DDS_RETCODE_ERROR:
      return "DDS_RETCODE_ERROR";
    case DDS_RETCODE_UNSUPPORTED:
      return "DDS_RETCODE_UNSUPPORTED";
    case DDS_RETCODE_BAD_PARAMETER:
      return "DDS_RETCODE_BAD_PARAMETER";
    case DDS_RETCODE_PRECONDITION_NOT_MET:
      return "DDS_RETCODE_PRECONDITION_NOT_MET";
    case DDS_RETCODE_OUT_OF_RESOURCES:
      return "DDS_RETCODE_OUT_OF_RESOURCES";
    case DDS_RETCODE_NOT_ENABLED:
      return "DDS_RETCODE_NOT_ENABLED";
    case DDS_RETCODE_IMMUTABLE_POLICY:
      return "DDS_RETCODE_IMMUTABLE_POLICY";
    case DDS_RETCODE_INCONSISTENT_POLICY:
      return "DDS_RETCODE_INCONSISTENT_POLICY";
    case DDS_RETCODE_ALREADY_DELETED:
      return "DDS_RETCODE_ALREADY_DELETED";
    case DDS_RETCODE_TIMEOUT:
      return "DDS_RETCODE_TIMEOUT";
    case DDS_RETCODE_NO_DATA:
      return "DDS_RETCODE_NO_DATA";
    case DDS_RETCODE_ILLEGAL_OPERATION:
      return "DDS_RETCODE_ILLEGAL_OPERATION";
    case DDS_RETCODE_NOT_ALLOWED_BY_SECURITY:
      return "DDS_RETCODE_NOT_ALLOWED_BY_SECURITY";
    case DDS_RETCODE_IN_PROGRESS:
      return "DDS_RETCODE_IN_PROGRESS";
    case DDS_RETCODE_TRY_AGAIN:
      return "DDS_RETCODE_TRY_AGAIN";
    case DDS_RETCODE_INTERRUPTED:
      return "DDS_RETCODE_INTERRUPTED";
    case DDS_RETCODE_NOT_ALLOWED:
      return "DDS_RETCODE_NOT_ALLOWED";
    case DDS_RETCODE_HOST_NOT_FOUND:
      return "DDS_RETCODE_HOST_NOT_FOUND";
    case DDS_RETCODE_NO_NETWORK:
      return "DDS_RETCODE_NO_NETWORK";
    case DDS_RETCODE_NO_CONNECTION:
      return "DDS_RETCODE_NO_CONNECTION";
    case DDS_RETCODE_NOT_ENOUGH_SPACE:
      return "DDS_RETCODE_NOT_ENOUGH_SPACE";
    case DDS_RETCODE_OUT_OF_RANGE:
      return "DDS_RETCODE_OUT_OF_RANGE";
    case DDS_RETCODE_NOT_FOUND:
      return "DDS_RETCODE_NOT_FOUND";
    default:
      return "unknown return code";
  }
}

namespace {
std::string DdsErrorMessage(std::string_view call, dds_return_t rc) {
  std::string message(call);
  message += ": ";
  message += dds_strretcode(-rc);
  message += " (";
  message += RetcodeName(rc);
  message += ")";
  return message;
}
}  // namespace

DdsError::DdsError(std::string_view call, dds_return_t rc)
    : std::runtime_error(DdsErrorMessage(call, rc)), rc_(rc) {}

// ---------------------------------------------------------------------------------------
// Environment

uint32_t ParseDomainId(std::string_view text, std::string_view what) {
  uint32_t value = 0;
  const char* const first = text.data();
  const char* const last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, value);
  if (text.empty() || ec != std::errc() || end != last || value > kMaxDomainId) {
    throw std::invalid_argument(std::string(what) + " = '" + std::string(text) +
                                "': must be an integer in [0, " + std::to_string(kMaxDomainId) +
                                "]");
  }
  return value;
}

uint32_t DomainIdFromEnvironment(uint32_t fallback) {
  const char* const text = std::getenv("SWARM_DOMAIN");
  if (text == nullptr || *text == '\0') {
    if (fallback > kMaxDomainId) {
      throw std::invalid_argument("fallback domain id = " + std::to_string(fallback) +
                                  ": must be an integer in [0, " + std::to_string(kMaxDomainId) +
                                  "]");
    }
    return fallback;
  }
  return ParseDomainId(text, "SWARM_DOMAIN");
}

const char* DefaultCycloneConfigPath() noexcept { return SWARM_CYCLONEDDS_XML; }

void UseDefaultCycloneConfigIfUnset() {
  const char* const uri = std::getenv("CYCLONEDDS_URI");
  if (uri != nullptr && *uri != '\0') return;
  struct stat info {};
  if (::stat(DefaultCycloneConfigPath(), &info) != 0 || !S_ISREG(info.st_mode)) {
    throw std::runtime_error(std::string("CYCLONEDDS_URI is unset and the default config '") +
                             DefaultCycloneConfigPath() +
                             "' does not exist: set CYCLONEDDS_URI=file://<path to "
                             "cyclonedds.xml>");
  }
  const std::string value = std::string("file://") + DefaultCycloneConfigPath();
  if (::setenv("CYCLONEDDS_URI", value.c_str(), 1) != 0) {
    throw std::runtime_error("setenv(CYCLONEDDS_URI) failed");
  }
}

uint32_t ConfigureFromEnvironment(uint32_t fallback) {
  UseDefaultCycloneConfigIfUnset();
  return DomainIdFromEnvironment(fallback);
}

namespace detail {
void CheckBoundedString(std::string_view value, std::size_t max_length, std::string_view field) {
  if (value.find('\0') != std::string_view::npos) {
    throw std::invalid_argument(std::string(field) + " contains a NUL character");
  }
  if (value.size() > max_length) {
    throw std::length_error(std::string(field) + " = '" + std::string(value) + "' (" +
                            std::to_string(value.size()) + " characters): must be at most " +
                            std::to_string(max_length) + " characters");
  }
}
}  // namespace detail

// ---------------------------------------------------------------------------------------
// Entities

Entity::Entity(dds_entity_t handle, std::string_view call) : handle_(Check(handle, call)) {}

Entity::Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    Delete();
    handle_ = std::exchange(other.handle_, 0);
  }
  return *this;
}

Entity::~Entity() { Delete(); }

void Entity::Delete() noexcept {
  if (handle_ <= 0) return;
  const dds_return_t rc = dds_delete(handle_);
  handle_ = 0;
  // A parent deleted first (participant before its readers) already deleted this one.
  if (rc < 0 && rc != DDS_RETCODE_BAD_PARAMETER && rc != DDS_RETCODE_ALREADY_DELETED) {
    // Destructors cannot throw; say so rather than lose it.
    std::fprintf(stderr, "swarm::dds: %s\n", DdsErrorMessage("dds_delete", rc).c_str());
  }
}

namespace {
void CheckDomainId(uint32_t domain_id) {
  if (domain_id > kMaxDomainId) {
    throw std::invalid_argument("domain id = " + std::to_string(domain_id) +
                                ": must be an integer in [0, " + std::to_string(kMaxDomainId) +
                                "]");
  }
}

dds_entity_t CreateParticipant(uint32_t domain_id, const std::string& identity) {
  CheckDomainId(domain_id);
  if (identity.empty()) return dds_create_participant(domain_id, nullptr, nullptr);
  std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> qos(dds_create_qos(), &dds_delete_qos);
  if (!qos) throw std::bad_alloc();
  // User data travels with discovery: other processes (and tests) can tell who is who.
  dds_qset_userdata(qos.get(), identity.data(), identity.size());
  return dds_create_participant(domain_id, qos.get(), nullptr);
}

dds_entity_t CreateDomain(uint32_t domain_id, const std::string& config) {
  CheckDomainId(domain_id);
  return dds_create_domain(domain_id, config.c_str());
}
}  // namespace

Domain::Domain(uint32_t domain_id, const std::string& config)
    : Entity(CreateDomain(domain_id, config), "dds_create_domain"), domain_id_(domain_id) {}

DataAvailableListener::DataAvailableListener(dds_entity_t reader, std::function<void()> fn)
    : reader_(reader), fn_(std::move(fn)) {
  listener_ = dds_create_listener(this);
  if (listener_ == nullptr) throw std::bad_alloc();
  dds_lset_data_available(listener_, &DataAvailableListener::OnDataAvailable);
  const dds_return_t rc = dds_set_listener(reader_, listener_);
  if (rc < 0) {
    dds_delete_listener(listener_);
    throw DdsError("dds_set_listener", rc);
  }
}

DataAvailableListener::~DataAvailableListener() {
  // Blocks until a callback in progress has returned; the reader may already be gone.
  (void)dds_set_listener(reader_, nullptr);
  dds_delete_listener(listener_);
}

void DataAvailableListener::OnDataAvailable(dds_entity_t /*reader*/, void* arg) {
  auto* self = static_cast<DataAvailableListener*>(arg);
  try {
    self->fn_();
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(self->failure_mutex_);
    if (!self->failed_.exchange(true)) self->failure_ = e.what();
  } catch (...) {
    std::lock_guard<std::mutex> lock(self->failure_mutex_);
    if (!self->failed_.exchange(true)) self->failure_ = "unknown exception";
  }
}

std::string DataAvailableListener::FailureMessage() const {
  std::lock_guard<std::mutex> lock(failure_mutex_);
  return failure_;
}

ParticipantCounter::ParticipantCounter(const Participant& participant)
    : Entity(dds_create_reader(participant.Handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr,
                               nullptr),
             "dds_create_reader(DCPSParticipant)") {
  Check(dds_get_guid(participant.Handle(), &own_), "dds_get_guid");
}

uint32_t ParticipantCounter::RemoteAlive() {
  // read, not take: the cache keeps one sample per participant; count the alive instances.
  // The buffers start small (a star agent sees 2) and double while a read fills them.
  if (loans_.empty()) loans_.resize(8);
  dds_return_t n = 0;
  while (true) {
    const auto batch = static_cast<uint32_t>(loans_.size());
    std::fill(loans_.begin(), loans_.end(), nullptr);
    infos_.resize(batch);
    n = Check(dds_read_mask(Handle(), loans_.data(), infos_.data(), batch, batch,
                            DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE),
              "dds_read_mask(DCPSParticipant)");
    if (static_cast<uint32_t>(n) < batch || batch >= (1u << 16)) break;
    if (n > 0) Check(dds_return_loan(Handle(), loans_.data(), n), "dds_return_loan");
    loans_.resize(2 * loans_.size());
  }
  uint32_t alive = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos_[static_cast<std::size_t>(i)].valid_data) continue;
    const auto* p =
        static_cast<const dds_builtintopic_participant_t*>(loans_[static_cast<std::size_t>(i)]);
    if (std::memcmp(p->key.v, own_.v, sizeof own_.v) != 0) ++alive;
  }
  if (n > 0) Check(dds_return_loan(Handle(), loans_.data(), n), "dds_return_loan");
  return alive;
}

Participant::Participant(uint32_t domain_id, const std::string& identity)
    : Entity(CreateParticipant(domain_id, identity), "dds_create_participant"),
      domain_id_(domain_id) {}

// ---------------------------------------------------------------------------------------
// QoS

void Qos::Deleter::operator()(dds_qos_t* qos) const noexcept { dds_delete_qos(qos); }

namespace {
dds_qos_t* CheckedQosAlloc(dds_qos_t* qos) {
  if (qos == nullptr) throw std::bad_alloc();
  return qos;
}
}  // namespace

Qos::Qos() : qos_(CheckedQosAlloc(dds_create_qos())) {}

Qos::Qos(const Qos& other) : Qos() {
  if (other.qos_) Check(dds_copy_qos(qos_.get(), other.qos_.get()), "dds_copy_qos");
}

Qos& Qos::operator=(const Qos& other) {
  if (this != &other) {
    Qos copy(other);
    qos_ = std::move(copy.qos_);
  }
  return *this;
}

Qos& Qos::Reliable(dds_duration_t max_blocking_time) {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_RELIABLE, max_blocking_time);
  return *this;
}

Qos& Qos::BestEffort() {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}

Qos& Qos::KeepLast(int32_t depth) {
  if (depth < 1) {
    throw std::invalid_argument("history depth = " + std::to_string(depth) + ": must be >= 1");
  }
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}

Qos& Qos::KeepAll() {
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}

Qos& Qos::Volatile() {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_VOLATILE);
  return *this;
}

Qos& Qos::TransientLocal() {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}

Qos& Qos::LivelinessAutomatic(dds_duration_t lease) {
  if (lease <= 0) {
    throw std::invalid_argument("liveliness lease = " + std::to_string(lease) + " ns: must be > 0");
  }
  dds_qset_liveliness(qos_.get(), DDS_LIVELINESS_AUTOMATIC, lease);
  return *this;
}

Qos& Qos::LivelinessManualByTopic(dds_duration_t lease) {
  if (lease <= 0) {
    throw std::invalid_argument("liveliness lease = " + std::to_string(lease) + " ns: must be > 0");
  }
  dds_qset_liveliness(qos_.get(), DDS_LIVELINESS_MANUAL_BY_TOPIC, lease);
  return *this;
}

Qos& Qos::AutodisposeUnregistered(bool autodispose) {
  dds_qset_writer_data_lifecycle(qos_.get(), autodispose);
  return *this;
}

RunClock RunClockFromWire(uint8_t value) {
  switch (value) {
    case swarm_RUN_CLOCK_LOCKSTEP:
      return RunClock::kLockstep;
    case swarm_RUN_CLOCK_REALTIME:
      return RunClock::kRealtime;
    default:
      throw std::invalid_argument("LeaderState.run_clock = " + std::to_string(value) +
                                  ": must be 0 (lockstep) or 1 (realtime)");
  }
}

namespace {
// What the profiles share: a liveliness lease so a killed process is noticed within it,
// and no autodispose so readers see "no writers" rather than "disposed".
Qos BaseQos() {
  Qos qos;
  qos.LivelinessAutomatic(kLivelinessLease).AutodisposeUnregistered(false);
  return qos;
}
}  // namespace

Qos StreamQos(Delivery delivery) {
  Qos qos = BaseQos();
  qos.Volatile();
  if (delivery == Delivery::kReliable) {
    qos.Reliable().KeepLast(kReliableStreamDepth);
  } else {
    qos.BestEffort().KeepLast(1);
  }
  return qos;
}

Qos LockstepStreamQos() {
  Qos qos = BaseQos();
  qos.Reliable(kLockstepMaxBlocking).Volatile().KeepAll();
  return qos;
}

Qos LeaderStateQos(RunClock clock) {
  return clock == RunClock::kLockstep ? LockstepStreamQos() : StreamQos(Delivery::kBestEffort);
}

Qos TargetStateQos(RunClock clock) { return LeaderStateQos(clock); }

Qos SlotQos() {
  Qos qos = BaseQos();
  qos.Reliable().TransientLocal().KeepLast(1);
  return qos;
}

Qos AgentStateQos(RunClock clock) {
  if (clock == RunClock::kRealtime) {
    // Best effort, the freshest sample: see dds.h for what was measured.
    Qos qos = BaseQos();
    qos.BestEffort().Volatile().KeepLast(1).LivelinessManualByTopic(kLivelinessLease);
    return qos;
  }
  Qos qos = LockstepStreamQos();
  qos.LivelinessManualByTopic(kLivelinessLease);
  return qos;
}

Qos AgentStateQos() {
  Qos qos = BaseQos();
  // Manual-by-topic, not automatic: see dds.h (automatic costs O(N^2) at N agents).
  qos.Reliable()
      .Volatile()
      .KeepLast(kReliableStreamDepth)
      .LivelinessManualByTopic(kLivelinessLease);
  return qos;
}

Qos CommandQos() {
  Qos qos = BaseQos();
  qos.Reliable().Volatile().KeepLast(kCommandDepth);
  return qos;
}

// ---------------------------------------------------------------------------------------
// Writers and readers

namespace detail {

// Readers and writers are created directly on the topic's participant (implicit
// subscriber/publisher).
dds_entity_t CreateWriter(dds_entity_t topic, const Qos& qos) {
  const dds_entity_t participant = Check(dds_get_participant(topic), "dds_get_participant");
  return dds_create_writer(participant, topic, qos.Get(), nullptr);
}

dds_entity_t CreateReader(dds_entity_t topic, const Qos& qos) {
  const dds_entity_t participant = Check(dds_get_participant(topic), "dds_get_participant");
  return dds_create_reader(participant, topic, qos.Get(), nullptr);
}

dds_entity_t CreateDataCondition(dds_entity_t reader) {
  return Check(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition");
}

uint32_t PublicationMatchedCount(dds_entity_t writer) {
  dds_publication_matched_status_t status{};
  Check(dds_get_publication_matched_status(writer, &status), "dds_get_publication_matched_status");
  return status.current_count;
}

bool WaitForAcks(dds_entity_t writer, dds_duration_t timeout) {
  const dds_return_t rc = dds_wait_for_acks(writer, timeout);
  if (rc == DDS_RETCODE_TIMEOUT) return false;
  Check(rc, "dds_wait_for_acks");
  return true;
}

uint32_t SubscriptionMatchedCount(dds_entity_t reader) {
  dds_subscription_matched_status_t status{};
  Check(dds_get_subscription_matched_status(reader, &status),
        "dds_get_subscription_matched_status");
  return status.current_count;
}

bool WaitForCount(uint32_t (*count_fn)(dds_entity_t), dds_entity_t entity, uint32_t count,
                  dds_duration_t timeout) {
  // Polling keeps the entity's status mask untouched (a waitset on the matched status
  // would need it, and another user may rely on it).
  const dds_time_t deadline = dds_time() + timeout;
  while (true) {
    if (count_fn(entity) >= count) return true;
    if (dds_time() >= deadline) return false;
    dds_sleepfor(DDS_MSECS(5));
  }
}

void ThrowFilteredWriter(const std::string& topic_name) {
  throw std::logic_error("Writer on filtered topic '" + topic_name +
                         "': Cyclone would silently drop its non-matching writes; create an "
                         "unfiltered Topic for writing");
}

void ThrowZeroMax() { throw std::invalid_argument("Reader::Take max = 0: must be >= 1"); }

void ReturnLoan(dds_entity_t reader, void** samples, int32_t n, bool checked) {
  const dds_return_t rc = dds_return_loan(reader, samples, n);
  if (checked) Check(rc, "dds_return_loan");
}

}  // namespace detail

// ---------------------------------------------------------------------------------------
// Conditions and waiting

GuardCondition::GuardCondition(const Participant& participant)
    : Entity(dds_create_guardcondition(participant.Handle()), "dds_create_guardcondition") {}

void GuardCondition::Trigger() {
  Check(dds_set_guardcondition(Handle(), true), "dds_set_guardcondition");
}

void GuardCondition::Reset() {
  Check(dds_set_guardcondition(Handle(), false), "dds_set_guardcondition");
}

bool GuardCondition::Triggered() const {
  bool triggered = false;
  Check(dds_read_guardcondition(Handle(), &triggered), "dds_read_guardcondition");
  return triggered;
}

WaitSet::WaitSet(const Participant& participant)
    : Entity(dds_create_waitset(participant.Handle()), "dds_create_waitset") {}

void WaitSet::AttachHandle(dds_entity_t entity, dds_attach_t tag) {
  Check(dds_waitset_attach(Handle(), entity, tag), "dds_waitset_attach");
  ++attached_;
}

void WaitSet::DetachHandle(dds_entity_t entity) {
  Check(dds_waitset_detach(Handle(), entity), "dds_waitset_detach");
  if (attached_ > 0) --attached_;
}

int32_t WaitSet::Wait(dds_duration_t timeout) {
  return Check(dds_waitset_wait(Handle(), nullptr, 0, timeout), "dds_waitset_wait");
}

int32_t WaitSet::Wait(dds_duration_t timeout, std::vector<dds_attach_t>& triggered) {
  triggered.assign(attached_ == 0 ? 1 : attached_, 0);
  const int32_t n = Check(dds_waitset_wait(Handle(), triggered.data(), triggered.size(), timeout),
                          "dds_waitset_wait");
  triggered.resize(std::min(triggered.size(), static_cast<std::size_t>(n)));
  return n;
}

// ---------------------------------------------------------------------------------------
// SignalWatcher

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
