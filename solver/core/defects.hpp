// Test-only solver defects, injected to prove that verification checks can fail. Never set in
// production runs; `aprsph verify --inject-defect NAME` and `--prove-checks` use them.
#pragma once
#include <string>

namespace aprsph {

struct InjectedDefects {
  bool drop_grad_h = false;        // use Omega = 1 in the force
  double kernel_norm_factor = 1.0; // scale the kernel gradient as if W were misnormalised
  bool break_symmetry = false;     // use the i-side pressure term twice: no longer antisymmetric
  bool no_viscosity_switch = false;  // alpha = alpha_max everywhere (the switch is lost)
  bool apr_asymmetric_split = false;   // one child stays on the parent, the other sits d away
  bool apr_merge_no_energy_fix = false;  // merge drops mu/2 |v1 - v2|^2 (Phantom's plain average)
  bool apr_relax_no_reference = false;   // relaxed pairs translate along the flow's own gradient too
  bool apr_merge_tree_only = false;      // the merge ignores siblings: the kd-tree pairs every candidate

  // Parses a defect name; returns false for an unknown one.
  bool set(const std::string& name) {
    if (name == "drop_grad_h") drop_grad_h = true;
    else if (name == "kernel_norm") kernel_norm_factor = 1.05;
    else if (name == "break_symmetry") break_symmetry = true;
    else if (name == "no_viscosity_switch") no_viscosity_switch = true;
    else if (name == "apr_asymmetric_split") apr_asymmetric_split = true;
    else if (name == "apr_merge_no_energy_fix") apr_merge_no_energy_fix = true;
    else if (name == "apr_relax_no_reference") apr_relax_no_reference = true;
    else if (name == "apr_merge_tree_only") apr_merge_tree_only = true;
    else return false;
    return true;
  }
};

}  // namespace aprsph
