// Parameters every problem shares (dimension, kernel, EOS, dissipation, time, output) and the
// mapping from them to the solver's HydroConfig.
#pragma once
#include "solver/core/params.hpp"
#include "solver/hydro/hydro_config.hpp"
#include "solver/integrate/timestep_bins.hpp"
#include "solver/physics/point_mass_gravity.hpp"

namespace aprsph::verification {

void declare_common_params(ParamSet& p);
HydroConfig hydro_config_from(const ParamSet& p);
IntegratorConfig integrator_config_from(const ParamSet& p);
GravityConfig gravity_config_from(const ParamSet& p);

}  // namespace aprsph::verification
