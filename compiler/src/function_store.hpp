// The tables of the face functions' nodes (format.hpp's Cell1, Inner1, Cell2, Inner2) as the
// region builder fills them: each distinct node is stored once (hash-consing), since the
// functions of neighbouring faces are highly repetitive (docs/design.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "eodm/format.hpp"

namespace eodmc {

// The node tables of the file, with each distinct node stored once.
class FunctionStore {
 public:
  std::vector<eodm::format::Cell1> cell1;
  std::vector<eodm::format::Inner1> inner1;
  std::vector<eodm::format::Cell2> cell2;
  std::vector<eodm::format::Inner2> inner2;

  uint32_t add(const eodm::format::Cell1& c) { return intern(cell1, cell1Index_, c, {u(c.eta), u(c.end[0]), u(c.end[1])}, 0); }
  uint32_t add(const eodm::format::Inner1& c) { return intern(inner1, inner1Index_, c, {c.child[0], c.child[1]}, eodm::format::kInnerBit); }
  uint32_t add(const eodm::format::Cell2& c) {
    return intern(cell2, cell2Index_, c, {u(c.eta), c.edge[0], c.edge[1], c.edge[2], c.edge[3]}, 0);
  }
  uint32_t add(const eodm::format::Inner2& c) {
    return intern(inner2, inner2Index_, c, {c.child[0], c.child[1], c.child[2], c.child[3]}, eodm::format::kInnerBit);
  }

  // Where the nodes of another store went when absorb() added them to this one: the ref in this
  // store of each of the other's refs.
  struct RefMap {
    std::vector<uint32_t> cell1, inner1, cell2, inner2;
    uint32_t ref1(uint32_t r) const { return map(r, cell1, inner1); }
    uint32_t ref2(uint32_t r) const { return map(r, cell2, inner2); }
    static uint32_t map(uint32_t r, const std::vector<uint32_t>& cells, const std::vector<uint32_t>& inners) {
      if (r == eodm::format::kNoRef) return r;
      return (r & eodm::format::kInnerBit) ? inners[r & ~eodm::format::kInnerBit] : cells[r];
    }
  };

  // Adds every node of `other`, table by table in its creation order (a node's children come
  // before it), so that building in pieces and absorbing the pieces in order stores exactly the
  // nodes, in exactly the order, of one build over everything.
  RefMap absorb(const FunctionStore& other) {
    RefMap m;
    for (const auto& c : other.cell1) m.cell1.push_back(add(c));
    for (const auto& c : other.inner1) m.inner1.push_back(add(eodm::format::Inner1{{m.ref1(c.child[0]), m.ref1(c.child[1])}}));
    for (const auto& c : other.cell2)
      m.cell2.push_back(add(eodm::format::Cell2{c.eta, {m.ref1(c.edge[0]), m.ref1(c.edge[1]), m.ref1(c.edge[2]), m.ref1(c.edge[3])}}));
    for (const auto& c : other.inner2)
      m.inner2.push_back(add(eodm::format::Inner2{
          {m.ref2(c.child[0]), m.ref2(c.child[1]), m.ref2(c.child[2]), m.ref2(c.child[3])}}));
    return m;
  }

 private:
  template <size_t N>
  struct KeyHash {
    size_t operator()(const std::array<uint32_t, N>& k) const {
      uint64_t h = 0x9E3779B97F4A7C15ull;
      for (uint32_t v : k) h = (h ^ v) * 0xff51afd7ed558ccdull, h ^= h >> 32;
      return static_cast<size_t>(h);
    }
  };
  template <size_t N>
  using Index = std::unordered_map<std::array<uint32_t, N>, uint32_t, KeyHash<N>>;

  static uint32_t u(int32_t v) { return static_cast<uint32_t>(v); }

  template <class T, size_t N>
  static uint32_t intern(std::vector<T>& table, Index<N>& index, const T& value, const std::array<uint32_t, N>& key,
                         uint32_t tag) {
    auto [it, inserted] = index.try_emplace(key, static_cast<uint32_t>(table.size()));
    if (inserted) table.push_back(value);
    return it->second | tag;
  }

  Index<3> cell1Index_;
  Index<2> inner1Index_;
  Index<5> cell2Index_;
  Index<4> inner2Index_;
};

}  // namespace eodmc
