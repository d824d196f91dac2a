// A thin C++ RAII layer over the Eclipse Cyclone DDS 0.10 C API, generic over the topic
// type: it knows nothing of swarmform's topics (idl/topics.h gives their traits, idl/qos.h
// their QoS) and includes no generated header. Process shells use it; the control
// libraries never see it.
//
// Ownership: every entity class owns its dds_entity_t and deletes it on destruction.
// Deleting a participant deletes all its children, so a child destroyed after its
// participant finds its handle already gone; that is not an error. Declare the
// Participant first (destroyed last), then topics, then readers/writers/conditions.
//
// Threading: entities may be used from several threads as far as Cyclone allows, except
// Reader::Take/TakeEach, which reuse per-reader buffers: call them from one thread.
//
// Errors: every C return is checked where it is made; a failure throws DdsError naming
// the call and the return code. Caller mistakes (bad domain id, string too long, writer
// on a filtered topic) throw std::invalid_argument / std::length_error /
// std::logic_error.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace swarm::dds {

// ---------------------------------------------------------------------------------------
// Errors

/// A failed Cyclone C call: "dds_create_reader: Bad Parameter (DDS_RETCODE_BAD_PARAMETER)".
class DdsError : public std::runtime_error {
 public:
  DdsError(std::string_view call, dds_return_t rc);
  /// The (negative) Cyclone return code.
  dds_return_t Code() const noexcept { return rc_; }

 private:
  dds_return_t rc_;
};

/// The macro name of a return code, e.g. "DDS_RETCODE_BAD_PARAMETER" (sign ignored).
std::string_view RetcodeName(dds_return_t rc) noexcept;

/// Returns rc if it is >= 0 (success, a count or an entity handle), else throws DdsError.
inline dds_return_t Check(dds_return_t rc, std::string_view call) {
  if (rc < 0) throw DdsError(call, rc);
  return rc;
}

// ---------------------------------------------------------------------------------------
// Domain ids

/// Highest usable domain id: DDSI maps domain d to UDP port 7400 + 250 d + ..., which must
/// stay below 65536.
inline constexpr uint32_t kMaxDomainId = 232;

// ---------------------------------------------------------------------------------------
// Bounded strings (IDL string<N> is char[N + 1] in C)

/// Copies `value` into a bounded IDL string field. Throws std::length_error if it is
/// longer than N - 1 characters, std::invalid_argument if it contains a NUL: never
/// truncates. `field` names the field in the message, e.g. "FormationSlot.formation".
template <std::size_t N>
void CopyBounded(char (&dst)[N], std::string_view value, std::string_view field);

/// The contents of a bounded IDL string field (stops at the NUL or at N).
template <std::size_t N>
std::string_view BoundedView(const char (&src)[N]) noexcept;

// ---------------------------------------------------------------------------------------
// Entities

/// Owns one dds_entity_t; move-only; dds_delete on destruction.
class Entity {
 public:
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept;
  Entity& operator=(Entity&& other) noexcept;

  /// The C handle, for calls this layer does not wrap. 0 after a move.
  dds_entity_t Handle() const noexcept { return handle_; }

 protected:
  /// Takes ownership of `handle`, which must come straight from a dds_create_* call:
  /// throws DdsError(call, handle) if it is an error code.
  Entity(dds_entity_t handle, std::string_view call);
  ~Entity();

 private:
  void Delete() noexcept;
  dds_entity_t handle_ = 0;
};

/// A domain created with an explicit configuration (dds_create_domain), so a process can
/// pick its own discovery set-up (idl/discovery.h) instead of the one CYCLONEDDS_URI
/// names. Create it before any Participant of `domain_id` (they then join it) and declare
/// it before them: deleting the domain deletes its participants.
class Domain : public Entity {
 public:
  /// `config`: what CYCLONEDDS_URI could hold (XML fragments and file:// URIs, comma
  /// separated; later ones override earlier ones). Throws DdsError if Cyclone refuses it
  /// (e.g. a fixed participant index whose port is taken: DDS_RETCODE_ERROR).
  Domain(uint32_t domain_id, const std::string& config);
  uint32_t Id() const noexcept { return domain_id_; }

 private:
  uint32_t domain_id_;
};

