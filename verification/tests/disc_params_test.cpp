// Bad input of the disc problems' parameters and point masses: each refused with a message naming
// the key or the body (the list: a point mass inside another's accretion radius, mass <= 0,
// e >= 1 for a bound orbit, q outside (0, 1], R_in >= R_out, H/R <= 0, a negative softening or
// accretion radius, a locally isothermal run asked to evolve u).
#include <gtest/gtest.h>

#include "solver/core/error.hpp"
#include "verification/runner/common_params.hpp"
#include "verification/setup/disc_params.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

ParamSet disc_params() {
  ParamSet p;
  declare_common_params(p);
  declare_disc_params(p, DiscSpec{});
  declare_star_params(p, true, 0.1);
  declare_binary_params(p, 0.5, 1.0, 0.0, 0.1);
  return p;
}

// The message of the InputError that `f` throws, or "" when it throws none.
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string refusal_of(const std::vector<std::string>& sets, bool build_disc = false) {
  return refusal([&] {
    ParamSet p = disc_params();
    for (const auto& s : sets) p.set_override(s);
    p.validate();
    hydro_config_from(p);
    if (build_disc) disc_spec_from(p, 1.0);
  });
}

}  // namespace

TEST(DiscParams, RangesNameTheKey) {
  EXPECT_NE(refusal_of({"binary.q=1.5"}).find("binary.q"), std::string::npos);
  EXPECT_NE(refusal_of({"binary.q=0"}).find("binary.q"), std::string::npos);
  EXPECT_NE(refusal_of({"binary.e=1"}).find("binary.e"), std::string::npos);
  EXPECT_NE(refusal_of({"disc.h_over_r=0"}).find("disc.h_over_r"), std::string::npos);
  EXPECT_NE(refusal_of({"star.softening=-1"}).find("star.softening"), std::string::npos);
  EXPECT_NE(refusal_of({"star.r_acc=-0.1"}).find("star.r_acc"), std::string::npos);
  EXPECT_NE(refusal_of({"star.mass=0"}).find("star.mass"), std::string::npos);
  EXPECT_NE(refusal_of({"disc.r_in=2", "disc.r_out=1"}, true).find("r_in must be < r_out"), std::string::npos);
  EXPECT_EQ(refusal_of({"binary.q=1", "binary.e=0.99"}), "");  // the edges of the ranges are allowed
}

TEST(DiscParams, AnIsothermalRunCannotEvolveU) {
  EXPECT_NE(refusal_of({"eos=locally_isothermal", "energy_equation=on"}).find("u is not evolved"), std::string::npos);
  EXPECT_NE(refusal_of({"eos=isothermal", "energy_equation=on"}).find("u is not evolved"), std::string::npos);
  EXPECT_NE(refusal_of({"eos=adiabatic", "energy_equation=off"}).find("energy_equation = off"), std::string::npos);
  EXPECT_EQ(refusal_of({"eos=locally_isothermal", "energy_equation=off"}), "");
  EXPECT_NE(refusal_of({"disc_viscosity=true", "viscosity_switch=true"}).find("viscosity_switch = false"),
            std::string::npos);
  EXPECT_NE(refusal_of({"shear_viscosity=constant"}).find("nu > 0"), std::string::npos);
}

TEST(DiscParams, PointMassesAreValidatedAtTheStart) {
  auto start = [](auto mutate) {
    return refusal([&] {
      Simulation<2> sim;
      PointMassSpec<2> a, b;
      a.r_acc = 0.3;
      b.pos = Vec<2>(1.0, 0.0);
      mutate(a, b);
      sim.add_point_mass(a);
      sim.add_point_mass(b);
      sim.initialise();
    });
  };
  EXPECT_EQ(start([](auto&, auto&) {}), "");
  EXPECT_NE(start([](auto&, auto& b) { b.pos = Vec<2>(0.2, 0.0); }).find("starts inside the accretion radius of point mass 0"),
            std::string::npos);
  EXPECT_NE(start([](auto&, auto& b) { b.mass = 0.0; }).find("point mass 1 (id"), std::string::npos);
  EXPECT_NE(start([](auto& a, auto&) { a.softening = -1.0; }).find("softening length"), std::string::npos);
  EXPECT_NE(start([](auto& a, auto&) { a.r_acc = -1.0; }).find("accretion radius"), std::string::npos);
  EXPECT_NE(refusal([] { binary_orbit(1.0, 0.5, 1.0, 1.0, 0.0); }).find("e = 1"), std::string::npos);
  EXPECT_NE(refusal([] { binary_orbit(1.0, 1.5, 1.0, 0.0, 0.0); }).find("q = 1.5"), std::string::npos);
}
