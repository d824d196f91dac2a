#include "idl/dds.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <new>
#include <utility>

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

dds_guid_t Participant::Guid() const {
  dds_guid_t guid{};
  Check(dds_get_guid(Handle(), &guid), "dds_get_guid");
  return guid;
}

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

namespace {
// The matched set can change between two calls: asking again with a larger buffer until
// it fits keeps the answer to one consistent list.
std::vector<dds_instance_handle_t> MatchedHandles(
    dds_entity_t entity, dds_return_t (*get)(dds_entity_t, dds_instance_handle_t*, size_t),
    const char* call) {
  std::vector<dds_instance_handle_t> handles(8);
  while (true) {
    const dds_return_t n = get(entity, handles.data(), handles.size());
    Check(n, call);
    const bool fits = static_cast<std::size_t>(n) <= handles.size();
    handles.resize(static_cast<std::size_t>(n));
    if (fits) return handles;
  }
}
}  // namespace

bool HasMatchedReaderIn(dds_entity_t writer, const dds_guid_t& participant) {
  for (const dds_instance_handle_t reader :
       MatchedHandles(writer, &dds_get_matched_subscriptions, "dds_get_matched_subscriptions")) {
    // Null: the reader was unmatched since the list was taken.
    dds_builtintopic_endpoint_t* data = dds_get_matched_subscription_data(writer, reader);
    if (data == nullptr) continue;
    const bool same =
        std::memcmp(data->participant_key.v, participant.v, sizeof participant.v) == 0;
    dds_builtintopic_free_endpoint(data);
    if (same) return true;
  }
  return false;
}

std::optional<dds_guid_t> MatchedWriterParticipant(dds_entity_t reader,
                                                   dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* data = dds_get_matched_publication_data(reader, publication);
  if (data == nullptr) return std::nullopt;
  const dds_guid_t participant = data->participant_key;
  dds_builtintopic_free_endpoint(data);
  return participant;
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

}  // namespace swarm::dds
