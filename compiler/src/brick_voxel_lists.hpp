// The candidate lists of a brick's white voxels (docs/math.md §6 per voxel, thinned exactly by
// §7), united into the brick's one list.
//
// A brick has 64 voxels and a few hundred boxes around it, so the per-voxel work is most of a
// build near surfaces. On a unit voxel every box distance is affine (no box coordinate falls
// strictly inside a voxel), so each box is described per axis and per voxel offset by four small
// numbers computed once per brick: its gap to the voxel's centre and to the voxel, its value at
// the voxel's low corner and its slope there. §7's test "x is nowhere farther than y on the
// voxel" is then a sum over axes of (x's corner value - y's) + 2 max(0, x's slope - y's), and the
// result is the same as the general thinning's, box for box.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "box.hpp"

namespace eodmc {

template <int D>
class BrickVoxelLists {
 public:
  static constexpr int kEdge = 1 << eodm::format::brickLevels(D);

  // For the brick at voxel `base` whose voxel i (its low Morton bits) is black when bit i of
  // `black` is set: appends to `out` each white voxel's thinned list (boxes named by their index
  // in `boxes`; the same box may appear for several voxels), drawn from `around`, which must hold
  // every box of those lists. Returns the smallest distance (half voxels) from a white voxel to a
  // listed box, `far` when there is none.
  int64_t unite(const uint32_t* base, uint64_t black, const std::vector<uint32_t>& around,
                const std::vector<Box<D>>& boxes, int64_t far, std::vector<uint32_t>& out) {
    describe(base, around, boxes);
    const size_t n = around.size();
    sums_.resize(n);
    int64_t lowest = far;
    for (uint32_t voxel = 0; voxel < 64; ++voxel) {
      if ((black >> voxel) & 1) continue;
      uint32_t offset[D];
      eodm::morton::decode<D>(voxel, offset);
      // §6 for the voxel: the boxes within its centre distance plus D half voxels of it.
      sumOverAxes(centre_, offset);
      int64_t nearest = far;
      for (size_t i = 0; i < n; ++i) nearest = std::min<int64_t>(nearest, sums_[i]);
      sumOverAxes(gap_, offset);
      candidates_.clear();
      for (size_t i = 0; i < n; ++i)
        if (sums_[i] <= nearest + D) candidates_.push_back({sums_[i], around[i], static_cast<uint32_t>(i)});
      // §7, nearest first as the general thinning visits them; of equal functions the first stays.
      std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& x, const Candidate& y) {
        return x.gap != y.gap ? x.gap < y.gap : x.box < y.box;
      });
      kept_.clear();
      for (const Candidate& c : candidates_) {
        bool dominated = false;
        for (size_t k = 0; k < kept_.size() && !dominated; ++k) dominated = nowhereFarther(kept_[k], c.slot, offset);
        if (!dominated) kept_.push_back(c.slot), out.push_back(c.box);
      }
      if (!candidates_.empty()) lowest = std::min(lowest, candidates_.front().gap);
    }
    return lowest;
  }

 private:
  struct Candidate {
    int64_t gap;   // voxel-to-box distance
    uint32_t box;  // index in `boxes`
    uint32_t slot; // index in `around`
  };

  size_t row(int a, uint32_t offset) const { return (static_cast<size_t>(a) * kEdge + offset) * slots_; }

  // sums_[i] = the sum over the axes of terms[row(a, offset[a]) + i].
  void sumOverAxes(const std::vector<int32_t>& terms, const uint32_t* offset) {
    const int32_t* rows[D];
    for (int a = 0; a < D; ++a) rows[a] = terms.data() + row(a, offset[a]);
    for (size_t i = 0; i < slots_; ++i) {
      int32_t d = 0;
      for (int a = 0; a < D; ++a) d += rows[a][i];
      sums_[i] = d;
    }
  }

  void describe(const uint32_t* base, const std::vector<uint32_t>& around, const std::vector<Box<D>>& boxes) {
    slots_ = around.size();
    const size_t size = static_cast<size_t>(D) * kEdge * slots_;
    centre_.resize(size);
    gap_.resize(size);
    atLow_.resize(size);
    slope_.resize(size);
    for (size_t i = 0; i < slots_; ++i) {
      const Box<D>& b = boxes[around[i]];
      for (int a = 0; a < D; ++a) {
        const int64_t bl = 2 * int64_t{b.lo[a]}, bh = 2 * int64_t{b.hi[a]};
        for (uint32_t t = 0; t < kEdge; ++t) {
          const int64_t lo = 2 * (int64_t{base[a]} + t), hi = lo + 2, c = lo + 1;
          const size_t at = row(a, t) + i;
          centre_[at] = static_cast<int32_t>(std::max<int64_t>({0, bl - c, c - bh}));
          gap_[at] = static_cast<int32_t>(std::max<int64_t>({0, bl - hi, lo - bh}));
          atLow_[at] = static_cast<int32_t>(std::max<int64_t>({0, bl - lo, lo - bh}));
          slope_[at] = static_cast<int8_t>(hi <= bl ? -1 : (lo >= bh ? 1 : 0));
        }
      }
    }
  }

  // §7 on the unit voxel at `offset`: the box in slot x is nowhere farther than the one in y.
  bool nowhereFarther(uint32_t x, uint32_t y, const uint32_t* offset) const {
    int64_t worst = 0;
    for (int a = 0; a < D; ++a) {
      const size_t r = row(a, offset[a]);
      worst += atLow_[r + x] - atLow_[r + y] + 2 * std::max(0, slope_[r + x] - slope_[r + y]);
    }
    return worst <= 0;
  }

  // The terms, in rows, one per axis and voxel offset along it, of one value per slot of
  // `around` ([axis][offset][slot]): the voxel's loops over the slots then run down contiguous
  // rows, which the compiler vectorizes. In half voxels along one axis, for the voxel at that
  // offset:
  //   centre_  distance from the voxel's centre coordinate to the box's interval
  //   gap_     distance from the voxel's interval to the box's
  //   atLow_   distance from the voxel's low coordinate to the box's interval
  //   slope_   -1, 0 or +1: how that distance changes across the voxel
  size_t slots_ = 0;
  std::vector<int32_t> centre_, gap_, atLow_;
  std::vector<int8_t> slope_;
  std::vector<int32_t> sums_;
  std::vector<Candidate> candidates_;
  std::vector<uint32_t> kept_;
};

}  // namespace eodmc
