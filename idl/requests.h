#pragma once
// The one request/acknowledge pattern of every command (idl/swarm.idl, "Requests"). Each
// request type has its own topic (RequestInbox at the server, RequestOutbox at the
// client) and begins with a swarm_RequestHeader {client_id, request_id}; every request of
// any type is answered by one CommandAck with the same header on the one CommandAck
// topic.
//   - A client (RequestClient) numbers its requests, resends each (same header) until its
//     ack arrives, because a sample written just as two processes discover each other can
//     be lost, and ignores acks meant for other clients.
//   - A server (RequestServer) carries each request out once (CommandLedger) and answers a
//     resend with the answer it already gave; an answer may come later than the request
//     (a reshape is answered once the leader has taken its epoch).
// Adding a request: its IDL struct (header first), its TopicTraits (idl/topics.h), a
// RequestInbox at its server and the handler passed to RequestServer::Serve.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "idl/command_ledger.h"
#include "idl/dds.h"
#include "idl/qos.h"
#include "idl/topics.h"

namespace swarm::dds {

/// The server end of one request type: a reader of its topic (CommandQos).
template <class Request>
class RequestInbox {
 public:
  explicit RequestInbox(const Participant& participant,
                        const std::string& name = TopicTraits<Request>::kName)
      : topic_(participant, name), reader_(topic_, CommandQos()) {}

  Reader<Request>& reader() noexcept { return reader_; }
  const Reader<Request>& reader() const noexcept { return reader_; }

 private:
  Topic<Request> topic_;
  Reader<Request> reader_;
};

/// The client end of one request type: a writer of its topic (CommandQos).
template <class Request>
class RequestOutbox {
 public:
  explicit RequestOutbox(const Participant& participant,
                         const std::string& name = TopicTraits<Request>::kName)
      : topic_(participant, name), writer_(topic_, CommandQos()) {}

  Writer<Request>& writer() noexcept { return writer_; }
  const Writer<Request>& writer() const noexcept { return writer_; }

 private:
  Topic<Request> topic_;
  Writer<Request> writer_;
};

/// Answers requests of every type a process serves: one ledger, one CommandAck writer.
class RequestServer {
 public:
  explicit RequestServer(const Participant& participant,
                         const std::string& ack_topic = TopicTraits<swarm_CommandAck>::kName);

  /// Takes `inbox`'s requests. A new one is passed to handle(const Request&), valid during
  /// the call only (copy what you keep, e.g. its header), which answers it with Answer(),
  /// now or later; a resend of an answered request gets the same answer again, a resend
  /// of one in progress nothing.
  template <class Request, class Handler>
  void Serve(RequestInbox<Request>& inbox, Handler&& handle) {
    inbox.reader().TakeEach([&](const Request& request, const dds_sample_info_t&) {
      const swarm_RequestHeader& h = request.header;
      switch (ledger_.Check(h.client_id, h.request_id)) {
        case CommandLedger::Seen::kPending:
          return;
        case CommandLedger::Seen::kAnswered:
          if (const CommandAnswer* a = ledger_.Find(h.client_id, h.request_id)) Write(h, *a);
          return;
        case CommandLedger::Seen::kNew:
          handle(request);
          return;
      }
    });
  }

  /// Answers the request of `header` (kept in the ledger for resends).
  void Answer(const swarm_RequestHeader& header, CommandAnswer answer);

  /// A restarted server taking over its predecessor's ledger (the coordinator's journal):
  /// a resend of `header` gets `answer`, as it would have, and is not carried out again.
  void Remember(const swarm_RequestHeader& header, CommandAnswer answer) {
    ledger_.Check(header.client_id, header.request_id);
    ledger_.Answer(header.client_id, header.request_id, std::move(answer));
  }
  /// ... and a request its predecessor took and had not answered: resends are ignored
  /// until Answer().
  void Expect(const swarm_RequestHeader& header) {
    ledger_.Check(header.client_id, header.request_id);
  }

  /// Waits until every matched reader has acknowledged the acks written (before a server
  /// exits); false on timeout.
  bool WaitForAcks(dds_duration_t timeout) { return writer_.WaitForAcks(timeout); }

 private:
  void Write(const swarm_RequestHeader& header, const CommandAnswer& answer);

  Topic<swarm_CommandAck> topic_;
  Writer<swarm_CommandAck> writer_;
  CommandLedger ledger_;
};

/// Sends requests of any type and collects their answers.
class RequestClient {
 public:
  /// `client_id`: random per process (the default draws one); requests are resent every
  /// `resend_after` until answered.
  RequestClient(const Participant& participant, std::chrono::milliseconds resend_after,
                uint32_t client_id = RandomClientId(),
                const std::string& ack_topic = TopicTraits<swarm_CommandAck>::kName);

  /// Sends `request` with a fresh header (filled in here) and keeps it for resending until
  /// it is answered. Returns its request id. The sample is copied; what it points to (a
  /// reshape's slots) must stay valid until the answer.
  template <class Request>
  uint64_t Send(RequestOutbox<Request>& outbox, Request request) {
    request.header.client_id = client_id_;
    request.header.request_id = ++last_request_;
    Writer<Request>* writer = &outbox.writer();
    auto write = [writer, request] { writer->Write(request); };
    write();
    pending_[request.header.request_id] = {std::move(write), std::chrono::steady_clock::now()};
    return request.header.request_id;
  }

  /// Resends every unanswered request sent or resent more than `resend_after` ago.
  void ResendDue();

  /// Takes the acks of this client's pending requests: on_answer(request_id, const
  /// CommandAnswer&) once per answered request, which is then forgotten.
  template <class F>
  void TakeAnswers(F&& on_answer) {
    answers_.clear();
    ack_reader_.TakeEach([this](const swarm_CommandAck& a, const dds_sample_info_t&) {
      if (a.header.client_id != client_id_ || pending_.count(a.header.request_id) == 0) return;
      answers_.emplace_back(a.header.request_id, CommandAnswer{a.accepted, a.reason ? a.reason : "",
                                                               a.payload ? a.payload : ""});
    });
    for (const auto& [id, answer] : answers_) {
      if (pending_.erase(id) != 0) on_answer(id, answer);
    }
  }

  bool Pending(uint64_t request_id) const { return pending_.count(request_id) != 0; }
  /// Stops resending `request_id` (a caller that gave up on it): its outbox and what its
  /// sample points to may then go.
  void Forget(uint64_t request_id) { pending_.erase(request_id); }
  uint32_t ClientId() const noexcept { return client_id_; }
  Reader<swarm_CommandAck>& ack_reader() noexcept { return ack_reader_; }

  static uint32_t RandomClientId();

 private:
  struct Unanswered {
    std::function<void()> write;
    std::chrono::steady_clock::time_point sent;
  };

  Topic<swarm_CommandAck> ack_topic_;
  Reader<swarm_CommandAck> ack_reader_;
  std::chrono::milliseconds resend_after_;
  uint32_t client_id_;
  uint64_t last_request_ = 0;
  std::map<uint64_t, Unanswered> pending_;
  std::vector<std::pair<uint64_t, CommandAnswer>> answers_;
};

}  // namespace swarm::dds
