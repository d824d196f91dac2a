#pragma once
// At-most-once commands over DDS. A client resends a request (same client and request
// id) until it is answered, because a sample written just as two processes discover each
// other can be lost; the server remembers its recent answers, carries each request out
// once and answers a resend with the answer it already gave.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace swarm {

struct CommandAnswer {
  bool accepted = false;
  std::string reason;
  std::string payload;
};

class CommandLedger {
 public:
  enum class Seen { kNew, kPending, kAnswered };

  explicit CommandLedger(std::size_t capacity = 1024) : capacity_(capacity) {}

  /// kNew marks the request pending: the caller carries it out and Answer()s it later.
  Seen Check(std::uint32_t client, std::uint64_t request) {
    const auto it = entries_.find({client, request});
    if (it == entries_.end()) {
      entries_.emplace(Key{client, request}, std::nullopt);
      order_.push_back({client, request});
      if (order_.size() > capacity_) {
        entries_.erase(order_.front());
        order_.pop_front();
      }
      return Seen::kNew;
    }
    return it->second ? Seen::kAnswered : Seen::kPending;
  }

  void Answer(std::uint32_t client, std::uint64_t request, CommandAnswer answer) {
    entries_[{client, request}] = std::move(answer);
  }

  /// The answer given to a request, if any.
  const CommandAnswer* Find(std::uint32_t client, std::uint64_t request) const {
    const auto it = entries_.find({client, request});
    return it != entries_.end() && it->second ? &*it->second : nullptr;
  }

 private:
  using Key = std::pair<std::uint32_t, std::uint64_t>;
  std::size_t capacity_;
  std::map<Key, std::optional<CommandAnswer>> entries_;
  std::deque<Key> order_;
};

}  // namespace swarm
