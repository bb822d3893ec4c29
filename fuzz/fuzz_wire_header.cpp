// Fuzz target: the header frame of a network message (docs/network.md), as
// PeerSocket::receive parses it from any peer that reaches the endpoint.
// A header that parses must survive the version check and a round trip.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <zmq.hpp>

#include "driftflow/wire.pb.h"
#include "net/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static driftflow::wire::WireHeader header;  // reused, as the socket reuses its Incoming
  const zmq::message_t frame(data, size);
  if (!driftflow::net::parse_header(frame, header)) return 0;
  const std::string problem = driftflow::net::version_problem(header);
  if (problem.empty() != (header.protocol_major() == driftflow::net::kProtocolMajor)) std::abort();
  // What we send back is what we read.
  const zmq::message_t again = driftflow::net::header_frame(header);
  driftflow::wire::WireHeader reread;
  if (!driftflow::net::parse_header(again, reread)) std::abort();
  if (reread.SerializeAsString() != header.SerializeAsString()) std::abort();
  return 0;
}
