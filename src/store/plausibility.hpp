// What a demonstration's states may be: one rule for the recorder's live path and for CSV imports.
#pragma once

#include <cmath>
#include <cstdint>

namespace ilogmr::store {

//! Bounds that no arm's demonstration breaks. A row or state outside them is refused (the
//! recorder counts it, an import stops with the file and line): one such sample would otherwise
//! dominate the running standardization of every dimension it touches.
struct Plausibility {
  double max_coordinate_m = 1000.0;  //!< [m] positions beyond +-this are not an arm's
  double max_step_s = 60.0;          //!< [s] consecutive states of a demonstration at most this far apart
  double max_speed_m_s = 10.0;       //!< [m/s] no hand moves faster (a demonstrated velocity, or a step's)

  //! A finite position within +-max_coordinate_m.
  bool position(double v) const { return std::isfinite(v) && std::abs(v) <= max_coordinate_m; }
  //! A finite speed [m/s] within max_speed_m_s.
  bool speed(double v) const { return std::isfinite(v) && std::abs(v) <= max_speed_m_s; }
  //! dt_us [us] between consecutive states: at least 1 us (the clock of the store is in us, so a
  //! shorter step gives no velocity) and at most max_step_s.
  bool step(std::int64_t dt_us) const { return dt_us >= 1 && static_cast<double>(dt_us) * 1e-6 <= max_step_s; }
};

}  // namespace ilogmr::store
