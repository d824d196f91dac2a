#include "idl/requests.h"

#include <random>

namespace swarm::dds {

RequestServer::RequestServer(const Participant& participant, const std::string& ack_topic)
    : topic_(participant, ack_topic), writer_(topic_, CommandQos()) {}

void RequestServer::Answer(const swarm_RequestHeader& header, CommandAnswer answer) {
  Write(header, answer);
  ledger_.Answer(header.client_id, header.request_id, std::move(answer));
}

void RequestServer::Write(const swarm_RequestHeader& header, const CommandAnswer& answer) {
  swarm_CommandAck ack{};
  ack.header = header;
  ack.accepted = answer.accepted;
  // The sample points into `answer`, which outlives the write.
  ack.reason = const_cast<char*>(answer.reason.c_str());
  ack.payload = const_cast<char*>(answer.payload.c_str());
  writer_.Write(ack);
}

RequestClient::RequestClient(const Participant& participant, std::chrono::milliseconds resend_after,
                             uint32_t client_id, const std::string& ack_topic)
    : ack_topic_(participant, ack_topic),
      ack_reader_(ack_topic_, CommandQos()),
      resend_after_(resend_after),
      client_id_(client_id) {}

void RequestClient::ResendDue() {
  const auto now = std::chrono::steady_clock::now();
  for (auto& [id, r] : pending_) {
    if (now - r.sent > resend_after_) {
      r.sent = now;
      r.write();
    }
  }
}

uint32_t RequestClient::RandomClientId() { return std::random_device{}(); }

}  // namespace swarm::dds
