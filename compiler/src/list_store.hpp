// The Lists section under construction: candidate lists (docs/math.md §6) stored once each.
//
// Neighbouring leaves and bricks near one surface often end up with the same candidate set; a
// list is a count followed by that many box indices, and identical lists share one offset.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "eodm/format.hpp"

namespace eodmc {

class ListStore {
 public:
  // The word offset of a list equal to `boxes` (which must not be empty), appended if new.
  uint32_t add(const std::vector<uint32_t>& boxes) {
    uint64_t h = 0x9E3779B97F4A7C15ull ^ boxes.size();
    for (uint32_t v : boxes) h = (h ^ v) * 0xff51afd7ed558ccdull, h ^= h >> 32;
    auto range = index_.equal_range(h);
    for (auto it = range.first; it != range.second; ++it)
      if (equals(it->second, boxes)) return it->second;
    const uint64_t offset = words_.size();
    if (offset + boxes.size() + 1 > eodm::format::NodeRecord::kMaxItem)
      throw std::runtime_error("the candidate lists exceed the format's " +
                               std::to_string(eodm::format::NodeRecord::kMaxItem) + " words");
    words_.push_back(static_cast<uint32_t>(boxes.size()));
    words_.insert(words_.end(), boxes.begin(), boxes.end());
    index_.emplace(h, static_cast<uint32_t>(offset));
    return static_cast<uint32_t>(offset);
  }

  // Adds every list of `other` in order and returns, for each word offset of `other` where a
  // list starts, its offset here (other offsets are left 0). Absorbing the stores of pieces in
  // order gives exactly the store of one build over everything.
  std::vector<uint32_t> absorb(const ListStore& other) {
    std::vector<uint32_t> where(other.words_.size(), 0);
    std::vector<uint32_t> boxes;
    for (size_t at = 0; at < other.words_.size(); at += 1 + other.words_[at]) {
      boxes.assign(other.words_.begin() + at + 1, other.words_.begin() + at + 1 + other.words_[at]);
      where[at] = add(boxes);
    }
    return where;
  }

  const std::vector<uint32_t>& words() const { return words_; }
  std::vector<uint32_t> release() { return std::move(words_); }

 private:
  bool equals(uint32_t offset, const std::vector<uint32_t>& boxes) const {
    if (words_[offset] != boxes.size()) return false;
    for (size_t i = 0; i < boxes.size(); ++i)
      if (words_[offset + 1 + i] != boxes[i]) return false;
    return true;
  }

  std::vector<uint32_t> words_;
  std::unordered_multimap<uint64_t, uint32_t> index_;
};

}  // namespace eodmc