class Participant : public Entity {
 public:
  /// dds_create_participant on `domain_id` (checked against kMaxDomainId). A non-empty
  /// `identity` ("swarm-agent 3") is set as the participant's user data, which discovery
  /// carries to every other participant (DCPSParticipant built-in topic).
  explicit Participant(uint32_t domain_id, const std::string& identity = "");
  uint32_t DomainId() const noexcept { return domain_id_; }
  /// The participant's GUID, as discovery names it to the others (participant_key).
  dds_guid_t Guid() const;

 private:
  uint32_t domain_id_;
};

// ---------------------------------------------------------------------------------------
// QoS

/// A dds_qos_t builder; copyable. Policies not set keep Cyclone's defaults.
class Qos {
 public:
  Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&&) noexcept = default;
  Qos& operator=(Qos&&) noexcept = default;
  ~Qos() = default;

  Qos& Reliable(dds_duration_t max_blocking_time = DDS_MSECS(100));
  Qos& BestEffort();
  /// depth must be >= 1 (std::invalid_argument).
  Qos& KeepLast(int32_t depth);
  Qos& KeepAll();
  Qos& Volatile();
  Qos& TransientLocal();
  /// Automatic liveliness with `lease`; a reader's lease must be >= its writers'.
  /// Cyclone asserts it with participant-level messages sent to every participant.
  Qos& LivelinessAutomatic(dds_duration_t lease);
  /// Manual-by-topic liveliness with `lease`: each write (or Writer::AssertLiveliness)
  /// asserts it, to the writer's matched readers only.
  Qos& LivelinessManualByTopic(dds_duration_t lease);
  /// Writers only: autodispose = false makes a writer's exit show as NOT_ALIVE_NO_WRITERS
  /// rather than DISPOSED.
  Qos& AutodisposeUnregistered(bool autodispose);

  const dds_qos_t* Get() const noexcept { return qos_.get(); }

 private:
  struct Deleter {
    void operator()(dds_qos_t* qos) const noexcept;
  };
  std::unique_ptr<dds_qos_t, Deleter> qos_;
};

// ---------------------------------------------------------------------------------------
// Topics

/// Per-type facts a topic type T must provide (specialise for each type; idl/topics.h does
/// for swarm.idl's):
///   static constexpr const char* kName;      the default topic name
///   static constexpr bool kKeyed;            the type has @key members (Dispose)
///   static constexpr bool kHasHeapMembers;   the C struct holds pointers (unbounded strings
///                                            or sequences): samples cannot be copied out
///                                            of a reader's loan (Take refuses them)
///   static const dds_topic_descriptor_t& Descriptor() noexcept;   the idlc descriptor
/// and, for KeyFilter, the key member:
///   static constexpr uint32_t T::*kFilterKey;
template <class T>
struct TopicTraits;

/// Keep only samples whose TopicTraits<T>::kFilterKey member equals `key`.
struct KeyFilter {
  uint32_t key;
};

/// A topic entity for type T, created with the generated descriptor
/// TopicTraits<T>::Descriptor(). Several Topic objects of one name may coexist in a
/// participant.
template <class T>
class Topic : public Entity {
 public:
  explicit Topic(const Participant& participant, const std::string& name = TopicTraits<T>::kName)
      : Entity(dds_create_topic(participant.Handle(), &TopicTraits<T>::Descriptor(), name.c_str(),
                                nullptr, nullptr),
               "dds_create_topic"),
        name_(name) {}

  /// A topic entity whose readers keep only samples with key `filter.key` (filtered
  /// locally, before the reader's history, so other keys' samples never take its history
  /// slots). Do not write through it: Cyclone silently drops a filtered topic's
  /// non-matching writes, so Writer refuses a filtered topic; use a second, unfiltered
  /// Topic for writing.
  Topic(const Participant& participant, KeyFilter filter,
        const std::string& name = TopicTraits<T>::kName)
      : Topic(participant, name) {
    static_assert(TopicTraits<T>::kKeyed, "KeyFilter needs a keyed type");
    // The argument lives on the heap so moving the Topic does not move it; readers share it
    // because Cyclone keeps using it for as long as they exist.
    filter_arg_ = std::make_shared<uint32_t>(filter.key);
    Check(dds_set_topic_filter_and_arg(Handle(), &AcceptKey, filter_arg_.get()),
          "dds_set_topic_filter_and_arg");
  }

