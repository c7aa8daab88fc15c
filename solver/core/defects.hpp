// Test-only solver defects, injected to prove that verification checks can fail. Never set in
// production runs; `aprsph verify --inject-defect NAME` and `--prove-checks` use them.
#pragma once
#include <cmath>
#include <string>
#include <vector>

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
  bool wrap_x_length = false;      // Box::wrap shifts by the x length on every axis
  bool limiter_slack = false;      // the timestep limiter lets neighbours differ by one bin more than it states
  bool limiter_no_wake = false;    // the limiter shortens the steps that start but wakes no sleeping neighbour
  bool time_snap_absolute = false; // the run loop snaps to a stop within 1e-12 absolute, not relative, of it
  bool ramp_depth_coarse = false;  // the APR h ramp's depth is bisected 12 times only (to w/4096)
  bool h_tolerance_absolute = false;  // the h-rho iteration stops on |dh| < h_tolerance, an absolute length
  bool neighbour_opening = false;  // symmetric tree queries open nodes by the query's own h, not max(h_i, h_j)
  double viscosity_factor = 1.0;   // viscosity_half: the linear viscosity alpha c (standard and disc) and the physical nu enter at half strength
  bool signal_speed_gamma = false; // the viscosity's signal speed uses c sqrt(gamma - 1) instead of c
  double conductivity_factor = 1.0;  // conductivity_double: alpha_u enters twice; conductivity_off: not at all
  bool switch_source_sign = false; // the switch's source A = max(+d(div v)/dt, 0): it fires in expansions, not ahead of shocks
  bool density_no_self = false;    // the density sum leaves out the particle's own W(0)
  bool apr_child_mass = false;     // the children of a split take m (1/2 +- 2^-20): total kept, m0/2^level lost
  bool apr_duplicate_id = false;   // both children of a split get the same new ID
  bool apr_zone_raw_distance = false;  // zone membership from x - c without the minimum image
  double point_mass_pull_factor = 1.0;  // point_mass_pull: the point masses pull the gas 2% too hard
  double point_mass_mutual_factor = 1.0;  // point_mass_mutual: the point masses pull each other 1% too hard
  bool accretion_no_spin = false;  // accretion drops the angular momentum the sink's orbit does not carry (no spin)
  double accretion_mass_factor = 1.0;  // accretion_mass_leak: the sink gains 0.999 of the accreted mass and momentum
  bool apr_zone_frozen = false;    // a zone following the point masses (their centre of mass, or one of them) stays where it started
  bool apr_merge_own_pull = false; // a merged particle keeps one sibling's point-mass pull (acc_ext), not the pair's mean
  bool apr_unsynchronised = false; // individual timesteps: splits and merges do not wait for their sleeping neighbours
  bool apr_nested_ramp_off = false;  // zones with nested shells keep h_scale 1 (no h ramp through them)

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
    else if (name == "wrap_x_length") wrap_x_length = true;
    else if (name == "limiter_slack") limiter_slack = true;
    else if (name == "limiter_no_wake") limiter_no_wake = true;
    else if (name == "time_snap_absolute") time_snap_absolute = true;
    else if (name == "ramp_depth_coarse") ramp_depth_coarse = true;
    else if (name == "h_tolerance_absolute") h_tolerance_absolute = true;
    else if (name == "neighbour_opening") neighbour_opening = true;
    else if (name == "viscosity_half") viscosity_factor = 0.5;
    else if (name == "signal_speed_gamma") signal_speed_gamma = true;
    else if (name == "conductivity_double") conductivity_factor = 2.0;
    else if (name == "conductivity_off") conductivity_factor = 0.0;
    else if (name == "switch_source_sign") switch_source_sign = true;
    else if (name == "density_no_self") density_no_self = true;
    else if (name == "apr_child_mass") apr_child_mass = true;
    else if (name == "apr_duplicate_id") apr_duplicate_id = true;
    else if (name == "apr_zone_raw_distance") apr_zone_raw_distance = true;
    else if (name == "point_mass_pull") point_mass_pull_factor = 1.02;
    else if (name == "point_mass_mutual") point_mass_mutual_factor = 1.01;
    else if (name == "accretion_no_spin") accretion_no_spin = true;
    else if (name == "accretion_mass_leak") accretion_mass_factor = 0.999;
    else if (name == "apr_zone_frozen") apr_zone_frozen = true;
    else if (name == "apr_merge_own_pull") apr_merge_own_pull = true;
    else if (name == "apr_unsynchronised") apr_unsynchronised = true;
    else if (name == "apr_nested_ramp_off") apr_nested_ramp_off = true;
    else return false;
    return true;
  }

  static std::vector<std::string> names() {
    return {"drop_grad_h",          "kernel_norm",       "break_symmetry",      "no_viscosity_switch",
            "apr_asymmetric_split", "apr_merge_no_energy_fix", "apr_relax_no_reference", "apr_merge_tree_only",
            "wrap_x_length",            "limiter_slack",     "neighbour_opening",   "viscosity_half",
            "signal_speed_gamma",   "conductivity_double", "switch_source_sign", "density_no_self",
            "apr_child_mass",       "apr_duplicate_id",  "apr_zone_raw_distance", "point_mass_pull",
            "point_mass_mutual",    "accretion_no_spin", "accretion_mass_leak", "apr_zone_frozen",
            "apr_merge_own_pull",   "limiter_no_wake",   "conductivity_off",    "time_snap_absolute",
            "ramp_depth_coarse",    "h_tolerance_absolute", "apr_unsynchronised", "apr_nested_ramp_off"};
  }

  // Factor on alpha c_s in the viscosity's signal speed (viscosity_half, signal_speed_gamma).
  double viscosity_signal_factor(double gamma) const {
    return viscosity_factor * (signal_speed_gamma ? std::sqrt(gamma - 1.0) : 1.0);
  }
};

}  // namespace aprsph
