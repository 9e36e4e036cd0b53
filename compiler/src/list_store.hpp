// The Lists section under construction: candidate lists (docs/math.md §6), each with its
// Euclidean part (§8), stored once each.
//
// Neighbouring leaves and bricks near one surface often end up with the same candidate set, and
// identical lists share one place. A list's Euclidean part depends on the node's cell, so the
// part of a list that several nodes name is the union of theirs: it holds, on each of their
// cells, a box nearest in L2, as each one's own part does. Lists are named by an id while the
// map is built; release() lays them out and says where each id starts.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "eodm/format.hpp"

namespace eodmc {

class ListStore {
 public:
  // The id of the list equal to `boxes` (not empty), new ones numbered in order of arrival;
  // `euclidean` (sorted by box; null: the node has none, and then neither has the list) is
  // merged into its Euclidean part.
  uint32_t add(const std::vector<uint32_t>& boxes, const std::vector<uint32_t>* euclidean) {
    const uint32_t id = idOf(boxes.data(), boxes.size());
    merge(id, euclidean);
    return id;
  }

  // Adds every list of `other` in its order and returns, for each of its ids, the id here.
  // Absorbing the stores of pieces in order gives exactly the store of one build over everything.
  std::vector<uint32_t> absorb(const ListStore& other) {
    std::vector<uint32_t> ids(other.starts_.size());
    for (size_t i = 0; i < other.starts_.size(); ++i) {
      const uint32_t* w = other.words_.data() + other.starts_[i];
      ids[i] = idOf(w + 1, w[0]);
      merge(ids[i], other.complete_[i] ? &other.parts_[i] : nullptr);
    }
    return ids;
  }

  // The Lists section (format.hpp): each list, then its Euclidean part, or kNoEuclideanList
  // when some node naming it had none or the union is longer than `maxPart`. `offsets[id]`
  // receives the word where list `id` starts.
  std::vector<uint32_t> release(size_t maxPart, std::vector<uint32_t>& offsets) {
    std::vector<uint32_t> out;
    offsets.assign(starts_.size(), 0);
    for (size_t i = 0; i < starts_.size(); ++i) {
      if (out.size() > eodm::format::NodeRecord::kMaxItem)
        throw std::runtime_error("the candidate lists exceed the format's " +
                                 std::to_string(eodm::format::NodeRecord::kMaxItem) + " words");
      offsets[i] = static_cast<uint32_t>(out.size());
      const uint32_t* w = words_.data() + starts_[i];
      out.insert(out.end(), w, w + 1 + w[0]);
      const bool kept = complete_[i] && parts_[i].size() <= maxPart;
      out.push_back(kept ? static_cast<uint32_t>(parts_[i].size()) : eodm::format::kNoEuclideanList);
      if (kept) out.insert(out.end(), parts_[i].begin(), parts_[i].end());
    }
    return out;
  }

 private:
  uint32_t idOf(const uint32_t* boxes, size_t count) {
    uint64_t h = 0x9E3779B97F4A7C15ull ^ count;
    for (size_t i = 0; i < count; ++i) h = (h ^ boxes[i]) * 0xff51afd7ed558ccdull, h ^= h >> 32;
    auto range = index_.equal_range(h);
    for (auto it = range.first; it != range.second; ++it)
      if (equals(starts_[it->second], boxes, count)) return it->second;
    const uint32_t id = static_cast<uint32_t>(starts_.size());
    starts_.push_back(words_.size());
    words_.push_back(static_cast<uint32_t>(count));
    words_.insert(words_.end(), boxes, boxes + count);
    parts_.emplace_back();
    complete_.push_back(true);
    index_.emplace(h, id);
    return id;
  }

  void merge(uint32_t id, const std::vector<uint32_t>* euclidean) {
    if (!complete_[id]) return;
    if (!euclidean) {
      complete_[id] = false;
      parts_[id].clear();
      parts_[id].shrink_to_fit();
      return;
    }
    std::vector<uint32_t>& part = parts_[id];
    if (std::includes(part.begin(), part.end(), euclidean->begin(), euclidean->end())) return;
    std::vector<uint32_t> merged;
    merged.reserve(part.size() + euclidean->size());
    std::set_union(part.begin(), part.end(), euclidean->begin(), euclidean->end(), std::back_inserter(merged));
    part.swap(merged);
  }

  bool equals(uint64_t start, const uint32_t* boxes, size_t count) const {
    if (words_[start] != count) return false;
    return std::equal(boxes, boxes + count, words_.begin() + static_cast<std::ptrdiff_t>(start + 1));
  }

  std::vector<uint32_t> words_;   // each list: its count, then its boxes
  std::vector<uint64_t> starts_;  // by id: where in words_ the list starts
  std::vector<std::vector<uint32_t>> parts_;  // by id: the union of its nodes' Euclidean parts
  std::vector<bool> complete_;                // by id: every node naming it had a part
  std::unordered_multimap<uint64_t, uint32_t> index_;
};

}  // namespace eodmc