  const std::string& Name() const noexcept { return name_; }
  bool Filtered() const noexcept { return filter_arg_ != nullptr; }
  /// The filter's argument (null if unfiltered); shared with readers to outlive them.
  std::shared_ptr<const uint32_t> FilterArg() const noexcept { return filter_arg_; }

 private:
  static bool AcceptKey(const void* sample, void* arg) {
    return static_cast<const T*>(sample)->*TopicTraits<T>::kFilterKey ==
           *static_cast<const uint32_t*>(arg);
  }

  std::string name_;
  std::shared_ptr<uint32_t> filter_arg_;
};

// ---------------------------------------------------------------------------------------
// Writers and readers

namespace detail {
dds_entity_t CreateWriter(dds_entity_t topic, const Qos& qos);
dds_entity_t CreateReader(dds_entity_t topic, const Qos& qos);
dds_entity_t CreateDataCondition(dds_entity_t reader);
uint32_t PublicationMatchedCount(dds_entity_t writer);
bool WaitForAcks(dds_entity_t writer, dds_duration_t timeout);
uint32_t SubscriptionMatchedCount(dds_entity_t reader);
bool HasMatchedReaderIn(dds_entity_t writer, const dds_guid_t& participant);
std::optional<dds_guid_t> MatchedWriterParticipant(dds_entity_t reader,
                                                   dds_instance_handle_t publication);
/// Polls `count_fn` until it returns >= count or `timeout` passes.
bool WaitForCount(uint32_t (*count_fn)(dds_entity_t), dds_entity_t entity, uint32_t count,
                  dds_duration_t timeout);
void ThrowFilteredWriter(const std::string& topic_name);
void ThrowZeroMax();
/// Returns a reader loan; in destructor context (`checked` false) errors are ignored.
void ReturnLoan(dds_entity_t reader, void** samples, int32_t n, bool checked);
}  // namespace detail

template <class T>
class Writer : public Entity {
 public:
  /// Throws std::logic_error if `topic` is filtered (see Topic).
  Writer(const Topic<T>& topic, const Qos& qos)
      : Entity(CreateChecked(topic, qos), "dds_create_writer") {}

  void Write(const T& sample) { Check(dds_write(Handle(), &sample), "dds_write"); }
  /// Asserts liveliness without writing (needed with manual-by-topic liveliness when the
  /// writer would otherwise stay silent for longer than its lease). Reaches remote
  /// readers only: in Cyclone 0.10.2 it does not revive a lapsed writer for a reader in
  /// the same process (a Write does).
  void AssertLiveliness() { Check(dds_assert_liveliness(Handle()), "dds_assert_liveliness"); }
  /// Keyed types: disposes the instance with sample's key (e.g. a slot taken away).
  void Dispose(const T& sample) {
    static_assert(TopicTraits<T>::kKeyed, "Dispose needs a keyed type");
    Check(dds_dispose(Handle(), &sample), "dds_dispose");
  }

  /// Waits until every matched reliable reader has acknowledged all writes (e.g. before a
  /// short-lived CLI exits); false on timeout.
  bool WaitForAcks(dds_duration_t timeout) { return detail::WaitForAcks(Handle(), timeout); }

  /// Number of readers currently matched.
  uint32_t PublicationMatchedCount() const { return detail::PublicationMatchedCount(Handle()); }
  /// Whether a reader of the participant with GUID `participant` is matched: data written
  /// from now on goes to it (used to hold back what one reader must not miss until this
  /// writer knows that reader; Reader::MatchedWriterParticipant names a participant).
  bool HasMatchedReaderIn(const dds_guid_t& participant) const {
    return detail::HasMatchedReaderIn(Handle(), participant);
  }
  /// Waits until at least `count` readers are matched; false on timeout.
  bool WaitForReaders(uint32_t count, dds_duration_t timeout) const {
    return detail::WaitForCount(&detail::PublicationMatchedCount, Handle(), count, timeout);
  }

 private:
  static dds_entity_t CreateChecked(const Topic<T>& topic, const Qos& qos) {
    if (topic.Filtered()) detail::ThrowFilteredWriter(topic.Name());
    return detail::CreateWriter(topic.Handle(), qos);
  }
};

template <class T>
class Reader : public Entity {
 public:
  static constexpr uint32_t kDefaultTakeMax = 64;

