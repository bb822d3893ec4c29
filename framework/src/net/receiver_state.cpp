// The receiver's state file: where each producer's stream stands, saved
// before every acknowledgement and read back at start, so a restarted
// receiver resumes where it stopped; and the check that what arrives after
// resuming starts there, or, once data flows, at the sample that comes next.
#include <algorithm>
#include <charconv>
#include <fstream>

#include "driftflow/result_file.hpp"
#include "net/receiver.hpp"

namespace driftflow::net {

// One line per producer: id, session, next sequence, next sample (tabs).
void NetworkReceiver::load_state() {
  if (config_.state_file.empty()) return;
  std::ifstream in(config_.state_file);
  if (!in) {
    log("no state file " + config_.state_file + " yet: starting without a saved position");
    return;
  }
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    Producer p;
    // Exactly three unsigned decimal numbers after the tab: ">>" would read
    // "-1" as 2^64 - 1 and stop quietly before trailing junk.
    std::uint64_t numbers[3] = {};
    bool valid = tab != std::string::npos && tab > 0;
    std::size_t at = valid ? tab + 1 : line.size();
    for (int k = 0; valid && k < 3; ++k) {
      if (k > 0) {
        valid = at < line.size() && line[at] == ' ';
        ++at;
      }
      const char* first = line.data() + std::min(at, line.size());
      const auto [end, error] = std::from_chars(first, line.data() + line.size(), numbers[k]);
      valid = valid && error == std::errc() && end != first;
      at = static_cast<std::size_t>(end - line.data());
    }
    if (!valid || at != line.size()) {
      throw std::runtime_error(config_.state_file + ":" + std::to_string(number) +
                               ": expected 'producer<TAB>session next_sequence next_sample' "
                               "(three unsigned integers), got '" +
                               line + "'");
    }
    p.id = line.substr(0, tab);
    p.session = numbers[0];
    p.next_sequence = numbers[1];
    p.next_sample = numbers[2];
    p.has_position = true;
    p.check_position = true;
    producers_[p.id] = p;
  }
}

void NetworkReceiver::save_state() {
  if (config_.state_file.empty() || !state_dirty_) return;
  std::string text = "# driftflow receiver position of stream '" + config_.stream + "'\n";
  for (const auto& [id, p] : producers_) {
    if (!p.has_position) continue;
    text += id + "\t" + std::to_string(p.session) + " " + std::to_string(p.next_sequence) + " " +
            std::to_string(p.next_sample) + "\n";
  }
  write_file_atomically(config_.state_file, text);
  state_dirty_ = false;
}

// The first samples after resuming from the state file, or after the
// sender came back, start where this receiver stands.
void NetworkReceiver::check_saved_position(Producer& p, std::uint64_t seq,
                                           std::uint64_t first_sample) {
  p.check_position = false;
  if (first_sample == p.next_sample) return;
  const bool from_file = !config_.state_file.empty();
  if (first_sample < p.next_sample) {
    if (!from_file) {
      throw std::runtime_error("producer '" + p.id + "' came back with sequence " +
                               std::to_string(seq) + " starting at sample " +
                               std::to_string(first_sample) + ", before sample " +
                               std::to_string(p.next_sample) +
                               ", which comes next: its stream is not the one this run was "
                               "receiving, and is not spliced into it");
    }
    throw std::runtime_error(
        "state file " + config_.state_file + ": the saved position of producer '" + p.id +
        "' says sample " + std::to_string(p.next_sample) + " comes next, but its sequence " +
        std::to_string(seq) + " starts at sample " + std::to_string(first_sample) +
        ": the file is not this stream's position (remove it to start from what the sender "
        "buffers)");
  }
  record_gap(
      p, p.next_sample, first_sample,
      std::string(from_file ? ": the saved position says" : ": after the sender came back,") +
          " sample " + std::to_string(p.next_sample) + " comes next, the sender's sequence " +
          std::to_string(seq) + " starts at " + std::to_string(first_sample));
}

// The next sequence of a producer does not start at the sample that comes
// next (a marked gap has moved that sample to where the gap ends): samples
// taken twice are refused, a hole the sender did not mark is counted and
// said as a gap, never passed on as if nothing were missing.
void NetworkReceiver::check_continuity(Producer& p, std::uint64_t seq, std::uint64_t first_sample) {
  const std::string at = "sequence " + std::to_string(seq) + " of producer '" + p.id +
                         "' starts at sample " + std::to_string(first_sample) + ", but sample " +
                         std::to_string(p.next_sample) + " comes next";
  if (first_sample < p.next_sample) {
    throw std::runtime_error(at + ": samples " + std::to_string(first_sample) + ".." +
                             std::to_string(p.next_sample - 1) +
                             " would be taken twice (the sender numbers its samples wrongly)");
  }
  record_gap(p, p.next_sample, first_sample, ": " + at + ", and the sender marked no gap");
}

}  // namespace driftflow::net
