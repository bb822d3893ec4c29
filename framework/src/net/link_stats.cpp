#include "net/link_stats.hpp"

#include <nlohmann/json.hpp>

namespace driftflow::net {

std::string to_json(const std::string& stream, const std::string& direction,
                    const std::string& endpoint, const LinkStats& s) {
  nlohmann::ordered_json breaks = nlohmann::ordered_json::array();
  for (const auto& b : s.session_breaks) {
    breaks.push_back({{"producer", b.producer}, {"end", b.end}});
  }
  nlohmann::ordered_json ranges = nlohmann::ordered_json::array();
  for (const auto& g : s.gap_ranges) {
    ranges.push_back({{"producer", g.producer}, {"first", g.first}, {"end", g.end}});
  }
  const nlohmann::ordered_json out = {{"stream", stream},
                                      {"direction", direction},
                                      {"endpoint", endpoint},
                                      {"messages", s.messages},
                                      {"samples", s.samples},
                                      {"wire_messages", s.wire_messages},
                                      {"wire_bytes", s.wire_bytes},
                                      {"retransmissions", s.retransmissions},
                                      {"duplicates_dropped", s.duplicates},
                                      {"gaps", s.gaps},
                                      {"lost_samples", s.lost_samples},
                                      {"gap_ranges", ranges},
                                      {"dropped_oldest_messages", s.dropped_messages},
                                      {"dropped_oldest_samples", s.dropped_samples},
                                      {"dropped_oldest_unsent_samples", s.dropped_unsent_samples},
                                      {"reconnects", s.reconnects},
                                      {"session_breaks", breaks}};
  return out.dump();
}

std::string summary(const LinkStats& s) {
  return std::to_string(s.messages) + " messages, " + std::to_string(s.samples) + " samples, " +
         std::to_string(s.wire_bytes) + " bytes on the wire, " + std::to_string(s.retransmissions) +
         " retransmitted, " + std::to_string(s.duplicates) + " duplicates dropped, " +
         std::to_string(s.gaps) + " gaps (" + std::to_string(s.lost_samples) + " samples lost), " +
         std::to_string(s.dropped_samples) + " samples dropped (drop_oldest), " +
         std::to_string(s.reconnects) + " reconnects" +
         (s.session_breaks.empty()
              ? std::string()
              : ", " + std::to_string(s.session_breaks.size()) +
                    " new sessions not mixed in (the stream ends at the break)");
}

}  // namespace driftflow::net