  Reader(const Topic<T>& topic, const Qos& qos)
      : Entity(detail::CreateReader(topic.Handle(), qos), "dds_create_reader"),
        filter_arg_(topic.FilterArg()),
        data_condition_(detail::CreateDataCondition(Handle())) {}

  /// Takes up to `max` samples and calls fn(const T&, const dds_sample_info_t&) for each
  /// one with valid data (invalid samples, i.e. instance-state notifications, are taken
  /// and dropped). The sample is a reader loan, valid only during the call: copy what you
  /// keep. The loan is returned even if fn throws. Returns the number of valid samples.
  template <class F>
  uint32_t TakeEach(F&& fn, uint32_t max = kDefaultTakeMax) {
    return TakeEach(
        std::forward<F>(fn), [](const dds_sample_info_t&) {}, max);
  }
  /// As above, and calls on_state(const dds_sample_info_t&) for each invalid sample: an
  /// instance-state notification (e.g. NOT_ALIVE_NO_WRITERS: every writer of the
  /// instance is gone or has lost its liveliness); info.instance_handle names the
  /// instance, as on the valid samples of it.
  template <class F, class G>
  uint32_t TakeEach(F&& fn, G&& on_state, uint32_t max);

  /// Replaces `out` with up to `max` taken valid samples; returns out.size(). Only for
  /// types without pointers (TopicTraits<T>::kHasHeapMembers false): use TakeEach for
  /// the others and copy what they point to.
  uint32_t Take(std::vector<T>& out, uint32_t max = kDefaultTakeMax) {
    static_assert(!TopicTraits<T>::kHasHeapMembers,
                  "samples with unbounded strings point into the reader's loan: use TakeEach "
                  "and copy the strings");
    out.clear();
    return TakeEach([&out](const T& sample, const dds_sample_info_t&) { out.push_back(sample); },
                    max);
  }

  /// A read condition that is triggered while the reader holds any sample; WaitSet
  /// attaches this.
  dds_entity_t DataCondition() const noexcept { return data_condition_; }

  /// Number of writers currently matched.
  uint32_t SubscriptionMatchedCount() const { return detail::SubscriptionMatchedCount(Handle()); }
  /// The participant (its GUID) of the matched writer `publication` (a sample's
  /// dds_sample_info_t::publication_handle); nullopt once that writer is no longer matched.
  std::optional<dds_guid_t> MatchedWriterParticipant(dds_instance_handle_t publication) const {
    return detail::MatchedWriterParticipant(Handle(), publication);
  }
  /// Waits until at least `count` writers are matched; false on timeout.
  bool WaitForWriters(uint32_t count, dds_duration_t timeout) const {
    return detail::WaitForCount(&detail::SubscriptionMatchedCount, Handle(), count, timeout);
  }
  /// alive_count / not_alive_count of matched writers (resets the *_change fields).
  dds_liveliness_changed_status_t LivelinessChanged() const {
    dds_liveliness_changed_status_t status{};
    Check(dds_get_liveliness_changed_status(Handle(), &status),
          "dds_get_liveliness_changed_status");
    return status;
  }

 private:
  std::shared_ptr<const uint32_t> filter_arg_;  // the topic filter's argument, if any
  dds_entity_t data_condition_;                 // child of the reader: deleted with it
  std::vector<void*> loans_;
  std::vector<dds_sample_info_t> infos_;
};

/// Runs `fn` on Cyclone's receive thread whenever `reader` has new data (a data-available
/// listener): the reader's samples are handled where they arrive, with no hand-off to
/// another thread (measured: that hand-off, not the work, is most of a 20 Hz process's
/// CPU). `fn` must be quick and must not block; an exception it throws is caught and kept
/// (Failed(), FailureMessage()): it cannot cross the C library. Not movable (Cyclone holds
/// its address). Destroy it before its reader: the destructor detaches the listener and
/// waits for a running call to finish.
class DataAvailableListener {
 public:
  DataAvailableListener(dds_entity_t reader, std::function<void()> fn);
  ~DataAvailableListener();
  DataAvailableListener(const DataAvailableListener&) = delete;
  DataAvailableListener& operator=(const DataAvailableListener&) = delete;

  bool Failed() const noexcept { return failed_.load(); }
  /// The first exception's message (valid once Failed()).
  std::string FailureMessage() const;

