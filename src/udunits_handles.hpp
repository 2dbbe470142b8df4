// Private: move-only owners of the UDUNITS-2 C handles (ut_system*, ut_unit*, cv_converter*).
#pragma once

#include <udunits2.h>

#include <memory>

namespace grainscale::detail {

struct UtSystemFree {
  void operator()(ut_system* s) const noexcept { ut_free_system(s); }
};
struct UtUnitFree {
  void operator()(ut_unit* u) const noexcept { ut_free(u); }
};
struct CvConverterFree {
  void operator()(cv_converter* c) const noexcept { cv_free(c); }
};

using UtSystem = std::unique_ptr<ut_system, UtSystemFree>;
using UtUnit = std::unique_ptr<ut_unit, UtUnitFree>;
using CvConverter = std::unique_ptr<cv_converter, CvConverterFree>;

}  // namespace grainscale::detail
