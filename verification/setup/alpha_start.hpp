// The viscosity alpha a scene's particles start with: alpha_max (the catalogue's shock problems, so
// the first shock is damped before the switch has seen it) or alpha_min (to watch the switch raise it).
#pragma once
#include <string>

#include "solver/core/params.hpp"
#include "solver/hydro/hydro_config.hpp"

namespace aprsph::verification {

inline void declare_alpha_start(ParamSet& p) {
  p.declare("alpha_start", std::string("alpha_max"),
            "viscosity alpha of every particle at t = 0 (alpha_min: the switch must raise it where it is needed)",
            ParamSet::one_of({"alpha_max", "alpha_min"}));
}

inline double alpha_start(const ParamSet& p, const HydroConfig& hydro) {
  return p.text("alpha_start") == "alpha_min" ? hydro.alpha_min : hydro.alpha_max;
}

}  // namespace aprsph::verification
