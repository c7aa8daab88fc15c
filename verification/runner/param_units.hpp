// The unit of each run parameter, as `aprsph params` shows it. Every parameter is in the problem's
// code units (G = 1 where gravity acts; the problem's header says what length, time and mass are);
// the unit names the dimension ("length", "velocity"), a scale the parameter is measured in
// ("binary.a", "Hill radii"), "1" for a dimensionless number, or "-" for a choice, flag or name.
#pragma once
#include <string>

namespace aprsph::verification {

// The unit of a declared key; "" when the table does not know it (a test keeps that from happening
// for any key a problem declares).
std::string param_unit(const std::string& key);

}  // namespace aprsph::verification
