#pragma once
// What one network stream did, per direction: counted by the sender and
// the receiver, logged and written to network.json at the end of a run.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace driftflow::net {

// Per stream and direction; reported at the end of a run.
struct LinkStats {
  std::uint64_t messages = 0;  // data messages delivered (receiver) / accepted (sender)
  std::uint64_t samples = 0;
  std::uint64_t wire_messages = 0;  // data messages put on / taken off the wire
  std::uint64_t wire_bytes = 0;
  std::uint64_t retransmissions = 0;  // sender: data messages sent again after a resume
  std::uint64_t duplicates = 0;       // receiver: data messages already held, dropped
  std::uint64_t gaps = 0;             // receiver: ranges lost (buffer overflow upstream)
  std::uint64_t lost_samples = 0;     // receiver: samples in those ranges
  // Sender, drop_oldest: messages evicted before every receiver acknowledged
  // them (some may have arrived: an upper bound of what receivers lose) and,
  // of their samples, those never sent to some receiver (a lower bound). A
  // receiver's gaps are the exact account.
  std::uint64_t dropped_messages = 0;
  std::uint64_t dropped_samples = 0;
  std::uint64_t dropped_unsent_samples = 0;
  std::uint64_t reconnects = 0;  // handshakes after the first
  // Receiver: the lost ranges [first, end) in sample indices, by producer,
  // the first kMaxGapRanges of them (gaps counts them all).
  struct GapRange {
    std::string producer;
    std::uint64_t first = 0;
    std::uint64_t end = 0;
  };
  static constexpr std::size_t kMaxGapRanges = 1000;
  std::vector<GapRange> gap_ranges;
  // Receiver: a producer that came back with a new session (a restarted
  // sender) after this run had taken samples of its earlier one. Never
  // spliced into the stream: that producer's part ends at `end`.
  struct SessionBreak {
    std::string producer;
    std::uint64_t end = 0;  // the earlier session's samples before `end` are this run's
  };
  std::vector<SessionBreak> session_breaks;
};

// One stream's entry of network.json; `endpoint` as the socket has it (a
// wildcard port resolved to the one bound).
std::string to_json(const std::string& stream, const std::string& direction,
                    const std::string& endpoint, const LinkStats& stats);
std::string summary(const LinkStats& stats);

}  // namespace driftflow::net
