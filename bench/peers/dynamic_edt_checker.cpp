#include "dynamic_edt_checker.hpp"

#include <dynamicEDT3D/dynamicEDTOctomap.h>

#include <utility>

namespace eodm::bench {

namespace {

// DynamicEDT3D::dataCell is protected: a derived class may name it, so its size comes from the
// library's own definition rather than a copy of it.
struct DataCellSize : DynamicEDT3D {
  static constexpr size_t value = sizeof(dataCell);
};

}  // namespace

struct DynamicEdtChecker::Map {
  Map(std::shared_ptr<octomap::OcTree> t, int levels, float maxDistance)
      : tree(std::move(t)),
        side(size_t{1} << levels),
        // The bounding box by voxel centres, so that coordToKey lands on the world's first and
        // last voxel whatever its rounding; unknown space free (treatUnknownAsOccupied false).
        edt(maxDistance, tree.get(), octomap::point3d(0.5f, 0.5f, 0.5f),
            octomap::point3d(side - 0.5f, side - 0.5f, side - 0.5f), false) {
    edt.update();
  }
  std::shared_ptr<octomap::OcTree> tree;
  size_t side;
  DynamicEDTOctomap edt;
};

DynamicEdtChecker::DynamicEdtChecker(std::shared_ptr<octomap::OcTree> tree, int levels, float maxDistance)
    : map_(std::make_unique<Map>(std::move(tree), levels, maxDistance)) {}
DynamicEdtChecker::~DynamicEdtChecker() = default;
DynamicEdtChecker::DynamicEdtChecker(DynamicEdtChecker&&) noexcept = default;
DynamicEdtChecker& DynamicEdtChecker::operator=(DynamicEdtChecker&&) noexcept = default;

// getDistance takes a float point3d: p is rounded to float first, as every caller's is.
float DynamicEdtChecker::distance(const double* p) const {
  return map_->edt.getDistance(octomap::point3d(static_cast<float>(p[0]), static_cast<float>(p[1]),
                                                static_cast<float>(p[2])));
}

float DynamicEdtChecker::clampDistance() const { return map_->edt.getMaxDist(); }

size_t DynamicEdtChecker::gridBytes() const {
  const size_t n = map_->side;
  return n * n * n * DataCellSize::value + n * n * sizeof(void*) + n * sizeof(void*);
}

}  // namespace eodm::bench
