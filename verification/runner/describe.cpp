// Parameter table and dry-run summary.
#include "verification/runner/describe.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <vector>

#include "verification/runner/param_units.hpp"
#include "verification/runner/size_check.hpp"

namespace aprsph::verification {

namespace {

std::string short_value(const ParamSet::Value& v) {
  if (v.index() != 0) return ParamSet::value_text(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::get<double>(v));
  return buf;
}

std::string figure(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

}  // namespace

std::string params_table(const ParamSet& params) {
  // Columns: key, value, type, unit, allowed, meaning (the last one unpadded).
  std::vector<std::vector<std::string>> rows{{"key", "value", "type", "unit", "allowed", "meaning"}};
  for (const auto& [name, s] : params.specs()) {
    const std::string unit = param_unit(name);
    rows.push_back({name + (s.set_by_user ? "*" : ""), short_value(s.value), ParamSet::type_label(s.value),
                    unit.empty() ? "?" : unit, s.constraint.describe(), s.help});
  }
  std::vector<std::size_t> width(rows[0].size() - 1, 0);
  for (const auto& r : rows)
    for (std::size_t c = 0; c < width.size(); ++c) width[c] = std::max(width[c], r[c].size());
  std::ostringstream os;
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < width.size(); ++c) os << r[c] << std::string(width[c] + 2 - r[c].size(), ' ');
    os << r.back() << '\n';
  }
  os << "(* set by --set or --config. Units are the problem's code units (G = 1 where gravity acts): a "
        "dimension, a scale the value is measured in, 1 for a pure number, - for a choice, flag or name)\n";
  return os.str();
}

std::string dry_run_text(const std::string& problem, const DryRun& d) {
  std::ostringstream os;
  os << problem << ", dim " << d.dim << ": dry run (set up, no step taken, nothing written)\n";
  os << "  particles        " << figure(d.particles) << " at t = 0";
  if (d.particles_bound > d.particles) os << ", at most " << figure(d.particles_bound) << " with the APR zone refined";
  os << "\n  memory           " << format_bytes(d.bytes) << " (estimate for " << figure(d.particles_bound)
     << " particles)\n";
  os << "  first timestep   " << figure(d.dt0) << " (every criterion at t = 0)";
  if (d.dt_refinement < 1.0) os << ", x " << figure(d.dt_refinement) << " for the finest APR level";
  os << "\n  expected steps   ~" << figure(d.expected_steps) << " (t_end " << figure(d.t_end)
     << " / first timestep; an estimate: the step follows the flow, and with individual timesteps this counts "
        "the shortest bin, an upper bound)\n";
  os << "  particle updates ~" << figure(d.expected_updates) << " (particles x expected steps)\n";
  os << "  pair interactions ~" << figure(d.expected_pairs) << " (updates x " << figure(d.neighbours)
     << " neighbours within the kernel: the run's cost)\n";
  return os.str();
}

}  // namespace aprsph::verification
