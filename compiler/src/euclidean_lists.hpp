// The Euclidean part of a candidate list (format.hpp, kNoEuclideanList; docs/math.md §8): the
// boxes beyond a node's L1 candidates that may be nearest to some point of the node in L2, so
// that the runtime reads a Euclidean distance from the lists as it reads an L1 one, instead of
// walking the box tree.
//
// Which boxes: every point's L2 distance is at most F, the least over the listed boxes of their
// farthest distance over the cell, so only boxes nearer than F somewhere on the cell can be
// nearest. Of those, a box that another kept box is nowhere farther than on the cell is
// dropped. Squared L2 distance is a sum over axes of one-dimensional terms, so "nowhere
// farther" is decided axis by axis, as §7 decides it for L1: exact, in integers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "box_index.hpp"

namespace eodmc {

template <int D>
class EuclideanLists {
 public:
  EuclideanLists(const BoxIndex<D>& index, size_t maxLength) : index_(index), maxLength_(maxLength) {}

  // The Euclidean part for the cell [lo, hi] (half voxels) whose L1 candidate list is `listed`
  // (not empty): into `extra`, in increasing box order. False when it would hold more
  // than the build's maximum, or the search meets too many boxes: the runtime then walks.
  bool extend(const int64_t* lo, const int64_t* hi, const std::vector<uint32_t>& listed, std::vector<uint32_t>& extra);

 private:
  struct HalfBox {
    int64_t lo[D], hi[D];
  };
  struct Ranked {
    int64_t near, far;  // squared L2 distances over the cell, half voxels squared
    uint32_t box;
  };
  HalfBox halfBox(uint32_t box) const;
  Ranked rank(uint32_t box, const int64_t* lo, const int64_t* hi) const;
  // x's squared distance is nowhere larger than y's on the cell [lo, hi].
  static bool nowhereFarther(const HalfBox& x, const HalfBox& y, const int64_t* lo, const int64_t* hi);
  // Some kept box is nowhere farther than y on each half of the cell.
  bool dominatedPiecewise(const HalfBox& y, const int64_t* lo, const int64_t* hi, int depth) const;

  const BoxIndex<D>& index_;
  const size_t maxLength_;
  std::vector<Ranked> ranked_;
  struct Kept {
    HalfBox box;
    int64_t far;
  };
  std::vector<Kept> kept_;
  std::vector<uint32_t> sortedListed_;
};

}  // namespace eodmc
