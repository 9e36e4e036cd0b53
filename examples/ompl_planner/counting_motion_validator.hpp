// An OMPL motion validator that keeps OMPL's own counts of valid and invalid motions (which
// SpaceInformation::printProperties and the planners' reports read): the base of this example's
// validators.
#pragma once

#include <ompl/base/MotionValidator.h>

namespace eodm::examples {

class CountingMotionValidator : public ompl::base::MotionValidator {
 public:
  using MotionValidator::MotionValidator;

 protected:
  bool record(bool valid) const {
    if (valid) ++valid_;
    else ++invalid_;
    return valid;
  }
};

}  // namespace eodm::examples