 private:
  static void OnDataAvailable(dds_entity_t reader, void* arg);
  dds_entity_t reader_;
  std::function<void()> fn_;
  dds_listener_t* listener_ = nullptr;
  std::atomic<bool> failed_{false};
  mutable std::mutex failure_mutex_;
  std::string failure_;
};

/// Counts the other participants this process's participant has discovered, through the
/// DCPSParticipant built-in topic (what discovery itself knows, not a guess from matches).
class ParticipantCounter : public Entity {
 public:
  explicit ParticipantCounter(const Participant& participant);
  /// Remote participants currently alive (the own participant not counted).
  uint32_t RemoteAlive();

 private:
  dds_guid_t own_{};
  std::vector<void*> loans_;
  std::vector<dds_sample_info_t> infos_;
};

// ---------------------------------------------------------------------------------------
// Conditions and waiting

class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& participant);
  /// Wakes every WaitSet this is attached to until Reset(). Not async-signal-safe: from a
  /// signal, use SignalWatcher (idl/signals.h).
  void Trigger();
  void Reset();
  bool Triggered() const;
};

class WaitSet : public Entity {
 public:
  explicit WaitSet(const Participant& participant);

  /// Wakes on data in `reader`; Wait reports `tag` (default: the reader's handle).
  template <class T>
  void Attach(const Reader<T>& reader) {
    AttachHandle(reader.DataCondition(), reader.Handle());
  }
  template <class T>
  void Attach(const Reader<T>& reader, dds_attach_t tag) {
    AttachHandle(reader.DataCondition(), tag);
  }
  /// Wakes while `guard` is triggered; Wait reports `tag` (default: the guard's handle).
  void Attach(const GuardCondition& guard) { AttachHandle(guard.Handle(), guard.Handle()); }
  void Attach(const GuardCondition& guard, dds_attach_t tag) { AttachHandle(guard.Handle(), tag); }
  /// Any condition or entity handle (entities trigger on their enabled status changes).
  void AttachHandle(dds_entity_t entity, dds_attach_t tag);
  void DetachHandle(dds_entity_t entity);

  /// Blocks until an attached condition is triggered or `timeout` passes; returns the
  /// number triggered (0 on timeout).
  int32_t Wait(dds_duration_t timeout);
  /// As Wait, and fills `triggered` with the tags of (up to all attached) triggered ones.
  int32_t Wait(dds_duration_t timeout, std::vector<dds_attach_t>& triggered);

 private:
  std::size_t attached_ = 0;
};

// ---------------------------------------------------------------------------------------
// Template definitions

namespace detail {
void CheckBoundedString(std::string_view value, std::size_t max_length, std::string_view field);
}  // namespace detail

template <std::size_t N>
void CopyBounded(char (&dst)[N], std::string_view value, std::string_view field) {
  static_assert(N >= 1, "a bounded string field has room for the NUL");
  detail::CheckBoundedString(value, N - 1, field);
  value.copy(dst, value.size());
  dst[value.size()] = '\0';
}

template <std::size_t N>
std::string_view BoundedView(const char (&src)[N]) noexcept {
  std::size_t length = 0;
  while (length < N && src[length] != '\0') ++length;
  return std::string_view(src, length);
}

template <class T>
template <class F, class G>
uint32_t Reader<T>::TakeEach(F&& fn, G&& on_state, uint32_t max) {
  if (max == 0) detail::ThrowZeroMax();
  // Null pointers ask dds_take for a loan of Cyclone's own buffers; no copy into ours.
  loans_.assign(max, nullptr);
  infos_.resize(max);
  const dds_return_t n =
      Check(dds_take(Handle(), loans_.data(), infos_.data(), max, max), "dds_take");
  if (n == 0) return 0;
  struct LoanGuard {
    dds_entity_t reader;
    void** samples;
    int32_t n;
    bool returned = false;
    ~LoanGuard() {
      if (!returned) detail::ReturnLoan(reader, samples, n, false);
    }
  } guard{Handle(), loans_.data(), n};
  uint32_t valid = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    if (!infos_[i].valid_data) {
      on_state(infos_[i]);
      continue;
    }
    fn(*static_cast<const T*>(loans_[i]), infos_[i]);
    ++valid;
  }
  guard.returned = true;
  detail::ReturnLoan(Handle(), loans_.data(), n, true);
  return valid;
}

}  // namespace swarm::dds
